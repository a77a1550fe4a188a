#include "rl/pattern_extraction.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace fes::rl {

Policy deterministicPolicy(const SacAgent& agent) {
  // a deterministic act() draws nothing; the generator only fills the signature
  return [&agent, unused = std::mt19937_64(0)](const float* state, float* action) mutable {
    agent.act(state, action, true, unused);
  };
}

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double round01(double deg) { return wrapDegrees(std::round(deg * 10.0) / 10.0); }

// fills empty bins by circular linear interpolation between the nearest filled ones
void fillGaps(std::vector<double>& values, const std::vector<int>& counts) {
  const int n = static_cast<int>(values.size());
  for (int b = 0; b < n; ++b) {
    if (counts[b] > 0) continue;
    int before = 1, after = 1;
    while (before < n && counts[(b - before + n) % n] == 0) ++before;
    while (after < n && counts[(b + after) % n] == 0) ++after;
    if (before >= n) return;  // nothing recorded at all
    const double a = values[(b - before + n) % n], c = values[(b + after) % n];
    values[b] = a + (c - a) * before / static_cast<double>(before + after);
  }
}

// per-bin sums -> means; bins the ride never swept are interpolated
void averageBins(PolicyCurve& curve, const std::vector<std::vector<int>>& counts, int muscles) {
  for (int m = 0; m < muscles; ++m) {
    for (int b = 0; b < curve.bins; ++b) {
      if (counts[m][b] > 0) curve.intensity[m][b] /= counts[m][b];
    }
    fillGaps(curve.intensity[m], counts[m]);
  }
}

}  // namespace

bool thresholdInterval(const std::vector<double>& curve, double threshold, double* on_deg,
                       double* off_deg) {
  const int n = static_cast<int>(curve.size());
  const double width = 360.0 / n;
  int above_count = 0;
  for (double v : curve) above_count += v >= threshold ? 1 : 0;
  if (above_count == 0) return false;
  if (above_count == n) {  // ON all the way round: a window may not be empty or full
    *on_deg = 0.0;
    *off_deg = 359.9;
    return true;
  }
  // circular runs of bins at or above the threshold; keep the one with most area above it
  int best_start = -1, best_length = 0;
  double best_area = -1.0;
  int start = 0;
  while (curve[start] >= threshold) ++start;  // begin just after a bin below threshold
  for (int k = 0; k < n; ++k) {
    const int b = (start + k) % n;
    if (curve[b] >= threshold && curve[(b - 1 + n) % n] < threshold) {
      int length = 0;
      double area = 0.0;
      while (length < n && curve[(b + length) % n] >= threshold) {
        area += curve[(b + length) % n] - threshold;
        ++length;
      }
      if (area > best_area) {
        best_area = area;
        best_start = b;
        best_length = length;
      }
    }
  }
  const auto centre = [&](int b) { return (b + 0.5) * width; };
  const auto crossing = [&](int below, int above, bool rising) {
    const double lo = curve[below], hi = curve[above];
    const double t = (threshold - lo) / (hi - lo);  // hi >= threshold > lo
    const double from = centre(below);
    return rising ? from + t * width : from - t * width;
  };
  const int first = best_start, last = (best_start + best_length - 1) % n;
  *on_deg = round01(crossing((first - 1 + n) % n, first, true));
  *off_deg = round01(crossing((last + 1) % n, last, false));
  if (*on_deg == *off_deg) *off_deg = round01(*off_deg + 0.1);
  return true;
}

double closeStartGaps(Pattern& pattern, const Policy& policy, int muscles, double threshold) {
  const auto covered = [&](int deg) {
    for (const auto& w : pattern.muscles) {
      if (insideWindow(w.on_deg, w.off_deg, deg) ||
          insideWindow(w.on_deg, w.off_deg, deg + 180.0)) {
        return true;
      }
    }
    return false;
  };
  const auto uncovered = [&] {
    int n = 0;
    for (int deg = 0; deg < 360; ++deg) n += covered(deg) ? 0 : 1;
    return n;
  };
  const int before = uncovered();
  for (int deg = 0; deg < 360; ++deg) {
    if (covered(deg)) continue;
    const double theta = deg * std::numbers::pi / 180.0;
    // of all (leg, muscle) the policy drives at rest here, make the smallest extension
    struct Extension {
      int muscle = -1;
      double angle = 0.0;  // right-leg window angle to include
      double size = 1e9;   // degrees added
      bool move_off = true;
    } best;
    for (const int leg : {0, 1}) {
      // the right leg at theta and the left leg (theta + pi) see these states at rest
      const double sign = leg == 0 ? 1.0 : -1.0;
      float state[kMaxStateDim] = {static_cast<float>(sign * std::sin(theta)),
                                   static_cast<float>(sign * std::cos(theta)), 0.0f};
      float action[kMaxMuscles] = {};
      policy(state, action);
      const double angle = wrapDegrees(deg + (leg == 0 ? 0.0 : 180.0));
      for (int m = 0; m < muscles; ++m) {
        if (action[m] < threshold) continue;
        const StimulationWindow* w = pattern.window(static_cast<MuscleGroup>(m));
        if (w == nullptr) {
          if (best.size > 1.0) best = {m, angle, 1.0, true};
          continue;
        }
        const double after_off = wrapDegrees(angle - w->off_deg) + 1.0;  // later OFF
        const double before_on = wrapDegrees(w->on_deg - angle);         // earlier ON
        if (after_off < best.size) best = {m, angle, after_off, true};
        if (before_on < best.size) best = {m, angle, before_on, false};
      }
    }
    if (best.muscle < 0) continue;  // the policy itself would not start here
    StimulationWindow* w = nullptr;
    for (auto& candidate : pattern.muscles) {
      if (candidate.muscle == static_cast<MuscleGroup>(best.muscle)) w = &candidate;
    }
    if (w == nullptr) {
      pattern.muscles.push_back(
          {static_cast<MuscleGroup>(best.muscle), best.angle, wrapDegrees(best.angle + 1.0), 1.0});
    } else if (best.move_off) {
      w->off_deg = wrapDegrees(best.angle + 1.0);
    } else {
      w->on_deg = best.angle;
    }
  }
  return before - uncovered();
}

