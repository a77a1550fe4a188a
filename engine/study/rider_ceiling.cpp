#include "study/rider_ceiling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "core/units.h"
#include "search/compass_search.h"
#include "study/sim_to_real.h"
#include "study/statistics.h"

namespace fes::study {
namespace {

// The searched edges of a pattern (compass_search.h): per right-leg window its ON angle and
// width (whole degrees); intensity and ramp stay those of the pattern the search started from.
using Edges = EdgePoint;

Edges edgesOf(const Pattern& p) {
  Edges e;
  for (const StimulationWindow& w : p.muscles) {
    e.on.push_back(wrap360(static_cast<int>(std::lround(w.on_deg))));
    // the width to the whole degree, never 0 or 360 (a window of 359.9 deg stays one)
    const double width = std::fmod(w.off_deg - w.on_deg + 360.0, 360.0);
    e.width.push_back(std::clamp(static_cast<int>(std::lround(width)), 1, 359));
  }
  return e;
}

Pattern patternOf(const Pattern& base, const Edges& e) {
  Pattern p = base;
  p.left_muscles.clear();  // linked: the search moves both legs alike
  for (size_t i = 0; i < p.muscles.size(); ++i) {
    p.muscles[i].on_deg = e.on[i];
    p.muscles[i].off_deg = wrap360(e.on[i] + e.width[i]);
  }
  return p;
}

// The rides of one candidate, a ride per start angle.
struct Rides {
  std::vector<double> rpm, reward;
};

double scoreOf(const Rides& rides, CeilingObjective objective) {
  return objective == CeilingObjective::reward ? mean(rides.reward) : cyclingMean(rides.rpm);
}

}  // namespace

const char* toString(CeilingObjective objective) {
  return objective == CeilingObjective::reward ? "reward" : "cadence";
}

double rewardRate(const session::Recording& ride, int muscles, double beta) {
  double sum = 0.0;
  int n = 0;
  const int groups = std::clamp(muscles, 0, kMuscleGroupCount);
  for (const session::RecordingSample& s : ride.samples) {
    if (s.time_s + 1e-9 < pipeline::kEvaluationStartUpS) continue;
    double effort = 0.0;  // both legs' sum of a^2; the mean leg's is half of it
    for (int g = 0; g < groups; ++g) {
      effort += s.stimulation_right[g] * s.stimulation_right[g] +
                s.stimulation_left[g] * s.stimulation_left[g];
    }
    sum += s.cadence_rpm * kRadPerSecondPerRpm - beta * 0.5 * effort;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

Result<RiderCeiling> searchRiderCeiling(session::SessionRig& rig,
                                        const pipeline::PipelineOptions& method,
                                        const std::vector<double>& start_deg,
                                        const std::vector<Pattern>& starts,
                                        const CeilingOptions& options) {
  if (starts.empty() || start_deg.empty()) {
    return Error{"ceiling search: needs a start pattern and a start angle"};
  }
  if (options.last_step_deg < 1) return Error{"ceiling search: the last step must be >= 1 deg"};
  const Pattern* base = &starts.front();
  const int min_width = static_cast<int>(std::ceil(options.min_width_deg));
  const int max_width = static_cast<int>(std::floor(options.max_width_deg));
  RiderCeiling out;
  out.objective = options.objective;
  const double reward_beta = pipeline::sessionRewardBeta(method);
  const double min_improvement = options.objective == CeilingObjective::reward
                                     ? options.min_improvement_rpm * kRadPerSecondPerRpm
                                     : options.min_improvement_rpm;
  std::map<Edges, double> scored;  // a revisited candidate costs nothing
  std::string failure;

  auto rideFromEachStart = [&](const Pattern& p, Rides* rides) {
    for (const double deg : start_deg) {
      pipeline::PipelineOptions at = method;
      at.evaluation_start_crank_deg = deg;
      auto e = pipeline::evaluateOnRider(rig, at, "ceiling search", p);
      if (!e) {
        failure = e.error();
        return false;
      }
      rides->rpm.push_back(e->mean_rpm);
      rides->reward.push_back(rewardRate(e->recording, method.muscles, reward_beta));
    }
    return true;
  };
  // NaN: out of budget or an evaluation failed
  auto score = [&](const Edges& e) {
    if (auto it = scored.find(e); it != scored.end()) return it->second;
    if (out.evaluations >= options.max_evaluations || !failure.empty()) return std::nan("");
    Rides rides;
    if (!rideFromEachStart(patternOf(*base, e), &rides)) return std::nan("");
    ++out.evaluations;
    return scored[e] = scoreOf(rides, options.objective);
  };

  // each start with its edges to the whole degree (and its own intensities), as the search
  // rides its candidates, so that search_score is always the score of the reported pattern;
  // the best one is the search's base
  Edges best;
  double best_score = -std::numeric_limits<double>::infinity();
  const Pattern* best_start = base;
  for (const Pattern& s : starts) {
    Rides rides;
    if (!rideFromEachStart(patternOf(s, edgesOf(s)), &rides)) {
      return Error{"ceiling search: " + failure};
    }
    ++out.evaluations;
    out.start_mean_rpm.push_back(cyclingMean(rides.rpm));
    out.start_mean_reward.push_back(mean(rides.reward));
    if (const double v = scoreOf(rides, options.objective); v > best_score) {
      best_start = &s, best_score = v;
    }
  }
  base = best_start;
  best = edgesOf(*base);
  scored[best] = best_score;
  // a poll is ridden in order up to its first candidate without a score (budget spent, a
  // ride failed): the rest of it stays unscored (NaN), as the search may not take it
  auto scorePoll = [&](const std::vector<Edges>& poll) {
    std::vector<double> v(poll.size(), std::nan(""));
    for (size_t k = 0; k < poll.size(); ++k) {
      v[k] = score(poll[k]);
      if (std::isnan(v[k])) break;
    }
    return v;
  };
  CompassOptions compass;
  compass.first_step_deg = options.first_step_deg;
  compass.last_step_deg = options.last_step_deg;
  compass.min_improvement = min_improvement;
  compass.poll.min_width_deg = min_width;
  compass.poll.max_width_deg = max_width;
  compass.poll.same_widths = options.same_widths;
  compass.poll.order = PollOrder::kEarlierFirstBothEdges;
  const CompassResult r = compassSearch(
      best, best_score, scorePoll,
      [&] { return out.evaluations >= options.max_evaluations || !failure.empty(); }, compass);
  if (!failure.empty()) return Error{"ceiling search: " + failure};
  out.pattern = patternOf(*base, r.best);
  out.pattern.name = "ceiling";
  out.search_score = r.value;
  // the search's best is the best of many noisy scores: ride it once more for the bound
  Rides fresh;
  if (!rideFromEachStart(out.pattern, &fresh)) return Error{"ceiling search: " + failure};
  out.rpm = std::move(fresh.rpm);
  out.reward = std::move(fresh.reward);
  out.mean_rpm = cyclingMean(out.rpm);
  out.mean_reward = mean(out.reward);
  return out;
}

}  // namespace fes::study
