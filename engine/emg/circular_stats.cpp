#include "emg/circular_stats.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "pattern/pattern.h"

namespace fes::emg {

CircularSummary circularSummary(std::span<const double> angles_deg) {
  if (angles_deg.empty()) return {};
  constexpr double kRad = std::numbers::pi / 180.0;
  double sum_cos = 0.0, sum_sin = 0.0;
  for (const double a : angles_deg) {
    sum_cos += std::cos(a * kRad);
    sum_sin += std::sin(a * kRad);
  }
  const double count = static_cast<double>(angles_deg.size());
  CircularSummary summary;
  summary.resultant = std::min(1.0, std::hypot(sum_cos, sum_sin) / count);
  summary.mean_deg = wrapDegrees(std::atan2(sum_sin, sum_cos) / kRad);
  summary.sd_deg =
      summary.resultant > 0.0 ? std::sqrt(-2.0 * std::log(summary.resultant)) / kRad : INFINITY;
  return summary;
}

}  // namespace fes::emg
