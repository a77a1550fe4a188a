#pragma once
// How the wizard runs: where the rider projects live, and the reduced test budget.
//
// Reduced budget (`fescycle --gui --test-budget`, or the environment variable
// FESCYCLE_TEST_BUDGET=1): 40 SAC episodes with one learner, 100 CQL gradient steps,
// 10-s evaluations and sessions played as fast as the CPU allows. It is the same as
//   fescycle --headless --max-episodes 40 --learners 1 --finetune-steps 100
//            --evaluation-seconds 10 [--seed N] [--muscles M] [--beta B]
// so a project the wizard makes on it holds the patterns that command learns. Forty, so
// that the pages a test drives show a real ride: one learner's shorter budgets often learn
// a pattern that does not cycle on the default setup (seed 1, beta 0.1: 10 episodes keep
// both channels on, 0 RPM; beta 1 before the delayed actor: 20 episodes 0 RPM, 30 stall
// from session 2), while forty cycle (beta 0.1: 46 RPM, all ten sessions; beta 1: 34 RPM,
// five of the ten sessions' variants stall). For tests and rehearsals only: forty episodes
// of one learner do not learn the pattern a rider should ride.
#include <QString>
#include <QStringList>
#include <cstdint>

#include "pipeline/pipeline.h"

namespace fes::ui {

struct WizardConfig {
  QString projects_dir;      // *.fescycle rider projects
  bool test_budget = false;  // the reduced budget above
  std::uint64_t seed = 1;    // the method's seed (as --headless --seed)
  // the shipped resources (resources/dds/loopback.xml: the bus's default profile)
  QString resources_dir;
};

// True when FESCYCLE_TEST_BUDGET is set to a non-empty value other than "0".
bool testBudgetFromEnvironment();
// QStandardPaths::AppDataLocation + "/riders".
QString defaultProjectsDir();

// The engine's options for a new run: the defaults, or the reduced budget; muscles, the
// reward beta and the seed as chosen.
pipeline::PipelineOptions wizardPipelineOptions(const WizardConfig& options, int muscles,
                                                double beta);

// The purposes the Train page offers, and their reward weight beta (see the comment in
// wizard_config.cpp for why these two values).
enum class Purpose { speed, endurance };
double betaFor(Purpose purpose);

}  // namespace fes::ui
