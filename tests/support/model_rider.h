#pragma once
// The virtual rider "model" on the shipped default setup: identical to the model, noise-free
// and without fatigue, so the same pattern rides the same from the same angle (exact
// answers for the start check and the ceiling search); and the circular distance of two
// crank angles. Devices tests only (links fescycle_devices).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "shipped_resources.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::testing {

inline std::unique_ptr<devices::VirtualRig> modelRider() {
  auto rig = devices::VirtualRig::create(shippedDefaultSetup(), "model", {},
                                         devices::limitsFromSettings({}, "default").value());
  EXPECT_TRUE(rig) << rig.error();
  return std::move(rig).value();
}

// |a - b| around the crank, in [0, 180] deg
inline double circularGapDeg(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

}  // namespace fes::testing
