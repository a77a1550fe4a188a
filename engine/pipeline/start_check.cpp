#include "pipeline/start_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fes::pipeline {
namespace {

// max - min over the rides that started (0 with fewer than two)
double startedRange(const std::vector<double>& rpm) {
  std::vector<double> started;
  for (double x : rpm) {
    if (startsCycling(x)) started.push_back(x);
  }
  if (started.empty()) return 0.0;
  const auto [lo, hi] = std::minmax_element(started.begin(), started.end());
  return *hi - *lo;
}

std::string degrees(const std::vector<double>& angles) {
  std::string text;
  for (size_t k = 0; k < angles.size(); ++k) {
    text += (k == 0                   ? ""
             : k + 1 == angles.size() ? " and "
                                      : ", ") +
            std::to_string(static_cast<int>(std::lround(angles[k])));
  }
  return text + " deg";
}

}  // namespace

double cyclingMean(const std::vector<double>& rpm_per_start) {
  double sum = 0.0;
  for (double x : rpm_per_start) sum += startsCycling(x) ? x : 0.0;
  return rpm_per_start.empty() ? 0.0 : sum / static_cast<double>(rpm_per_start.size());
}

std::vector<double> checkStartAngles(int count) {
  std::vector<double> angles;
  for (int k = 0; k < count; ++k) angles.push_back(360.0 * (k + 0.5) / count);
  return angles;
}

RepeatComparison compareRepeats(const std::vector<double>& model_based_rpm,
                                const std::vector<double>& fine_tuned_rpm) {
  RepeatComparison c;
  c.model_based_rpm = cyclingMean(model_based_rpm);
  c.fine_tuned_rpm = cyclingMean(fine_tuned_rpm);
  c.spread_rpm = std::max(startedRange(model_based_rpm), startedRange(fine_tuned_rpm));
  c.gain_rpm = c.fine_tuned_rpm - c.model_based_rpm;
  c.gain_percent =
      startsCycling(c.model_based_rpm) ? 100.0 * (c.fine_tuned_rpm / c.model_based_rpm - 1.0) : 0.0;
  const size_t n = std::min(model_based_rpm.size(), fine_tuned_rpm.size());
  for (size_t k = 0; k < n; ++k) {
    c.model_based_start_failures += startsCycling(model_based_rpm[k]) ? 0 : 1;
    c.fine_tuned_start_failures += startsCycling(fine_tuned_rpm[k]) ? 0 : 1;
    c.new_start_failures +=
        startsCycling(model_based_rpm[k]) && !startsCycling(fine_tuned_rpm[k]) ? 1 : 0;
  }
  c.comparable = startsCycling(std::max(c.model_based_rpm, c.fine_tuned_rpm));
  c.win = c.comparable && c.new_start_failures == 0 && c.gain_rpm > c.spread_rpm;
  c.loss = c.comparable && (c.new_start_failures > 0 || -c.gain_rpm > c.spread_rpm);
  return c;
}

bool startCheckDeliversFineTuned(const std::vector<double>& model_based_rpm,
                                 const std::vector<double>& fine_tuned_rpm) {
  // The check guards against a loss; it is not a second hurdle. The fine-tuned pattern is
  // what the rider's own sessions support, so it is delivered unless the check says it
  // loses: a new start failure, or slower beyond the check's spread. A start gained counts,
  // even at a slower steady cadence (a rider the model-based pattern cannot start from some
  // angles needs a push there). Chosen on riders 1-10 (CQL.md, "Fifth pass"): demanding a
  // win kept 5 rider-seeds of 20 on the model-based pattern instead of 1, among them 3
  // fine-tuned wins (one +10 %), and spared no loss. Demanding "no slower where both
  // start" kept riders 24 and 30 (seed 2) from start rescues.
  return !compareRepeats(model_based_rpm, fine_tuned_rpm).loss;
}

namespace {

// The check angles `first` started the rider from and `second` did not.
std::vector<double> startedOnlyBy(const StartCheck& check, const std::vector<double>& first,
                                  const std::vector<double>& second) {
  std::vector<double> angles;
  for (size_t k = 0; k < check.start_deg.size(); ++k) {
    if (startsCycling(first[k]) && !startsCycling(second[k])) angles.push_back(check.start_deg[k]);
  }
  return angles;
}

}  // namespace

std::vector<double> newStartFailureAngles(const StartCheck& check) {
  return startedOnlyBy(check, check.model_based_rpm, check.fine_tuned_rpm);
}

std::vector<double> rescuedStartAngles(const StartCheck& check) {
  return startedOnlyBy(check, check.fine_tuned_rpm, check.model_based_rpm);
}

void judgeStartCheck(StartCheck* check) {
  check->comparison = compareRepeats(check->model_based_rpm, check->fine_tuned_rpm);
  const RepeatComparison& c = check->comparison;
  check->allows_fine_tuned = c.new_start_failures == 0;
  check->prefers_fine_tuned = check->allows_fine_tuned &&
                              c.fine_tuned_start_failures < c.model_based_start_failures &&
                              c.fine_tuned_rpm > c.model_based_rpm;
}

StartCheckVerdict startCheckVerdict(const StartCheck& check) {
  if (check.comparison.new_start_failures > 0) return StartCheckVerdict::start_lost;
  if (!check.comparison.comparable) return StartCheckVerdict::nobody_started;
  return check.prefers_fine_tuned ? StartCheckVerdict::start_rescued
                                  : StartCheckVerdict::no_start_lost;
}

std::string describeStartCheck(const StartCheck& check) {
  char head[96];
  std::snprintf(head, sizeof head, "start check (%.0f-s rides from %s): ", check.ride_s,
                degrees(check.start_deg).c_str());
  const RepeatComparison& c = check.comparison;
  std::string text = head;
  const StartCheckVerdict verdict = startCheckVerdict(check);
  if (verdict == StartCheckVerdict::start_lost) {
    text += "the fine-tuned pattern did not start the rider from " +
            degrees(newStartFailureAngles(check)) + ", where the model-based one did";
  } else if (verdict == StartCheckVerdict::nobody_started) {
    text += "neither pattern started the rider";
  } else {
    char line[160];
    std::snprintf(line, sizeof line,
                  "the fine-tuned pattern rode %.1f RPM against the model-based %.1f "
                  "(spread %.1f RPM)",
                  c.fine_tuned_rpm, c.model_based_rpm, c.spread_rpm);
    text += line;
    if (c.fine_tuned_start_failures < c.model_based_start_failures) {
      text += ", and started the rider from more angles";
    }
  }
  text += check.prefers_fine_tuned  ? "; the fine-tuned pattern is recommended"
          : check.allows_fine_tuned ? "; the fine-tuned pattern may be recommended"
                                    : "; the model-based pattern is recommended";
  return text;
}

}  // namespace fes::pipeline
