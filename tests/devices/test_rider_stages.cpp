// The pipeline's rider stages (ten sessions -> transitions -> CQL -> evaluations) on a
// virtual rider, from a given model-based agent and pattern: the sessions' reward is
// cadence(t+1) - beta_s sum a^2 with beta_s = finetune_beta when set, beta otherwise
// (CQL.md, "The effort penalty on slow riders"); an out-of-range beta is refused.
#include <gtest/gtest.h>

#include <optional>

#include "../support/reduced_method.h"
#include "../support/shipped_resources.h"
#include "pipeline/pipeline.h"
#include "virtual_rig/virtual_rig.h"

namespace {

using namespace fes;

using fes::testing::untrainedAgentWithShippedPattern;

pipeline::PipelineOptions reducedOptions() {
  pipeline::PipelineOptions options;
  options.muscles = 2;
  options.beta = 1.0;
  options.finetune.gradient_steps = 10;
  options.evaluation_s = 5.0;
  return options;
}

TEST(RiderStages, SessionRewardUsesFinetuneBetaWhenSetAndBetaOtherwise) {
  const rl::TrainingResult training = untrainedAgentWithShippedPattern();
  for (const std::optional<double> finetune_beta : {std::optional<double>{}, std::optional(0.3)}) {
    auto rig =
        devices::VirtualRig::create(fes::testing::shippedDefaultSetup(), "typical", {},
                                    devices::limitsFromSettings({}, "default settings").value());
    ASSERT_TRUE(rig) << rig.error();
    pipeline::PipelineOptions options = reducedOptions();
    options.finetune_beta = finetune_beta;
    const double beta_s = finetune_beta.value_or(options.beta);
    EXPECT_DOUBLE_EQ(pipeline::sessionRewardBeta(options), beta_s);
    const auto result = pipeline::runRiderStages(*rig.value(), options, training);
    ASSERT_TRUE(result) << result.error();
    ASSERT_GT(result->transitions.size(), 1000u);
    double largest_penalty = 0.0;
    for (const rl::LegTransition& t : result->transitions) {
      const double penalty = double(t.action[0]) * t.action[0] + double(t.action[1]) * t.action[1];
      largest_penalty = std::max(largest_penalty, penalty);
      const double cadence_next = t.next_state.values[2];  // rad/s
      ASSERT_NEAR(t.reward, cadence_next - beta_s * penalty, 1e-4);
    }
    // the shipped pattern stimulates, so the penalty term is exercised
    EXPECT_GT(largest_penalty, 0.9);
  }
}

TEST(RiderStages, BetaOutsideItsRangeIsRefusedBeforeAnySession) {
  const rl::TrainingResult training = untrainedAgentWithShippedPattern();
  for (const double bad : {-0.1, 10.5}) {
    auto rig =
        devices::VirtualRig::create(fes::testing::shippedDefaultSetup(), "typical", {},
                                    devices::limitsFromSettings({}, "default settings").value());
    ASSERT_TRUE(rig) << rig.error();
    pipeline::PipelineOptions options = reducedOptions();
    options.finetune_beta = bad;
    const auto result = pipeline::runRiderStages(*rig.value(), options, training);
    ASSERT_FALSE(result);
    EXPECT_NE(result.error().find("finetune_beta"), std::string::npos) << result.error();
    EXPECT_NE(result.error().find("[0, 10]"), std::string::npos) << result.error();
  }
}

}  // namespace
