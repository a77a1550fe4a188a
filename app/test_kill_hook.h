#pragma once
// A test hook: FESCYCLE_TEST_KILL_AT makes `fescycle --headless` kill itself (SIGKILL, no
// clean-up, as a crash or a power cut would) at a deterministic point, so tests can check
// that a re-run resumes from the last completed stage:
//   FESCYCLE_TEST_KILL_AT=training:<episode>        when SAC finishes that episode
//   FESCYCLE_TEST_KILL_AT=session:<k>:<sample>      at that sample (1-based) of session k
// Unset or unparseable: no hook. Lives in the app, never in the engine's logic.
#include <string>

#include "project/stages.h"

namespace fes::app {

class TestKillHook {
 public:
  // Reads FESCYCLE_TEST_KILL_AT.
  TestKillHook();
  // Wraps the context's callbacks for a stage call of `stage` so the hook fires there.
  void arm(project::StageContext* context, const project::NextStage& stage);

 private:
  std::string kind_;  // "training", "session" or empty
  int session_ = 0, at_ = 0;
  int samples_ = 0;
};

}  // namespace fes::app
