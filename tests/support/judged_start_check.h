#pragma once
// A start check built by hand (10-s rides from 60, 180 and 300 deg, these cadences) and
// judged by the engine, for tests of what is said about it.
#include <utility>
#include <vector>

#include "pipeline/start_check.h"

namespace fes::testing {

inline pipeline::StartCheck judgedStartCheck(std::vector<double> model_based_rpm,
                                             std::vector<double> fine_tuned_rpm) {
  pipeline::StartCheck c;
  c.ride_s = 10.0;
  c.start_deg = pipeline::checkStartAngles(3);
  c.model_based_rpm = std::move(model_based_rpm);
  c.fine_tuned_rpm = std::move(fine_tuned_rpm);
  pipeline::judgeStartCheck(&c);
  return c;
}

}  // namespace fes::testing
