// The wizard survives being KILLED: the real binary (`fescycle --gui --screenshots DIR
// --projects P`, which walks the rehearsal rider "Alex" through every page on the reduced
// budget, offscreen) is killed by SIGKILL -- as a crash or a power cut would -- through the
// test hook FESCYCLE_TEST_KILL_AT (engine/project/test_kill_hook.h, armed by the wizard's
// stage worker for each stage call) once during training (training:5) and once in the
// middle of session 4 (session:4:100), each on a fresh projects folder. A wizard opened in
// this process on the same folder then continues the rider: killed in training -> the Learn
// page, no completed training, learning again completes; killed in session 4 -> the
// Sessions page with sessions 1-3 as they were in the file right after the kill (ids,
// created_at, means), session 4 next, and riding it commits exactly one session 4.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QTableWidget>
#include <QTreeWidget>
#include <QtTest>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "project/rider_project.h"
#include "project/stages.h"
#include "wizard/sessions_page.h"
#include "wizard/train_page.h"
#include "wizard/welcome_page.h"
#include "wizard_test_support.h"

extern char** environ;

using namespace fes;
using namespace fes::ui;
using namespace fes::ui::test;

namespace {

constexpr int kChildTimeoutMs = 40000;

struct Killed {
  bool exited = false, signalled = false, timed_out = false;
  int code = 0, signal = 0;
  QString err;
  double seconds = 0.0;
};

// `fescycle --gui --screenshots <dir>/shots --projects <dir>/projects --test-budget`,
// offscreen, with FESCYCLE_TEST_KILL_AT=<kill_at>; waits for it to end (SIGKILL after
// kChildTimeoutMs) and reports how.
Killed runKilledWizard(const QString& dir, const std::string& kill_at) {
  QDir().mkpath(dir);
  std::vector<std::string> env_text;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    if (entry.rfind("FESCYCLE_TEST_KILL_AT=", 0) == 0 || entry.rfind("QT_QPA_PLATFORM=", 0) == 0 ||
        entry.rfind("FESCYCLE_TEST_BUDGET=", 0) == 0) {
      continue;
    }
    env_text.push_back(entry);
  }
  env_text.push_back("FESCYCLE_TEST_KILL_AT=" + kill_at);
  env_text.push_back("QT_QPA_PLATFORM=offscreen");
  env_text.push_back("FESCYCLE_TEST_BUDGET=1");
  std::vector<char*> envp;
  for (auto& s : env_text) envp.push_back(s.data());
  envp.push_back(nullptr);

  std::vector<std::string> args_text = {FES_BIN,         "--gui",
                                        "--screenshots", (dir + "/shots").toStdString(),
                                        "--projects",    (dir + "/projects").toStdString(),
                                        "--test-budget"};
  std::vector<char*> argv;
  for (auto& s : args_text) argv.push_back(s.data());
  argv.push_back(nullptr);

  const std::string out_path = (dir + "/stdout.txt").toStdString();
  const std::string err_path = (dir + "/stderr.txt").toStdString();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Killed k;
  QElapsedTimer clock;
  clock.start();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    k.err = QString("posix_spawn %1: %2").arg(FES_BIN, std::strerror(spawned));
    return k;
  }
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (clock.elapsed() > kChildTimeoutMs && !k.timed_out) {
      k.timed_out = true;
      ::kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  k.seconds = static_cast<double>(clock.elapsed()) / 1000.0;
  k.exited = WIFEXITED(status);
  k.code = k.exited ? WEXITSTATUS(status) : 0;
  k.signalled = WIFSIGNALED(status);
  k.signal = k.signalled ? WTERMSIG(status) : 0;
  QFile err(QString::fromStdString(err_path));
  if (err.open(QIODevice::ReadOnly)) k.err = QString::fromUtf8(err.readAll());
  return k;
}

QString describe(const Killed& k) {
  return QString("exited %1 (code %2), signalled %3 (signal %4), timed out %5, stderr:\n%6")
      .arg(k.exited)
      .arg(k.code)
      .arg(k.signalled)
      .arg(k.signal)
      .arg(k.timed_out)
      .arg(k.err.right(2000));
}

