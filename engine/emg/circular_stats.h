#pragma once
// Statistics of crank angles on the circle: 350 deg and 10 deg average to 0 deg, not 180.
#include <span>

namespace fes::emg {

struct CircularSummary {
  double mean_deg = 0.0;   // direction of the mean unit vector, [0, 360)
  double sd_deg = 0.0;     // circular standard deviation sqrt(-2 ln R), in deg
  double resultant = 0.0;  // R, the mean unit vector's length in [0, 1] (1 = all equal)
};

// Angles in deg (any real values). An empty span gives the zero summary.
CircularSummary circularSummary(std::span<const double> angles_deg);

}  // namespace fes::emg
