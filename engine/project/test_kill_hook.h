#pragma once
// A TEST HOOK, not part of the method: FESCYCLE_TEST_KILL_AT makes the process that runs
// the stages (`fescycle --headless`, or the setup wizard's stage worker) kill itself
// (SIGKILL, no clean-up, as a crash or a power cut would) at a deterministic point, so
// tests can check that the next start resumes from the last completed stage:
//   FESCYCLE_TEST_KILL_AT=training:<episode>        when SAC finishes that episode
//   FESCYCLE_TEST_KILL_AT=session:<k>:<sample>      at that sample (1-based) of session k
//   FESCYCLE_TEST_KILL_AT=commit:<stage>            inside the commit of that stage's outputs
//                                                   (training, session:<k>, finetuning,
//                                                   evaluation), before it is durable
//   FESCYCLE_TEST_KILL_AT=outputs:<step>            at that step (1-based) of moving the
//                                                   report files into DIR (--headless)
// Unset or unparseable: no hook. It only reads that environment variable and wraps a
// StageContext's callbacks; the stages themselves never call it. Callers: the stage loop
// of app/headless_command.cpp and ui/wizard/stage_worker.cpp, each once per stage call.
#include <functional>
#include <string>

#include "project/stages.h"

namespace fes::project {

class TestKillHook {
 public:
  // Reads FESCYCLE_TEST_KILL_AT.
  TestKillHook();
  // True when FESCYCLE_TEST_KILL_AT asked for a kill point (arm() may then wrap callbacks).
  bool active() const { return !kind_.empty(); }
  // Wraps the context's callbacks for a stage call of `stage` so the hook fires there.
  // The wrapped callbacks refer to this object: it must outlive the stage call.
  void arm(StageContext* context, const NextStage& stage);
  // For a stage call of `stage`: the commit hook of `db` that kills in that stage's commit
  // (commit:...), or none. Call before each stage call; the hook refers to this object.
  void armCommit(store::Store& db, const NextStage& stage);
  // The callback for each step of writing the outputs (outputs:<step>), else null.
  std::function<void(const std::string& step)> outputStep();

 private:
  std::string kind_;          // "training", "session", "commit", "outputs" or empty
  std::string commit_stage_;  // commit: the stage whose commit is killed
  int session_ = 0, at_ = 0;
  int samples_ = 0;
  std::function<void()> commit_kill_;
};

}  // namespace fes::project
