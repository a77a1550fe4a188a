// The emergency stop during a session: Space (and Esc) stop every channel on the virtual
// rig from the GUI thread; the delay from the key event to the safety layer's stop is
// printed (goal <= 50 ms, not asserted: wall time on shared CI cores); the channels are
// asserted zero after, nothing of the stopped session is kept, and after releasing the
// stop the session is ridden again.
#include <QElapsedTimer>
#include <QtTest>
#include <chrono>

#include "wizard/rig_page.h"
#include "wizard/sessions_page.h"
#include "wizard/train_page.h"
#include "wizard/welcome_page.h"
#include "wizard_test_support.h"

using namespace fes;
using namespace fes::ui;
using namespace fes::ui::test;

class TestEstop : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void spaceStopsAllChannels();
  void escStopsToo();
  void releasedStopRidesTheSessionAgain();
  void cleanupTestCase();

 private:
  bool rideUntil(double session_s);
  double pressAndMeasure(Qt::Key key);
  void assertStopped();

  QTemporaryDir dir_;
  std::unique_ptr<SetupWizard> w_;
  double ride_time_ = 0.0;
};

void TestEstop::initTestCase() {
  QElapsedTimer t;
  t.start();
  w_ = openWizard(reducedBudget(dir_.path()));
  connect(w_->state().worker(), &StageWorker::ride, this,
          [this](double time_s, double, double) { ride_time_ = time_s; });
  QVERIFY(trainToTheRigPage(*w_, "E-stop Rider"));
  // real time, so a session lasts its 10 s of wall time and the key lands mid-ride
  w_->rigPage()->realTimeBox()->setChecked(true);
  QVERIFY(next(*w_, kSessionsPage));
  QVERIFY(w_->state().rig());
  QVERIFY(w_->state().rig()->realTime());
  std::printf("setup to the sessions page: %.1f s\n", static_cast<double>(t.elapsed()) / 1e3);
}

bool TestEstop::rideUntil(double session_s) {
  SessionsPage* s = w_->sessionsPage();
  s->skipRest();
  if (!waitEnabled(s->startButton(), 5000)) return false;
  ride_time_ = 0.0;
  s->startButton()->click();
  if (!w_->state().stimulating()) return false;
  return QTest::qWaitFor([&] { return ride_time_ >= session_s; }, 20000);
}

double TestEstop::pressAndMeasure(Qt::Key k) {
  const auto t0 = std::chrono::steady_clock::now().time_since_epoch();
  key(*w_, k);  // to the focused widget, as a person pressing it
  const qint64 t0_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t0).count();
  return static_cast<double>(w_->state().lastEmergencyStopNs() - t0_ns) / 1e6;
}

void TestEstop::assertStopped() {
  WizardRig& rig = *w_->state().rig();
  QCOMPARE(rig.safety().fault(), session::StopCause::emergency_stop);
  for (const auto& c : rig.safety().lastSent().channels) {
    QCOMPARE(c.current_mA, 0.0);
  }
  auto* paced = dynamic_cast<PacedVirtualRig*>(&rig);
  QVERIFY(paced);
  const auto& applied = paced->virtualRig().cyclist().appliedCommand();
  for (int k = 0; k < session::kStimulationChannels; ++k) {
    QCOMPARE(applied.channels[static_cast<size_t>(k)].current_mA, 0.0);
    QCOMPARE(paced->virtualRig().cyclist().appliedIntensity(k), 0.0);
  }
}

void TestEstop::spaceStopsAllChannels() {
  QVERIFY(rideUntil(1.5));
  QVERIFY(w_->emergencyStopButton()->isVisible());
  QVERIFY(w_->emergencyStopButton()->isEnabled());
  const double delay_ms = pressAndMeasure(Qt::Key_Space);
  std::printf("Space -> emergencyStop(): %.3f ms (goal <= 50 ms)\n", delay_ms);
  QVERIFY(delay_ms >= 0.0);
  QVERIFY(waitIdle(*w_, 5000));
  assertStopped();
  QVERIFY(w_->state().result().sessions.empty());  // the stopped session was not kept
  QVERIFY(w_->releaseButton()->isVisible());
  QVERIFY(!w_->sessionsPage()->startButton()->isEnabled());  // never with a latched stop
}

void TestEstop::escStopsToo() {
  w_->state().releaseEmergencyStop();
  QVERIFY(QTest::qWaitFor([&] { return !w_->state().emergencyStopLatched(); }, 5000));
  QVERIFY(rideUntil(1.0));
  const double delay_ms = pressAndMeasure(Qt::Key_Escape);
  std::printf("Esc -> emergencyStop(): %.3f ms (goal <= 50 ms)\n", delay_ms);
  QVERIFY(waitIdle(*w_, 5000));
  assertStopped();
  QVERIFY(w_->isVisible());  // Esc stopped the session; it did not close the window
}

void TestEstop::releasedStopRidesTheSessionAgain() {
  QTest::mouseClick(w_->releaseButton(), Qt::LeftButton);
  QVERIFY(QTest::qWaitFor([&] { return !w_->state().emergencyStopLatched(); }, 5000));
  w_->sessionsPage()->fastBox()->setChecked(true);  // the rest of the check needs no wall time
  SessionsPage* s = w_->sessionsPage();
  QVERIFY(waitEnabled(s->startButton(), 5000));
  s->startButton()->click();
  QVERIFY(waitIdle(*w_, 60000));
  QCOMPARE(w_->state().result().sessions.size(), size_t{1});
  QCOMPARE(w_->state().next().session_ordinal, 2);
}

void TestEstop::cleanupTestCase() { w_.reset(); }

QTEST_MAIN(TestEstop)
#include "test_estop.moc"
