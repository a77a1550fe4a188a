// Crash campaign for the setup wizard: a wizard process that rides the rehearsal rider
// "Alex" through every page (offscreen, reduced budget, seed 1) is killed with SIGKILL again
// and again, and each time a new wizard process reopens the rider ("Continue a rider") and
// continues, until the Compare page has evaluated. The wizard process is this test binary
// run again in child mode (FES_WIZARD_CAMPAIGN_CHILD=<projects dir>): the real SetupWizard,
// its pages, stage worker and rig, driven by keys and buttons as a person would, printing
// "wizard-child: begun <stage>" when it starts one. Kills come from outside at a random part
// (fixed seed) of the aimed stage -- of its progress for training and fine-tuning, of its
// length in an uninterrupted child of the same seed for a session and the evaluation --
// plus one inside a session's commit (the stage worker arms FESCYCLE_TEST_KILL_AT,
// engine/project/test_kill_hook.h). After each kill the project file is checked (integrity, no
// session twice or lost) and the next wizard must reopen on the stage the kill interrupted; the
// final project equals the uninterrupted one's to the bit (sessions, transitions, patterns, agents,
// evaluations), the fine-tuning computed from exactly the ten stored sessions' transitions.
#include <signal.h>

#include <QApplication>
#include <QCheckBox>
#include <QDir>
#include <QElapsedTimer>
#include <QTreeWidget>
#include <QtTest>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "../support/child_process.h"
#include "../support/project_sql.h"
#include "project/rider_project.h"
#include "project/stages.h"
#include "wizard/compare_page.h"
#include "wizard/finetune_page.h"
#include "wizard/rig_page.h"
#include "wizard/sessions_page.h"
#include "wizard/stage_worker.h"
#include "wizard/train_page.h"
#include "wizard/welcome_page.h"
#include "wizard_test_support.h"

using namespace fes;
using namespace fes::ui;
using namespace fes::ui::test;