// The one rider project in a projects folder.
QString projectFile(const QString& projects) {
  const QStringList files = QDir(projects).entryList({"*.fescycle"}, QDir::Files);
  return files.size() == 1 ? QDir(projects).filePath(files.front()) : QString();
}

struct SessionRow {
  store::RowId id = 0;
  int ordinal = 0;
  std::string created_at;
  double mean_rpm = 0.0;
  bool operator==(const SessionRow&) const = default;
};

// The adjustment sessions of a run, in id order, as the database has them.
std::vector<SessionRow> sessionRows(const store::Store& db, store::RowId run) {
  std::vector<SessionRow> rows;
  const auto ids = db.sessionIds(run);
  if (!ids) return rows;
  for (const store::RowId id : ids.value()) {
    const auto s = db.loadSession(id);
    if (!s || s->record.kind != store::SessionKind::adjustment) continue;
    rows.push_back({s->id, s->record.ordinal, s->created_at, s->record.mean_rpm.value_or(-1.0)});
  }
  return rows;
}

int completions(const store::Store& db, store::RowId run, const std::string& stage,
                int ordinal = 0) {
  int n = 0;
  const auto all = db.stageCompletions(run);
  if (!all) return -1;
  for (const auto& c : all.value()) {
    n += c.record.stage == stage && c.record.session_ordinal == ordinal ? 1 : 0;
  }
  return n;
}

}  // namespace

class TestWizardKilled : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { total_.start(); }
  void killedInTrainingReopensOnLearn();
  void killedInSessionFourReopensOnSessions();
  void cleanupTestCase() {
    std::printf("test_wizard_killed: %.1f s in all (goal < 60 s)\n",
                static_cast<double>(total_.elapsed()) / 1000.0);
    std::fflush(stdout);
  }

 private:
  // A second visit: "Continue a rider" (Alt+C), this rider in the list, Alt+N.
  std::unique_ptr<SetupWizard> reopen(const QString& projects, const QString& rider);
  QTemporaryDir dir_;
  QElapsedTimer total_;
};

std::unique_ptr<SetupWizard> TestWizardKilled::reopen(const QString& projects,
                                                      const QString& rider) {
  return reopenRider(projects, rider);
}

void TestWizardKilled::killedInTrainingReopensOnLearn() {
  QElapsedTimer clock;
  clock.start();
  const QString dir = dir_.path() + "/training";
  const QString projects = dir + "/projects";
  const Killed k = runKilledWizard(dir, "training:5");
  QVERIFY2(k.signalled && k.signal == SIGKILL, qPrintable(describe(k)));
  QVERIFY2(k.err.contains("killed at training episode 5"), qPrintable(describe(k)));
  const QString file = projectFile(projects);
  QVERIFY2(!file.isEmpty(), qPrintable(projects));
  {
    // the file as the kill left it: a run whose model is built, nothing of the training
    auto p = project::RiderProject::open(file.toStdString());
    QVERIFY2(p, p ? "" : p.error().c_str());
    const auto run = p->currentRun();
    QVERIFY(run && run->has_value());
    QCOMPARE(completions(p->store(), run.value().value(), "model"), 1);
    QCOMPARE(completions(p->store(), run.value().value(), "training"), 0);
    QCOMPARE(p->store().countRows("training_runs").value(), std::int64_t{0});
    QCOMPARE(project::nextStage(p.value(), run.value().value())->stage, project::StageId::training);
  }
  auto w = reopen(projects, "Alex");
  QVERIFY2(QTest::qWaitFor([&] { return w->currentId() == kTrainPage; }, 5000),
           qPrintable(QString("on page %1").arg(w->currentId())));
  QCOMPARE(w->state().next().stage, project::StageId::training);
  QVERIFY(w->trainPage()->startButton()->isEnabled());
  w->trainPage()->startButton()->click();
  QVERIFY(QTest::qWaitFor(
      [&] { return !w->state().busy() && w->state().next().stage != project::StageId::training; },
      120000));
  const auto run = w->state().run();
  QVERIFY(run.has_value());
  QCOMPARE(completions(w->state().project().store(), *run, "training"), 1);
  QCOMPARE(w->state().next().stage, project::StageId::session);
  QCOMPARE(w->state().next().session_ordinal, 1);
  QVERIFY(next(*w, kRigPage));
  std::printf("killed in training: the child ran %.1f s; kill, reopen and learn: %.1f s\n",
              k.seconds, static_cast<double>(clock.elapsed()) / 1000.0);
  std::fflush(stdout);
}