namespace {

// the curve -> one ON window per muscle at the threshold, then the start-up gaps closed
void thresholdCurve(ExtractedPattern& out, const Policy& policy, int muscles,
                    const ExtractionOptions& options) {
  for (int m = 0; m < muscles; ++m) {
    double on = 0.0, off = 0.0;
    if (thresholdInterval(out.curve.intensity[m], options.threshold, &on, &off)) {
      out.pattern.muscles.push_back({static_cast<MuscleGroup>(m), on, off, 1.0});
    }
  }
  if (options.close_start_gaps) {
    out.start_gap_closed_deg = closeStartGaps(out.pattern, policy, muscles, options.threshold);
  }
}

}  // namespace

ExtractedPattern extractPattern(const CyclingModel& model, const CyclingEnvConfig& env_config,
                                const Policy& policy, const ExtractionOptions& options) {
  CyclingEnvConfig config = env_config;
  config.episode_steps = 1 << 30;  // no time limit here
  CyclingEnv env(model, config);
  const int muscles = env.actionDim();
  const int warmup = static_cast<int>(std::lround(options.warmup_s / config.step_s));
  const int record = static_cast<int>(std::lround(options.record_s / config.step_s));
  ExtractedPattern out;
  // a start near a dead point may stall: try four start angles, keep the first that cycles
  for (int attempt = 0; attempt < 4 && !out.steady; ++attempt) {
    env.reset(attempt * kTwoPi / 4.0);
    PolicyCurve curve;
    std::vector<std::vector<int>> counts(muscles, std::vector<int>(curve.bins, 0));
    for (int m = 0; m < muscles; ++m) curve.intensity[m].assign(curve.bins, 0.0);
    float a_right[kMaxMuscles], a_left[kMaxMuscles];
    double cadence_sum = 0.0, start_angle = 0.0;
    for (int t = 0; t < warmup + record; ++t) {
      if (t == warmup) start_angle = env.crankAngle();
      const double theta = env.crankAngle();
      policy(env.rightState().values.data(), a_right);
      policy(env.leftState().values.data(), a_left);
      env.step(a_right, a_left);
      if (t >= warmup) {
        // the action is held over the step: credit every bin the crank sweeps during it
        const auto bin = [&](double angle) {
          double wrapped = std::fmod(angle, kTwoPi);
          if (wrapped < 0) wrapped += kTwoPi;
          return static_cast<int>(wrapped / kTwoPi * curve.bins) % curve.bins;
        };
        const double swept = env.crankAngle() - theta;
        const int span = swept > 0 ? static_cast<int>(swept / kTwoPi * curve.bins) : 0;
        for (int k = 0; k <= std::min(span, curve.bins - 1); ++k) {
          const int b = (bin(theta) + k) % curve.bins;
          for (int m = 0; m < muscles; ++m) {
            curve.intensity[m][b] += a_right[m];
            ++counts[m][b];
          }
        }
      }
      if (t >= warmup) cadence_sum += env.cadence();
    }
    const double revolutions = (env.crankAngle() - start_angle) / kTwoPi;
    averageBins(curve, counts, muscles);
    curve.steady_rpm = cadence_sum / record * 60.0 / kTwoPi;
    curve.revolutions = static_cast<int>(std::floor(revolutions));
    out.curve = curve;
    out.steady = revolutions >= 3.0;
  }
  out.pattern.name = "model-based";
  thresholdCurve(out, policy, muscles, options);
  return out;
}