namespace {

constexpr unsigned kCampaignSeed = 20261217;
constexpr const char* kChildEnv = "FES_WIZARD_CAMPAIGN_CHILD";
constexpr auto kChildTimeout = std::chrono::seconds(240);
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string stageLabel(const project::NextStage& next) {
  std::string label = project::toString(next.stage);
  if (next.stage == project::StageId::session) label += " " + std::to_string(next.session_ordinal);
  return label;
}

// The one rider project in a projects folder.
QString projectFile(const QString& projects) {
  const QStringList files = QDir(projects).entryList({"*.fescycle"}, QDir::Files);
  return files.size() == 1 ? QDir(projects).filePath(files.front()) : QString();
}

// ---- the child: one wizard process, from wherever the rider is to the end ----

void say(const std::string& what) {
  std::fprintf(stderr, "wizard-child: %s\n", what.c_str());
  std::fflush(stderr);
}

// Starts the stage the button starts and waits until the project has gone past it; says
// the stage's progress in whole percent as the worker reports it (the parent aims its
// kills by it: a stage's length in time varies with the machine's load, its progress not).
bool ride(SetupWizard& w, QAbstractButton* start, int timeout_ms = 300000) {
  const project::NextStage stage = w.state().next();
  if (!waitEnabled(start, 20000)) return false;
  say("begun " + stageLabel(stage));
  int said_percent = -1;
  const QMetaObject::Connection progress = QObject::connect(
      w.state().worker(), &StageWorker::progress, [&](double fraction, const QString&) {
        const int percent = static_cast<int>(fraction * 100.0);
        if (percent <= said_percent) return;
        said_percent = percent;
        say("progress " + stageLabel(stage) + " " + std::to_string(percent) + "%");
      });
  start->click();
  const bool done = QTest::qWaitFor(
      [&] {
        const auto now = w.state().next();
        return !w.state().busy() &&
               (now.stage != stage.stage || now.session_ordinal != stage.session_ordinal);
      },
      timeout_ms);
  QObject::disconnect(progress);
  if (done) say("done " + stageLabel(stage));
  return done;
}

int runChild(const QString& projects) {
  auto w = openWizard(reducedBudget(projects));
  const auto fail = [](const std::string& what) {
    say("FAILED " + what);
    return 1;
  };
  if (projectFile(projects).isEmpty()) {
    w->welcomePage()->nameEdit()->setText("Alex");
    if (!next(*w, kMeasurePage) || !next(*w, kModelPage)) return fail("to the Model page");
    if (!waitIdle(*w) || !next(*w, kTrainPage)) return fail("the model");
    say("new rider, next " + stageLabel(w->state().next()));
  } else {
    // a second visit: "Continue a rider" (Alt+C), Alex in the list, Alt+N
    altKey(*w, Qt::Key_C);
    QTreeWidget* list = w->welcomePage()->riderList();
    for (int k = 0; k < list->topLevelItemCount(); ++k) {
      if (list->topLevelItem(k)->text(0) == "Alex") list->setCurrentItem(list->topLevelItem(k));
    }
    QTest::qWait(200);  // Alt+C "clicks" the radio button after a short animation
    altKey(*w, Qt::Key_N);
    if (!QTest::qWaitFor([&] { return w->currentId() != kWelcomePage; }, 5000)) {
      return fail("reopening Alex");
    }
    say("reopened on page " + std::to_string(w->currentId()) + ", next " +
        stageLabel(w->state().next()));
  }
  for (;;) {
    switch (w->currentId()) {
      case kTrainPage:
        if (w->state().next().stage == project::StageId::training &&
            !ride(*w, w->trainPage()->startButton())) {
          return fail("training");
        }
        if (!next(*w, kRigPage)) return fail("to the Rig page");
        break;
      case kRigPage:
        w->rigPage()->realTimeBox()->setChecked(false);
        w->rigPage()->rampButton(0)->click();
        if (!waitIdle(*w) || !next(*w, kSessionsPage)) return fail("the rig");
        break;
      case kSessionsPage:
        while (w->state().next().stage == project::StageId::session) {
          w->sessionsPage()->skipRest();
          if (!ride(*w, w->sessionsPage()->startButton(), 60000)) return fail("a session");
        }
        if (!next(*w, kFineTunePage)) return fail("to the Fine-tune page");
        break;
      case kFineTunePage:
        if (w->state().next().stage == project::StageId::finetuning &&
            !ride(*w, w->fineTunePage()->startButton())) {
          return fail("fine-tuning");
        }
        if (!next(*w, kComparePage)) return fail("to the Compare page");
        break;
      case kComparePage:
        if (w->state().next().stage == project::StageId::evaluation &&
            !ride(*w, w->comparePage()->evaluateButton())) {
          return fail("the evaluation");
        }
        say("complete");
        return 0;
      default:
        return fail("on page " + std::to_string(w->currentId()));
    }
  }
}

// ---- the parent: kills and checks ----

// One wizard child on `projects` (with FESCYCLE_TEST_KILL_AT=kill_at when given).
class WizardChild {
 public:
  WizardChild(const QString& projects, const QString& log, const std::string& kill_at)
      : t0_(Clock::now()) {
    ::setenv(kChildEnv, projects.toLocal8Bit().constData(), 1);
    if (!kill_at.empty()) ::setenv("FESCYCLE_TEST_KILL_AT", kill_at.c_str(), 1);
    child_ = std::make_unique<testing::ChildProcess>(
        std::vector<std::string>{QCoreApplication::applicationFilePath().toStdString()},
        testing::ChildOutput::to_log_file, log.toStdString());
    ::unsetenv(kChildEnv);
    ::unsetenv("FESCYCLE_TEST_KILL_AT");
  }
  std::string log() const { return child_->log(); }
  double elapsedMs() const { return msSince(t0_); }
  // polls the log for `text`; false when the child ended first or on time-out
  bool waitForLine(const std::string& text) {
    const auto give_up = Clock::now() + kChildTimeout;
    while (Clock::now() < give_up) {
      if (log().find(text) != std::string::npos) return true;
      if (!child_->running()) return log().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return false;
  }
  // polls the log for a progress line of `stage` at `percent` or more; false when the
  // child ended first or on time-out
  bool waitForProgress(const std::string& stage, int percent) {
    const std::string prefix = "wizard-child: progress " + stage + " ";
    const auto reached = [&] {
      const std::string text = log();
      for (auto at = text.find(prefix); at != std::string::npos; at = text.find(prefix, at + 1)) {
        if (std::atoi(text.c_str() + at + prefix.size()) >= percent) return true;
      }
      return false;
    };
    const auto give_up = Clock::now() + kChildTimeout;
    while (Clock::now() < give_up) {
      if (reached()) return true;
      if (!child_->running()) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return false;
  }
  bool sleepWhileRunning(double ms) {
    return child_->sleepWhileRunning(ms, std::chrono::microseconds(200));
  }
  void kill() const { child_->killNow(); }
  std::optional<int> exitCode() {
    return child_->waitExit(std::chrono::duration_cast<std::chrono::milliseconds>(kChildTimeout));
  }

 private:
  Clock::time_point t0_;
  std::unique_ptr<testing::ChildProcess> child_;
};

// The stage the project's run does next ("training", "session 4", ..., "done").
std::string nextOf(const QString& projects) {
  auto p = project::RiderProject::open(projectFile(projects).toStdString());
  if (!p) return "unreadable: " + p.error();
  const auto run = p->currentRun();
  if (!run || !run.value()) return "no run";
  const auto next = project::nextStage(p.value(), *run.value());
  return next ? stageLabel(next.value()) : "unreadable: " + next.error();
}

// A stage's position in a run ("done" last); a kill aimed at a stage the rider is already
// past is skipped.
int positionOf(const std::string& stage) {
  std::vector<std::string> order = {"measure", "model", "training"};
  for (int k = 1; k <= 10; ++k) order.push_back("session " + std::to_string(k));
  order.insert(order.end(), {"finetuning", "evaluation", "done"});
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (order[k] == stage) return static_cast<int>(k);
  }
  return 0;
}

std::string groupOf(const std::string& stage) {
  return stage.rfind("session", 0) == 0 ? "session" : stage;
}

}  // namespace

class TestWizardCrashCampaign : public QObject {
  Q_OBJECT
 private slots:
  void killedFivePlusTimesTheRiderContinuesAndNothingIsLost();

