#pragma once
// Cadence units: the engine integrates in rad/s, people and recordings read RPM.
#include <numbers>

namespace fes {

inline constexpr double kRadPerSecondPerRpm = 2.0 * std::numbers::pi / 60.0;
inline constexpr double kRpmPerRadPerSecond = 60.0 / (2.0 * std::numbers::pi);

}  // namespace fes
