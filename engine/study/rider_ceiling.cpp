#include "study/rider_ceiling.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "study/sim_to_real.h"

namespace fes::study {
namespace {

int wrap360(int deg) { return ((deg % 360) + 360) % 360; }

// The searched edges of a pattern: per right-leg window its ON angle and width (whole
// degrees); intensity and ramp stay those of the pattern the search started from.
struct Edges {
  std::vector<int> on, width;
  auto operator<=>(const Edges&) const = default;
};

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

}  // namespace

Result<RiderCeiling> searchRiderCeiling(session::SessionRig& rig,
                                        const pipeline::PipelineOptions& method,
                                        const std::vector<double>& start_deg,
                                        const std::vector<Pattern>& starts,
                                        const CeilingOptions& options) {
  if (starts.empty() || start_deg.empty()) {
    return Error{"ceiling search: needs a start pattern and a start angle"};
  }
  const Pattern* base = &starts.front();
  const int min_width = static_cast<int>(std::ceil(options.min_width_deg));
  const int max_width = static_cast<int>(std::floor(options.max_width_deg));
  RiderCeiling out;
  std::map<Edges, double> scored;  // a revisited candidate costs nothing
  std::string failure;

  auto rideFromEachStart = [&](const Pattern& p, std::vector<double>* rpm) {
    for (const double deg : start_deg) {
      pipeline::PipelineOptions at = method;
      at.evaluation_start_crank_deg = deg;
      auto e = pipeline::evaluateOnRider(rig, at, "ceiling search", p);
      if (!e) {
        failure = e.error();
        return false;
      }
      rpm->push_back(e->mean_rpm);
    }
    return true;
  };
  // NaN: out of budget or an evaluation failed
  auto score = [&](const Edges& e) {
    if (auto it = scored.find(e); it != scored.end()) return it->second;
    if (out.evaluations >= options.max_evaluations || !failure.empty()) return std::nan("");
    std::vector<double> rpm;
    if (!rideFromEachStart(patternOf(*base, e), &rpm)) return std::nan("");
    ++out.evaluations;
    return scored[e] = cyclingMean(rpm);
  };

  // each start as it is (its own intensities); the best one is the search's base
  Edges best;
  double best_rpm = -1.0;
  const Pattern* best_start = base;
  for (const Pattern& s : starts) {
    std::vector<double> rpm;
    if (!rideFromEachStart(s, &rpm)) return Error{"ceiling search: " + failure};
    ++out.evaluations;
    if (const double v = cyclingMean(rpm); v > best_rpm) best_start = &s, best_rpm = v;
  }
  base = best_start;
  best = edgesOf(*base);
  scored[best] = best_rpm;
  const size_t n = base->muscles.size();
  for (int step = options.first_step_deg; step >= options.last_step_deg;) {
    std::vector<Edges> poll;
    for (size_t i = 0; i < n; ++i) {
      for (const int d : {-step, step}) {
        if (options.same_widths) {  // the window moves as a whole
          Edges moved = best;
          moved.on[i] = wrap360(moved.on[i] + d);
          poll.push_back(moved);
          continue;
        }
        Edges on = best;  // the ON edge moves, OFF stays
        on.on[i] = wrap360(on.on[i] + d);
        on.width[i] -= d;
        Edges off = best;  // the OFF edge moves
        off.width[i] += d;
        for (Edges* c : {&on, &off}) {
          if (c->width[i] >= min_width && c->width[i] <= max_width) poll.push_back(*c);
        }
      }
    }
    for (const int d : {-step, step}) {  // every window together, earlier or later
      Edges all = best;
      for (int& on : all.on) on = wrap360(on + d);
      poll.push_back(all);
    }
    int taken = -1;
    double taken_rpm = best_rpm + options.min_improvement_rpm;
    for (size_t k = 0; k < poll.size(); ++k) {
      const double v = score(poll[k]);
      if (std::isnan(v)) break;
      if (v > taken_rpm) taken = static_cast<int>(k), taken_rpm = v;
    }
    if (!failure.empty()) return Error{"ceiling search: " + failure};
    if (taken >= 0) {
      best = poll[static_cast<size_t>(taken)];
      best_rpm = taken_rpm;
    } else {
      step /= 2;
    }
    if (out.evaluations >= options.max_evaluations) break;
  }
  out.pattern = patternOf(*base, best);
  out.pattern.name = "ceiling";
  out.search_rpm = best_rpm;
  // the search's best is the best of many noisy scores: ride it once more for the bound
  if (!rideFromEachStart(out.pattern, &out.rpm)) return Error{"ceiling search: " + failure};
  out.mean_rpm = cyclingMean(out.rpm);
  return out;
}

}  // namespace fes::study