 private:
  QTemporaryDir dir_;
};

void TestWizardCrashCampaign::killedFivePlusTimesTheRiderContinuesAndNothingIsLost() {
  const auto t0 = Clock::now();
  std::mt19937 random(kCampaignSeed);
  std::printf("wizard crash campaign: seed %u\n", kCampaignSeed);
  std::fflush(stdout);
  const QString log = dir_.path() + "/child.log";

  // the uninterrupted wizard of the same seed: each stage's length
  const QString reference = dir_.path() + "/reference";
  std::map<std::string, double> begun_ms, length_ms;
  {
    WizardChild c(reference, log, "");
    QVERIFY2(c.waitForLine("wizard-child: new rider"), c.log().c_str());
    std::vector<std::string> stages = {"training"};
    for (int k = 1; k <= 10; ++k) stages.push_back("session " + std::to_string(k));
    stages.insert(stages.end(), {"finetuning", "evaluation"});
    for (const auto& stage : stages) {
      QVERIFY2(c.waitForLine("begun " + stage + "\n"), c.log().c_str());
      begun_ms[stage] = c.elapsedMs();
      QVERIFY2(c.waitForLine("done " + stage + "\n"), c.log().c_str());
      length_ms[stage] = c.elapsedMs() - begun_ms[stage];
    }
    QCOMPARE(c.exitCode().value_or(-1), 0);
    std::printf(
        "uninterrupted wizard: %.0f ms; training %.0f ms, session 5 %.0f ms, fine-tuning %.0f "
        "ms, evaluation %.0f ms\n",
        c.elapsedMs(), length_ms["training"], length_ms["session 5"], length_ms["finetuning"],
        length_ms["evaluation"]);
    std::fflush(stdout);
  }
  std::map<int, int> reference_transitions;
  {
    testing::ProjectSql db(projectFile(reference).toStdString());
    reference_transitions = db.transitionsPerSession(1);
    QCOMPARE(reference_transitions.size(), size_t{10});
  }

  const QString projects = dir_.path() + "/campaign";
  int kills = 0;
  std::map<std::string, int> per_phase;
  std::string expected_next = "training";  // where the next wizard must reopen
  bool complete = false;
  const auto afterKill = [&](const std::string& how, const std::string& aimed, double at_ms) {
    ++kills;
    const std::string landed = nextOf(projects);
    ++per_phase[how.rfind("hook", 0) == 0 ? "commit" : groupOf(landed)];
    std::printf("kill %d: %-24s aimed at %-10s at %6.0f ms of the child -> hit %s\n", kills,
                how.c_str(), aimed.c_str(), at_ms, landed.c_str());
    std::fflush(stdout);
    const auto problems =
        testing::projectProblems(projectFile(projects).toStdString(), reference_transitions);
    QVERIFY2(problems.empty(), testing::joined(problems).c_str());
    expected_next = landed;
  };
  // the next child must reopen where the last kill left the rider
  const auto reopenedRight = [&](WizardChild& c) {
    if (kills == 0) return c.waitForLine("wizard-child: new rider");
    return c.waitForLine("wizard-child: reopened on page") &&
           c.log().find(", next " + expected_next + "\n") != std::string::npos;
  };
  const auto past = [&](const std::string& stage) {
    if (kills == 0 || positionOf(expected_next) <= positionOf(stage)) return false;
    std::printf("aimed at %s: the rider is past it (at %s), skipped\n", stage.c_str(),
                expected_next.c_str());
    return true;
  };
  const auto killDuring = [&](const std::string& stage, double lo, double hi) {
    if (complete || past(stage)) return;
    WizardChild c(projects, log, "");
    QVERIFY2(reopenedRight(c), (expected_next + ":\n" + c.log()).c_str());
    QVERIFY2(c.waitForLine("begun " + stage + "\n"), c.log().c_str());
    // training and fine-tuning report their progress by episode and gradient step, and
    // are aimed by it; a session or an evaluation reports only when it ends, so the kill
    // is aimed by time there (landing in the next session is still a session)
    const double part = std::uniform_real_distribution<double>(lo, hi)(random);
    const bool by_progress = stage == "training" || stage == "finetuning";
    if (!(by_progress ? c.waitForProgress(stage, static_cast<int>(part * 100.0))
                      : c.sleepWhileRunning(part * length_ms.at(stage)))) {
      complete = true;
      QCOMPARE(c.exitCode().value_or(-1), 0);
      return;
    }
    c.kill();
    const double at_ms = c.elapsedMs();
    QCOMPARE(c.exitCode().value_or(-1), 128 + SIGKILL);
    afterKill("SIGKILL from outside", stage, at_ms);
  };
  const auto killAt = [&](const std::string& point, const std::string& aimed) {
    if (complete || past(aimed)) return;
    WizardChild c(projects, log, point);
    QVERIFY2(reopenedRight(c), (expected_next + ":\n" + c.log()).c_str());
    QCOMPARE(c.exitCode().value_or(-1), 128 + SIGKILL);
    QVERIFY2(c.log().find("FESCYCLE_TEST_KILL_AT: killed at") != std::string::npos,
             c.log().c_str());
    afterKill("hook " + point, aimed, c.elapsedMs());
  };

  // stop at the first failed step: the campaign after it would only repeat the failure
#define FES_STEP(call)                      \
  do {                                      \
    call;                                   \
    if (QTest::currentTestFailed()) return; \
  } while (false)
  FES_STEP(killDuring("training", 0.1, 0.6));
  FES_STEP(killDuring("training", 0.1, 0.6));
  FES_STEP(killDuring("session 2", 0.1, 0.8));
  FES_STEP(killAt("commit:session:" + expected_next.substr(8), expected_next));
  FES_STEP(killDuring("session 7", 0.1, 0.8));
  FES_STEP(killDuring("finetuning", 0.05, 0.6));
  FES_STEP(killDuring("finetuning", 0.05, 0.6));
  FES_STEP(killDuring("evaluation", 0.02, 0.3));
#undef FES_STEP
  if (!complete) {
    WizardChild c(projects, log, "");
    QVERIFY2(reopenedRight(c), (expected_next + ":\n" + c.log()).c_str());
    QCOMPARE(c.exitCode().value_or(-1), 0);
    QVERIFY2(c.log().find("wizard-child: complete") != std::string::npos, c.log().c_str());
  }
  const double wall_s = msSince(t0) / 1000.0;

  // the final project: as if never interrupted
  const std::string file = projectFile(projects).toStdString();
  const auto problems = testing::projectProblems(file, reference_transitions);
  QVERIFY2(problems.empty(), testing::joined(problems).c_str());
  QCOMPARE(nextOf(projects), std::string("done"));
  {
    testing::ProjectSql db(file);
    QCOMPARE(db.one("SELECT count(*) FROM stage_completions WHERE pipeline_run_id = 1"),
             std::string("15"));  // measure, model, training, 10 sessions, fine-tuning, evaluation
    int stored_transitions = 0;
    for (const auto& [ordinal, n] : db.transitionsPerSession(1)) stored_transitions += n;
    const std::string summary = db.one(
        "SELECT summary FROM stage_completions WHERE pipeline_run_id = 1 AND stage = "
        "'finetuning'");
    QVERIFY2(summary.find(" on " + std::to_string(stored_transitions) + " transitions") !=
                 std::string::npos,
             summary.c_str());
  }
  {
    auto mine = project::RiderProject::open(file);
    auto theirs = project::RiderProject::open(projectFile(reference).toStdString());
    QVERIFY(mine && theirs);
    const auto a = project::loadRunResult(mine.value(), 1);
    const auto b = project::loadRunResult(theirs.value(), 1);
    QVERIFY(a && b);
    QCOMPARE(a->sessions.size(), size_t{10});
    QCOMPARE(a->transitions.size(), b->transitions.size());
    QVERIFY(a->model_based == b->model_based);
    QVERIFY(a->training.agent == b->training.agent);
    QVERIFY(a->fine_tuned.pattern == b->fine_tuned.pattern);
    QVERIFY(a->finetune.agent == b->finetune.agent);
    for (std::size_t k = 0; k < 10; ++k) {
      const auto& x = a->sessions[k].recording.samples;
      const auto& y = b->sessions[k].recording.samples;
      QCOMPARE(x.size(), y.size());
      for (std::size_t i = 0; i < x.size(); ++i) {
        QVERIFY2(x[i].cadence_rpm == y[i].cadence_rpm && x[i].time_s == y[i].time_s,
                 qPrintable(QString("session %1 sample %2").arg(k + 1).arg(i)));
      }
    }
    for (std::size_t i = 0; i < a->transitions.size(); ++i) {
      QVERIFY2(a->transitions[i].reward == b->transitions[i].reward &&
                   a->transitions[i].action == b->transitions[i].action,
               qPrintable(QString("transition %1").arg(i)));
    }
    QCOMPARE(a->evaluations.size(), b->evaluations.size());
    for (std::size_t k = 0; k < a->evaluations.size(); ++k) {
      QVERIFY(a->evaluations[k].mean_rpm == b->evaluations[k].mean_rpm);
    }
  }
  std::printf("wizard crash campaign: %d kills survived (", kills);
  for (const auto& [phase, n] : per_phase) std::printf(" %s %d", phase.c_str(), n);
  std::printf(" ); total wall time %.1f s (goal < 90 s)\n", wall_s);
  std::fflush(stdout);
  QVERIFY(kills >= 5);
  for (const char* phase : {"training", "session", "finetuning"}) {
    QVERIFY2(per_phase[phase] >= 1, phase);
  }
}

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  if (const char* projects = std::getenv(kChildEnv)) {
    return runChild(QString::fromLocal8Bit(projects));
  }
  TestWizardCrashCampaign test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_wizard_crash_campaign.moc"
