// `fescycle --headless --devices dds` against a running fescycle-bike-sim completes the
// method, and its sessions match the in-process run on the same rider (typical) within
// the sensor's noise: the same sessions stopped by the safety layer, for the same reason,
// and each session's mean cadence within 2 RPM. Real time: ten 10-s sessions and two 5-s
// evaluations take about 100 s, so this is labelled `study` (ctest --preset study), not CI.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "../support/child_process.h"
#include "../support/cli_run.h"
#include "../support/dds_domains.h"

namespace {

namespace fs = std::filesystem;

const std::string kBudget =
    "--headless --seed 1 --beta 0.1 --learners 1 --max-episodes 10 --finetune-steps 10 "
    "--evaluation-seconds 5 --no-png";

TEST(DdsStudyHeadless, TheMethodOnTheBikeSimMatchesTheInProcessRun) {
  const fs::path dir = fes::testing::scratchPath("fescycle_dds_study", "run");
  fs::remove_all(dir);
  const int domain = fes::testing::ddsDomainFor(fes::testing::kDdsStudyDomains);
  fes::testing::ChildProcess bike({FES_BIKE_SIM_BIN, "--domain", std::to_string(domain), "--rider",
                                   "typical", "--duration", "600"});
  const auto t0 = std::chrono::steady_clock::now();
  const auto dds =
      fes::testing::runFescycle(kBudget + " --devices dds --domain " + std::to_string(domain) +
                                    " --out " + (dir / "dds").string(),
                                dir / "dds_io");
  const double dds_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int bike_exit_code = bike.stop();
  ASSERT_EQ(dds.exit_code, 0) << dds.err;
  EXPECT_EQ(bike_exit_code, 0) << "the bike shut down cleanly";
  const auto local = fes::testing::runFescycle(
      kBudget + " --cyclist typical --out " + (dir / "local").string(), dir / "local_io");
  ASSERT_EQ(local.exit_code, 0) << local.err;

  const auto a = nlohmann::json::parse(fes::testing::slurp(dir / "local" / "report.json"));
  const auto b = nlohmann::json::parse(fes::testing::slurp(dir / "dds" / "report.json"));
  ASSERT_EQ(a["sessions"].size(), b["sessions"].size());
  std::printf("[ measured ] method on the DDS bike-sim: %.1f s wall\n", dds_s);
  for (std::size_t i = 0; i < a["sessions"].size(); ++i) {
    const auto& x = a["sessions"][i];
    const auto& y = b["sessions"][i];
    std::printf("[ measured ] session %zu: in-process %.2f RPM, DDS %.2f RPM%s\n", i + 1,
                x["mean_rpm"].get<double>(), y["mean_rpm"].get<double>(),
                y["stopped_by_safety"].get<bool>() ? " (stopped)" : "");
    EXPECT_EQ(x["stopped_by_safety"], y["stopped_by_safety"]) << "session " << i + 1;
    EXPECT_EQ(x.value("stop_reason", ""), y.value("stop_reason", "")) << "session " << i + 1;
    EXPECT_NEAR(x["mean_rpm"].get<double>(), y["mean_rpm"].get<double>(), 2.0)
        << "session " << i + 1;
  }
  const double ma = a["model_based"]["mean_rpm"].get<double>();
  const double mb = b["model_based"]["mean_rpm"].get<double>();
  std::printf("[ measured ] model-based evaluation: in-process %.2f RPM, DDS %.2f RPM\n", ma, mb);
  EXPECT_NEAR(ma, mb, 3.0);
  fs::remove_all(dir);
}

}  // namespace