void TestWizardKilled::killedInSessionFourReopensOnSessions() {
  QElapsedTimer clock;
  clock.start();
  const QString dir = dir_.path() + "/session4";
  const QString projects = dir + "/projects";
  const Killed k = runKilledWizard(dir, "session:4:100");
  QVERIFY2(k.signalled && k.signal == SIGKILL, qPrintable(describe(k)));
  QVERIFY2(k.err.contains("killed at session 4 sample 100"), qPrintable(describe(k)));
  const QString file = projectFile(projects);
  QVERIFY2(!file.isEmpty(), qPrintable(projects));
  std::vector<SessionRow> before;
  store::RowId run_before = 0;
  {
    // the file right after the kill, before any wizard opens it again
    auto p = project::RiderProject::open(file.toStdString());
    QVERIFY2(p, p ? "" : p.error().c_str());
    const auto run = p->currentRun();
    QVERIFY(run && run->has_value());
    run_before = run.value().value();
    before = sessionRows(p->store(), run_before);
    QCOMPARE(before.size(), size_t{3});
    for (int s = 0; s < 3; ++s) {
      QCOMPARE(before[static_cast<size_t>(s)].ordinal, s + 1);
      QVERIFY(!before[static_cast<size_t>(s)].created_at.empty());
      QCOMPARE(completions(p->store(), run_before, "session", s + 1), 1);
    }
    QCOMPARE(completions(p->store(), run_before, "session", 4), 0);
    const auto next = project::nextStage(p.value(), run_before);
    QCOMPARE(next->stage, project::StageId::session);
    QCOMPARE(next->session_ordinal, 4);
  }
  auto w = reopen(projects, "Alex");
  QVERIFY2(QTest::qWaitFor([&] { return w->currentId() == kSessionsPage; }, 5000),
           qPrintable(QString("on page %1").arg(w->currentId())));
  QCOMPARE(w->state().run().value_or(0), run_before);
  QCOMPARE(w->state().next().stage, project::StageId::session);
  QCOMPARE(w->state().next().session_ordinal, 4);
  store::Store& db = w->state().project().store();
  QVERIFY(sessionRows(db, run_before) == before);  // ids, ordinals, created_at, means
  QTableWidget* table = w->sessionsPage()->table();
  QVERIFY(table->rowCount() >= 4);
  for (int row = 0; row < 3; ++row) {
    QCOMPARE(table->item(row, 0)->text(), QString::number(row + 1));
    QCOMPARE(table->item(row, 2)->text(),
             QString("%1 RPM").arg(before[static_cast<size_t>(row)].mean_rpm, 0, 'f', 1));
    QCOMPARE(table->item(row, 3)->text(), QString("done"));
  }
  QCOMPARE(table->item(3, 3)->text(), QString("next"));
  QVERIFY(w->state().rig());  // the rig chosen before the kill is rebuilt
  w->sessionsPage()->skipRest();
  QVERIFY(waitEnabled(w->sessionsPage()->startButton(), 10000));
  QVERIFY(w->sessionsPage()->startButton()->text().contains("4"));
  w->sessionsPage()->startButton()->click();
  QVERIFY(QTest::qWaitFor(
      [&] { return !w->state().busy() && w->state().next().session_ordinal != 4; }, 60000));
  const std::vector<SessionRow> after = sessionRows(db, run_before);
  QCOMPARE(after.size(), size_t{4});
  for (size_t s = 0; s < 3; ++s) QVERIFY(after[s] == before[s]);
  QCOMPARE(after[3].ordinal, 4);
  QCOMPARE(completions(db, run_before, "session", 4), 1);
  QCOMPARE(w->state().next().session_ordinal, 5);
  QVERIFY(QTest::qWaitFor([&] { return table->item(3, 3)->text() == "done"; }, 5000));
  std::printf("killed in session 4: the child ran %.1f s; kill, reopen and ride: %.1f s\n",
              k.seconds, static_cast<double>(clock.elapsed()) / 1000.0);
  std::fflush(stdout);
}

QTEST_MAIN(TestWizardKilled)
#include "test_wizard_killed.moc"
