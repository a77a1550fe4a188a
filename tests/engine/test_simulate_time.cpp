// The simulated time is counted in stimulator updates (updates x update period), not summed
// physics step by physics step: `fescycle simulate --seconds 10 --json` says "seconds":
// 10.0, not 10.000000000000213 (issue 17), and every trace sample's time is its update count
// times the period, exactly. The dynamics never read the time, so cadence, revolutions and
// loop error are as before (compared with the summed-time build when the change was made).
#include <gtest/gtest.h>

#include <vector>

#include "sim/simulate.h"

namespace {

fes::CyclingModel defaultModel() {
  const auto setup = fes::loadSetup(std::string(FES_RESOURCES_DIR) + "/setups/default.json");
  EXPECT_TRUE(setup) << setup.error();
  auto model = fes::CyclingModel::build(setup.value());
  EXPECT_TRUE(model) << model.error();
  return std::move(model).value();
}

fes::Pattern defaultPattern() {
  const auto p = fes::loadPattern(std::string(FES_RESOURCES_DIR) + "/patterns/default.json");
  EXPECT_TRUE(p) << p.error();
  return p.value();
}

TEST(SimulateTime, TheReportedSecondsAreTheRequestedOnes) {
  const auto model = defaultModel();
  const auto pattern = defaultPattern();
  for (const double seconds : {10.0, 6.0, 2.5, 0.1}) {
    fes::SimulationOptions o;
    o.seconds = seconds;
    const auto summary = fes::simulatePattern(model, pattern, o);
    std::printf("--seconds %g: %.17g s simulated, %.2f RPM\n", seconds, summary.seconds,
                summary.mean_rpm);
    EXPECT_EQ(summary.seconds, seconds);  // exactly: 10 is 10, not 10 + 2e-13
  }
}

TEST(SimulateTime, EachTraceSampleIsItsUpdateCountTimesThePeriod) {
  const auto model = defaultModel();
  fes::SimulationOptions o;
  o.seconds = 3.0;
  std::vector<double> times;
  fes::simulatePattern(model, defaultPattern(), o,
                       [&](const fes::TraceSample& s) { times.push_back(s.time_s); });
  ASSERT_EQ(times.size(), 120u);
  for (std::size_t k = 0; k < times.size(); ++k) {
    ASSERT_EQ(times[k], static_cast<double>(k + 1) * o.pattern_update_s) << "sample " << k;
  }
  EXPECT_EQ(times.back(), 3.0);
}

}  // namespace