ExtractedPattern extractPatternAtCadence(const Policy& policy, int muscles, double cadence_rad_s,
                                         double step_s, const ExtractionOptions& options) {
  muscles = std::clamp(muscles, 1, kMaxMuscles);
  ExtractedPattern out;
  PolicyCurve curve;
  std::vector<std::vector<int>> counts(muscles, std::vector<int>(curve.bins, 0));
  for (int m = 0; m < muscles; ++m) curve.intensity[m].assign(curve.bins, 0.0);
  const double omega = std::max(cadence_rad_s, 0.1);
  // whole revolutions, at least the recording time of the model-based extraction
  const double revolution_s = kTwoPi / omega;
  const int warmup = static_cast<int>(std::ceil(revolution_s / step_s));
  const int record = std::max(static_cast<int>(std::lround(options.record_s / step_s)),
                              static_cast<int>(std::ceil(3.0 * revolution_s / step_s)));
  float last_right[kMaxMuscles] = {}, last_left[kMaxMuscles] = {};
  float s_right[kMaxStateDim] = {}, s_left[kMaxStateDim] = {};
  float a_right[kMaxMuscles] = {}, a_left[kMaxMuscles] = {};
  for (int t = 0; t < warmup + record; ++t) {
    const double theta = omega * step_s * t;
    s_right[0] = static_cast<float>(std::sin(theta));
    s_right[1] = static_cast<float>(std::cos(theta));
    s_left[0] = -s_right[0];
    s_left[1] = -s_right[1];
    s_right[2] = s_left[2] = static_cast<float>(omega);
    for (int m = 0; m < muscles; ++m) {
      s_right[3 + m] = last_right[m];
      s_left[3 + m] = last_left[m];
    }
    policy(s_right, a_right);
    policy(s_left, a_left);
    for (int m = 0; m < muscles; ++m) {
      last_right[m] = std::clamp(a_right[m], 0.0f, 1.0f);
      last_left[m] = std::clamp(a_left[m], 0.0f, 1.0f);
    }
    if (t < warmup) continue;
    // the action is held over the step: credit every bin the crank sweeps during it
    const double from = std::fmod(theta, kTwoPi);
    const int first = static_cast<int>(from / kTwoPi * curve.bins) % curve.bins;
    const int span = static_cast<int>(omega * step_s / kTwoPi * curve.bins);
    for (int k = 0; k <= std::min(span, curve.bins - 1); ++k) {
      const int b = (first + k) % curve.bins;
      for (int m = 0; m < muscles; ++m) {
        curve.intensity[m][b] += last_right[m];
        ++counts[m][b];
      }
    }
  }
  averageBins(curve, counts, muscles);
  curve.steady_rpm = omega * 60.0 / kTwoPi;
  curve.revolutions = static_cast<int>(std::floor(record * step_s / revolution_s));
  out.curve = curve;
  out.steady = true;
  thresholdCurve(out, policy, muscles, options);
  return out;
}

ExtractedPattern extractPatternOnStates(const Policy& policy, int muscles,
                                        const std::vector<LegTransition>& transitions,
                                        const ExtractionOptions& options) {
  muscles = std::clamp(muscles, 1, kMaxMuscles);
  ExtractedPattern out;
  PolicyCurve curve;
  std::vector<std::vector<int>> counts(muscles, std::vector<int>(curve.bins, 0));
  for (int m = 0; m < muscles; ++m) curve.intensity[m].assign(curve.bins, 0.0);
  const auto angleOf = [](const LegState& s) {
    double theta = std::atan2(s.values[0], s.values[1]);  // [sin, cos] of the leg's angle
    if (theta < 0) theta += kTwoPi;
    return theta;
  };
  double cadence_sum = 0.0, swept_total = 0.0;
  float action[kMaxMuscles] = {};
  for (const LegTransition& t : transitions) {
    const double theta = angleOf(t.state);
    double swept = angleOf(t.next_state) - theta;
    if (swept < 0) swept += kTwoPi;
    if (swept > std::numbers::pi) swept = 0.0;  // backwards (or more than half a turn)
    policy(t.state.values.data(), action);
    const int first = static_cast<int>(theta / kTwoPi * curve.bins) % curve.bins;
    const int span = static_cast<int>(swept / kTwoPi * curve.bins);
    for (int k = 0; k <= std::min(span, curve.bins - 1); ++k) {
      const int b = (first + k) % curve.bins;
      for (int m = 0; m < muscles; ++m) {
        curve.intensity[m][b] += std::clamp(action[m], 0.0f, 1.0f);
        ++counts[m][b];
      }
    }
    cadence_sum += t.state.values[2];
    swept_total += swept;
  }
  averageBins(curve, counts, muscles);
  const double n = std::max<double>(1.0, static_cast<double>(transitions.size()));
  curve.steady_rpm = cadence_sum / n * 60.0 / kTwoPi;
  // both legs of a step sweep the same angle: count revolutions once
  curve.revolutions = static_cast<int>(std::floor(0.5 * swept_total / kTwoPi));
  out.curve = curve;
  out.steady = curve.revolutions >= 3;
  thresholdCurve(out, policy, muscles, options);
  return out;
}

}  // namespace fes::rl
