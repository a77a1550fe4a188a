// `fescycle --headless --devices dds` against a running fescycle-bike-sim completes the
// method, and its results match the in-process run on the same rider (typical) within the
// sensor's noise. "The sensor's noise" is measured, not assumed: the same method runs in
// process on the same rider with its own sensor-noise stream (typical = stream 101, the
// bike-sim's) and five others (typical:1 .. typical:5). Training is model-based and never
// touches the rig, so the model-based pattern must be identical to the bit; each session's
// mean cadence must lie within the in-process sessions' spread; the fine-tuned pattern (CQL
// on the ten sessions, so on data that differ by the noise) must ride within the spread of
// the six in-process fine-tuned patterns. Real time: ten 10-s sessions and two 10-s
// evaluations on the bus take about two minutes, so this is labelled `study` (ctest
// --preset study), not CI.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../support/child_process.h"
#include "../support/cli_run.h"
#include "../support/dds_domains.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// One learner on a 40-episode floor gives a pattern that pedals every session (the
// 10-episode budget of the smoke tests leaves half the sessions stalled, so CQL would
// learn from junk); fine-tuning at its default number of steps.
const std::string kBudget =
    "--headless --seed 1 --learners 1 --max-episodes 40 --evaluation-seconds 10 --no-png";

struct Spread {
  double mean = 0.0, sd = 0.0, lo = 0.0, hi = 0.0;
};

Spread spreadOf(const std::vector<double>& v) {
  Spread s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / static_cast<double>(v.size() - 1));
  s.lo = *std::min_element(v.begin(), v.end());
  s.hi = *std::max_element(v.begin(), v.end());
  return s;
}

// The typical rider's crank sensor: cadence noise SD 0.5 RPM per reading
// (devices/virtual_cyclist/rider_truth.cpp, typicalSensor).
constexpr double kSensorCadenceNoise_rpm = 0.5;

// Within the sensor's noise: |x - mean of the noise streams| no more than 3 SD of their
// spread, their range, or 3 SD of one sensor reading, whichever is largest. The last is
// the floor because the bus adds what the noise streams do not vary: the phase of the
// 5-ms encoder samples against the 25-ms control loop and 0.2-2 ms of transport, so the
// controller sees the crank 0-7 ms later than in process (measured: DDS sessions and
// evaluations -0.2..+1.0 RPM from the streams' mean, most of them faster).
bool withinNoise(double x, const Spread& s) {
  const double band = std::max({3.0 * s.sd, s.hi - s.lo, 3.0 * kSensorCadenceNoise_rpm});
  return std::abs(x - s.mean) <= band;
}

Json report(const fs::path& out) { return Json::parse(fes::testing::slurp(out / "report.json")); }

TEST(DdsStudyHeadless, TheMethodOnTheBikeSimMatchesTheInProcessRunWithinTheSensorsNoise) {
  const fs::path dir = fes::testing::scratchPath("fescycle_dds_study", "run");
  fs::remove_all(dir);
  const int domain = fes::testing::ddsDomainFor(fes::testing::kDdsStudyDomains);
  fes::testing::ChildProcess bike({FES_BIKE_SIM_BIN, "--domain", std::to_string(domain), "--rider",
                                   "typical", "--duration", "900"});
  const auto t0 = std::chrono::steady_clock::now();
  const auto dds =
      fes::testing::runFescycle(kBudget + " --devices dds --domain " + std::to_string(domain) +
                                    " --out " + (dir / "dds").string(),
                                dir / "dds_io");
  const double dds_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int bike_exit_code = bike.stop();
  ASSERT_EQ(dds.exit_code, 0) << dds.err;
  EXPECT_EQ(bike_exit_code, 0) << "the bike shut down cleanly";
  std::printf("[ measured ] method on the DDS bike-sim: %.1f s wall\n", dds_s);

  // typical = the bike-sim's noise stream (101) first, then five other streams
  const std::vector<std::string> riders{"typical",   "typical:1", "typical:2",
                                        "typical:3", "typical:4", "typical:5"};
  std::vector<Json> local;
  for (const auto& rider : riders) {
    const fs::path out = dir / ("local_" + std::to_string(local.size()));
    const auto run =
        fes::testing::runFescycle(kBudget + " --cyclist " + rider + " --out " + out.string(),
                                  dir / ("local_io_" + std::to_string(local.size())));
    ASSERT_EQ(run.exit_code, 0) << rider << ": " << run.err;
    local.push_back(report(out));
  }
  const Json b = report(dir / "dds");
  const Json& a = local.front();

  // training never touches the rig: the same pattern to the bit
  EXPECT_EQ(a["model_based"]["pattern"], b["model_based"]["pattern"]);
  for (const auto& r : local) EXPECT_EQ(r["model_based"]["pattern"], b["model_based"]["pattern"]);

  ASSERT_EQ(a["sessions"].size(), b["sessions"].size());
  for (std::size_t i = 0; i < b["sessions"].size(); ++i) {
    std::vector<double> rpm;
    for (const auto& r : local) rpm.push_back(r["sessions"][i]["mean_rpm"].get<double>());
    const Spread s = spreadOf(rpm);
    const auto& y = b["sessions"][i];
    const double dds_rpm = y["mean_rpm"].get<double>();
    std::printf(
        "[ measured ] session %2zu: in-process %.2f RPM (noise streams: mean %.2f, SD %.2f, "
        "%.2f..%.2f), DDS %.2f RPM%s\n",
        i + 1, rpm.front(), s.mean, s.sd, s.lo, s.hi, dds_rpm,
        y["stopped_by_safety"].get<bool>() ? " (stopped)" : "");
    EXPECT_EQ(a["sessions"][i]["stopped_by_safety"], y["stopped_by_safety"]) << "session " << i + 1;
    EXPECT_EQ(a["sessions"][i].value("stop_reason", ""), y.value("stop_reason", ""))
        << "session " << i + 1;
    EXPECT_TRUE(withinNoise(dds_rpm, s)) << "session " << i + 1;
  }

  for (const char* label : {"model_based", "fine_tuned"}) {
    std::vector<double> rpm;
    for (const auto& r : local) rpm.push_back(r[label]["mean_rpm"].get<double>());
    const Spread s = spreadOf(rpm);
    const double dds_rpm = b[label]["mean_rpm"].get<double>();
    std::printf(
        "[ measured ] %s evaluation: in-process %.2f RPM (noise streams: mean %.2f, SD %.2f, "
        "%.2f..%.2f), DDS %.2f RPM\n",
        label, rpm.front(), s.mean, s.sd, s.lo, s.hi, dds_rpm);
    EXPECT_TRUE(withinNoise(dds_rpm, s)) << label;
  }
  if (HasFailure()) {
    // what the bus said (stops, their causes and the stream's counts), and the runs kept
    std::printf("DDS run's stderr:\n%s\nkept: %s\n", dds.err.c_str(), dir.c_str());
  } else {
    fs::remove_all(dir);
  }
}

}  // namespace
