// The Sessions page after a ride the safety layer stopped (a stop the rig cleared): it says
// the session was stopped and why, that the ride is kept in the history as stopped early
// and is not one of the ten, offers riding the same session again, and riding it makes it
// done while the stopped ride stays apart. Real widgets, offscreen; the page is saved as a
// PNG (FES_SCREENSHOT_DIR, else the temporary folder) for a person to look at.
#include <QDir>
#include <QElapsedTimer>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <vector>

#include "../support/shipped_resources.h"
#include "project/stages.h"
#include "virtual_rig/virtual_rig.h"
#include "wizard/sessions_page.h"
#include "wizard/wizard_state.h"
#include "wizard_test_support.h"

using namespace fes;
using namespace fes::ui;

namespace {

// The virtual rider whose crank sensor goes stale 3 s into its second ride (session 2). It
// says no state between sessions, as a real rig: the injected failure (part of a virtual
// rider's state) is not carried to the wizard's rig, which rides session 2 again cleanly.
class StaleOnSecondRide final : public session::SessionRig {
 public:
  StaleOnSecondRide()
      : rig_(devices::VirtualRig::create(fes::testing::shippedDefaultSetup(), "fatigable", {},
                                         devices::limitsFromSettings({}, "defaults").value())
                 .value()) {}
  session::RigPorts ports() override { return rig_->ports(); }
  void rest(double seconds) override { rig_->rest(seconds); }
  void prepareSession(double start_crank_deg) override {
    rig_->cyclist().clearFailures();
    rig_->prepareSession(start_crank_deg);
    if (++rides_ == 2) rig_->cyclist().injectStaleSensor(3.0);
  }
  bool clearSafetyStop() override { return rig_->clearSafetyStop(); }
  std::string describe() const override { return rig_->describe(); }

 private:
  std::unique_ptr<devices::VirtualRig> rig_;
  int rides_ = 0;
};

}  // namespace

class TestSessionsStopped : public QObject {
  Q_OBJECT
 private slots:
  void pageSaysStoppedAndRidesItAgain();

 private:
  QTemporaryDir dir_;
};

void TestSessionsStopped::pageSaysStoppedAndRidesItAgain() {
  // the project as the engine leaves it: session 1 done, session 2 stopped at ~3 s
  const QString path = dir_.path() + "/Stopped.fescycle";
  {
    auto created = project::RiderProject::create(path.toStdString(), "Stopped");
    QVERIFY2(created, created ? "" : created.error().c_str());
    project::RiderProject p = std::move(created).value();
    project::RunSettings settings;
    // a pattern that cycles after 40 episodes of one learner (the wizard's test budget)
    settings.options.beta = 0.1;
    settings.options.training.max_episodes = 40;
    settings.options.training.learners = 1;
    settings.options.evaluation_s = 5.0;
    settings.rig_spec = "fatigable";
    auto run = project::measureStage(p, fes::testing::shippedDefaultSetup(), settings);
    QVERIFY2(run, run ? "" : run.error().c_str());
    const project::StageContext context;
    QVERIFY(project::modelStage(p, run.value()));
    QVERIFY(project::trainingStage(p, run.value(), context));
    StaleOnSecondRide rig;
    QVERIFY(project::sessionStage(p, run.value(), rig, context));
    const auto stopped = project::sessionStage(p, run.value(), rig, context);
    QVERIFY2(stopped, stopped ? "" : stopped.error().c_str());
    QVERIFY(stopped->stopped);
  }
  WizardState state(test::reducedBudget(dir_.path()));
  QString error;
  QVERIFY2(state.openProject(path, &error), qPrintable(error));
  QCOMPARE(state.next(), (project::NextStage{project::StageId::session, 2}));
  QVERIFY(state.rig());  // the run's rig, rebuilt after session 1
  SessionsPage page(state);
  page.resize(1100, 700);
  page.initializePage();
  page.show();
  QVERIFY(QTest::qWaitForWindowExposed(&page));
  const QString status = page.statusLabel()->text();
  QVERIFY2(status.contains("Session 2 was stopped by the safety layer"), qPrintable(status));
  QVERIFY2(status.contains("stale crank data"), qPrintable(status));
  QVERIFY2(status.contains("not as one of the ten sessions"), qPrintable(status));
  QVERIFY2(status.contains("ride session 2 again"), qPrintable(status));
  QCOMPARE(page.table()->item(0, 3)->text(), QString("done"));
  QCOMPARE(page.table()->item(1, 3)->text(), QString::fromUtf8("stopped 1\u00d7: ride again"));
  QVERIFY2(page.startButton()->text().contains("Ride session 2 again"),
           qPrintable(page.startButton()->text()));
  QVERIFY(page.startButton()->isEnabled());
  QVERIFY(!page.isComplete());
  const QString shots = qEnvironmentVariableIsSet("FES_SCREENSHOT_DIR")
                            ? qEnvironmentVariable("FES_SCREENSHOT_DIR")
                            : QDir::tempPath();
  const QString png = shots + "/sessions-stopped.png";
  QVERIFY(page.grab().save(png));
  std::printf("screenshot: %s\n", qPrintable(png));

  // ride it again, fast: session 2 done, the stopped ride kept apart, session 3 next
  page.fastBox()->setChecked(true);
  test::WorkerSignals signals_sent(state.worker());
  QElapsedTimer wall;
  wall.start();
  page.startButton()->click();
  QVERIFY(QTest::qWaitFor([&] { return !state.busy(); }, 60000));
  const qint64 wall_ms = wall.elapsed();
  QCOMPARE(state.next(), (project::NextStage{project::StageId::session, 3}));
  const auto r = state.result();
  QCOMPARE(r.sessions.size(), size_t{2});
  QCOMPARE(r.stopped_sessions.size(), size_t{1});
  QCOMPARE(r.stopped_sessions[0].plan.ordinal, 2);
  QVERIFY(!r.sessions[1].recording.stopped_by_safety);
  // the page was sent the ride as it went, newest first, paced to one signal per 20 ms
  // (stage_worker.cpp), and its last sample came before the end (the relay's flush)
  const std::vector<double> times = signals_sent.rideTimes();
  const auto& samples = r.sessions[1].recording.samples;
  std::printf("ride signals: %zu of %zu samples in %lld ms of wall time\n", times.size(),
              samples.size(), static_cast<long long>(wall_ms));
  QVERIFY(!times.empty());
  QVERIFY(std::is_sorted(times.begin(), times.end()));
  QCOMPARE(times.back(), samples.back().time_s);
  QVERIFY2(static_cast<qint64>(times.size()) <= wall_ms / 20 + 2,
           qPrintable(QString("%1 signals in %2 ms").arg(times.size()).arg(wall_ms)));
  QCOMPARE(page.table()->item(1, 3)->text(), QString("done"));
  QCOMPARE(page.table()->item(2, 3)->text(), QString("next"));
  QVERIFY2(page.startButton()->text().contains("Start session 3"),
           qPrintable(page.startButton()->text()));
}

QTEST_MAIN(TestSessionsStopped)
#include "test_sessions_stopped.moc"
