#include "project/test_kill_hook.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "project/run_rows.h"

namespace fes::project {

namespace {

[[noreturn]] void killNow(const std::string& where) {
  std::fprintf(stderr, "\nfescycle: FESCYCLE_TEST_KILL_AT: killed at %s\n", where.c_str());
  std::fflush(stderr);
  std::raise(SIGKILL);
  std::_Exit(137);  // not reached
}

}  // namespace

TestKillHook::TestKillHook() {
  const char* value = std::getenv("FESCYCLE_TEST_KILL_AT");
  if (value == nullptr) return;
  std::string text(value);
  for (char& c : text) {
    if (c == ':') c = ' ';
  }
  std::istringstream in(text);
  std::string kind;
  in >> kind;
  if (kind == "training" && (in >> at_) && at_ > 0) {
    kind_ = kind;
  } else if (kind == "session" && (in >> session_ >> at_) && session_ > 0 && at_ > 0) {
    kind_ = kind;
  } else if (kind == "commit" && (in >> commit_stage_)) {
    if (commit_stage_ != "session" || ((in >> session_) && session_ > 0)) kind_ = kind;
  } else if (kind == "outputs" && (in >> at_) && at_ > 0) {
    kind_ = kind;
  }
}

void TestKillHook::armCommit(store::Store& db, const NextStage& stage) {
  const bool here = kind_ == "commit" && commit_stage_ == toString(stage.stage) &&
                    (stage.stage != StageId::session || stage.session_ordinal == session_);
  if (!here) {
    db.setCommitHook(nullptr);
    return;
  }
  const std::string where = "the commit of " + detail::stageName(stage);
  commit_kill_ = [where] { killNow(where); };
  db.setCommitHook(&commit_kill_);
}

std::function<void(const std::string&)> TestKillHook::outputStep() {
  if (kind_ != "outputs") return nullptr;
  return [this](const std::string& step) {
    if (++samples_ >= at_) {
      killNow("output step " + std::to_string(samples_) + " (" + step + ")");
    }
  };
}

void TestKillHook::arm(StageContext* context, const NextStage& stage) {
  if (kind_ == "training" && stage.stage == StageId::training) {
    auto inner = context->episode;
    context->episode = [this, inner](int episode, int max_episodes, double r, double best) {
      if (inner) inner(episode, max_episodes, r, best);
      if (episode >= at_) killNow("training episode " + std::to_string(episode));
    };
  }
  if (kind_ == "session" && stage.stage == StageId::session && stage.session_ordinal == session_) {
    samples_ = 0;
    auto inner = context->ride;
    context->ride = [this, inner](double t, double rpm, double angle) {
      if (inner) inner(t, rpm, angle);
      if (++samples_ >= at_) {
        killNow("session " + std::to_string(session_) + " sample " + std::to_string(samples_));
      }
    };
  }
}

}  // namespace fes::project
