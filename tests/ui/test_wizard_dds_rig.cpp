// The wizard's Rig page on the devices of the Fast DDS bus, with the real fescycle-bike-sim
// binary as a child on a domain of its own (230-232: no other test uses them). Checks that
// with no bike the page says what is missing and Next stays off; that the bike is found
// within seconds and Next enables; that one real-time session rides on it through the
// wizard's worker and is stored with samples at the stimulator's update rate and no
// safety stop; that the emergency stop (Space) during stimulation turns the bike's
// stimulation off; and that a bike killed mid-session stops the session through the
// safety layer with its cause, which the Sessions page shows; that the worker's ride signals
// during that session come from a thread of normal scheduling, never from the session's own
// (SCHED_FIFO where permitted) thread. Delays are printed; asserted
// only with wide margins (a loaded 2-core CI machine).
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QRadioButton>
#include <QThread>
#include <QTreeWidget>
#include <QtTest>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "../support/dds_domains.h"
#include "../support/real_time_permitted.h"
#include "wizard/dds_wizard_rig.h"
#include "wizard/rig_page.h"
#include "wizard/sessions_page.h"
#include "wizard/stage_worker.h"
#include "wizard/train_page.h"
#include "wizard/welcome_page.h"
#include "wizard_test_support.h"

using namespace fes;
using namespace fes::ui;
using namespace fes::ui::test;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The bike simulator as a child: killed with the test (PDEATHSIG), always reaped.
class BikeSim {
 public:
  void start(int domain) {
    const std::string d = std::to_string(domain);
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      execl(FES_BIKE_SIM_BIN, FES_BIKE_SIM_BIN, "--domain", d.c_str(), "--rider", "typical",
            "--duration", "120", static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  void kill(int signal) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  bool running() const { return pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0; }
  ~BikeSim() { kill(SIGKILL); }

 private:
  pid_t pid_ = -1;
};

// the bike's own report of what it applies (its status topic, read by the controller)
double bikeAppliedMax_mA(DdsWizardRig& rig) {
  const auto status = rig.ddsRig().stimulator().latestStatus();
  if (!status) return -1.0;
  double max = 0.0;
  for (const auto& c : status->applied()) max = std::max(max, c.current_mA());
  return max;
}

// Where the worker's ride signals are emitted: a direct connection runs this on the emitting
// thread, while the session runs on the worker's thread (stage_worker.h: only the relay's
// thread of normal scheduling may emit).
class RideSignalThreads {
 public:
  explicit RideSignalThreads(StageWorker* worker) : worker_(worker) {
    QMetaObject::invokeMethod(
        worker, [this] { worker_tid_ = gettid(); }, Qt::BlockingQueuedConnection);
    connection_ = QObject::connect(
        worker, &StageWorker::ride, worker,
        [this](double, double, double) {
          const std::lock_guard lock(mutex_);
          ++rides_;
          if (QThread::currentThread() == worker_->thread()) ++from_worker_;
          if (sched_getscheduler(0) == SCHED_FIFO) ++emitted_fifo_;
          if (sched_getscheduler(worker_tid_) == SCHED_FIFO) ++while_session_fifo_;
        },
        Qt::DirectConnection);
  }
  ~RideSignalThreads() { QObject::disconnect(connection_); }
  RideSignalThreads(const RideSignalThreads&) = delete;
  RideSignalThreads& operator=(const RideSignalThreads&) = delete;

  struct Counts {
    int rides, from_worker, emitted_fifo, while_session_fifo;
  };
  Counts counts() {
    const std::lock_guard lock(mutex_);
    return {rides_, from_worker_, emitted_fifo_, while_session_fifo_};
  }

 private:
  StageWorker* worker_;
  pid_t worker_tid_ = 0;
  QMetaObject::Connection connection_;
  std::mutex mutex_;
  int rides_ = 0, from_worker_ = 0, emitted_fifo_ = 0, while_session_fifo_ = 0;
};

}  // namespace

class TestWizardDdsRig : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void noBikeNothingFound();
  void bikeFoundEnablesNext();
  void oneSessionOnTheBike();
  void emergencyStopDuringStimulation();
  void bikeKilledMidSession();
  void resumedRunJoinsTheSameBus();
  void rigSpecKeepsDomainAndProfile();
  void cleanupTestCase();

 private:
  DdsWizardRig& ddsRig() { return *std::dynamic_pointer_cast<DdsWizardRig>(w_->state().rig()); }
  bool startSessionAndWaitForStimulation();

  QTemporaryDir dir_;
  std::unique_ptr<SetupWizard> w_;
  BikeSim bike_;
  size_t kept_ = 0;  // sessions stored after the clean one
  int domain_ = fes::testing::ddsDomainFor(fes::testing::kWizardDdsRigDomains);
  QElapsedTimer wall_;
};

void TestWizardDdsRig::initTestCase() {
  wall_.start();
  WizardConfig config = reducedBudget(dir_.path());
  config.resources_dir = FES_RESOURCES_DIR;
  w_ = openWizard(config);
  QVERIFY(trainToTheRigPage(*w_, "Bus Rider"));
  std::printf("setup to the Rig page: %.1f s (domain %d)\n",
              static_cast<double>(wall_.elapsed()) / 1e3, domain_);
}

void TestWizardDdsRig::noBikeNothingFound() {
  RigPage* page = w_->rigPage();
  QVERIFY(nextButton(*w_)->isEnabled());  // the virtual cyclist needs no discovery
  QRadioButton* dds = page->backendButton("dds");
  QVERIFY(dds);
  QVERIFY(dds->isEnabled());
  page->ddsDomainBox()->setValue(domain_);
  dds->click();
  QVERIFY(!page->cyclistBox()->isEnabled());
  // a second of polls (about four) on an empty domain
  QTest::qWait(1000);
  QVERIFY(!nextButton(*w_)->isEnabled());
  const QString missing = page->ddsMissingLabel()->text();
  QVERIFY2(missing.contains(
               QString("No crank sensor answers on domain %1: is the bike on and connected?")
                   .arg(domain_)),
           qPrintable(missing));
  const QString status = page->ddsStatusLabel()->text();
  QVERIFY2(status.contains("No crank sensor") && status.contains("No stimulator") &&
               status.contains("No heartbeat"),
           qPrintable(status));
  QVERIFY(w_->grab().save(QDir::temp().filePath("fescycle-rig-dds-missing.png"), "PNG"));
  // refused through the state too, with the same words (nothing on the bus)
  QString error;
  QVERIFY(!w_->state().setRigChoice(page->choice(), &error));
  QVERIFY2(error.contains("No crank sensor answers"), qPrintable(error));
}

void TestWizardDdsRig::bikeFoundEnablesNext() {
  RigPage* page = w_->rigPage();
  const auto t0 = Clock::now();
  bike_.start(domain_);
  QVERIFY(QTest::qWaitFor([&] { return nextButton(*w_)->isEnabled(); }, 15000));
  const double found_ms = msSince(t0);
  std::printf("bike-sim started -> both found, Next enabled: %.0f ms (polled every %d ms)\n",
              found_ms, RigPage::kDiscoveryPoll_ms);
  QVERIFY(found_ms < 15000.0);
  const QString status = page->ddsStatusLabel()->text();
  QVERIFY2(status.contains("Crank sensor found") && status.contains("Stimulator found") &&
               status.contains("Heartbeat from bike-sim"),
           qPrintable(status));
  QVERIFY(page->ddsMissingLabel()->text().contains("Both devices answer"));
  // the heartbeat's age moves on: the label is refreshed by the timer, not once
  QTest::qWait(600);
  QVERIFY(page->ddsStatusLabel()->text().contains("Heartbeat from bike-sim"));
  const QString shot = QDir::temp().filePath("fescycle-rig-dds.png");
  QVERIFY(w_->grab().save(shot, "PNG"));
  std::printf("screenshot: %s\n", qPrintable(shot));
  if (const QByteArray dir = qgetenv("FES_UI_SCREENSHOTS"); !dir.isEmpty()) {
    QVERIFY(w_->grab().save(QDir(QString::fromLocal8Bit(dir)).filePath("08-rig-dds.png"), "PNG"));
  }
  QVERIFY(next(*w_, kSessionsPage));
  QVERIFY(w_->state().rig());
  QVERIFY(std::dynamic_pointer_cast<DdsWizardRig>(w_->state().rig()));
  QVERIFY(w_->state().rig()->realTime());
  QVERIFY(!w_->sessionsPage()->fastBox()->isEnabled());
  const auto settings = w_->state().settings();
  QVERIFY(settings);
  // the bus is the run's: stored with its rig (the shipped profile: no profile field)
  QCOMPARE(settings->rig_spec, "device:dds?domain=" + std::to_string(domain_));
  QCOMPARE(ddsRig().options().domain, domain_);
}

void TestWizardDdsRig::oneSessionOnTheBike() {
  SessionsPage* s = w_->sessionsPage();
  // A machine loaded enough to starve a process for 50 ms (the crank stream's deadline) or
  // 100 ms (the bike's command lapse) stops the session through the safety layer, which is
  // right; the ride is then kept as stopped early (not a session) and the same session is
  // ridden again for this check, up to twice: a second starved ride in a row was seen
  // once at load 4.4 (a 100-ms controller lapse 7.85 s into the 10-s real-time ride).
  constexpr int kAttempts = 3;
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    s->skipRest();
    QVERIFY(waitEnabled(s->startButton(), 5000));
    RideSignalThreads signal_threads(w_->state().worker());
    const auto t0 = Clock::now();
    s->startButton()->click();
    QVERIFY(w_->state().stimulating());
    QVERIFY(waitIdle(*w_, 40000));
    const double wall_ms = msSince(t0);
    const pipeline::PipelineResult r = w_->state().result();
    const bool stopped = r.stopped_sessions.size() == static_cast<size_t>(attempt);
    QCOMPARE(r.sessions.size() + r.stopped_sessions.size(), static_cast<size_t>(attempt));
    const session::Recording& rec =
        stopped ? r.stopped_sessions.back().recording : r.sessions.back().recording;
    const std::string why =
        rec.stop_reason + " at " +
        (rec.samples.empty() ? std::string("start") : std::to_string(rec.samples.back().time_s)) +
        " s";
    if (rec.stopped_by_safety && attempt < kAttempts &&
        (rec.stop_cause == session::StopCause::stale_crank_data ||
         rec.stop_cause == session::StopCause::controller_lapse)) {
      std::printf(
          "session 1, ride %d, stopped by the safety layer (%s): a starved process on this "
          "loaded machine; kept as stopped early, riding session 1 again for the check\n",
          attempt, why.c_str());
      continue;
    }
    QVERIFY2(!rec.stopped_by_safety, why.c_str());
    QVERIFY(rec.samples.size() > 10);
    const double span_s = rec.samples.back().time_s - rec.samples.front().time_s;
    const double rate_Hz = static_cast<double>(rec.samples.size() - 1) / span_s;
    std::vector<double> dt;
    for (size_t i = 1; i < rec.samples.size(); ++i)
      dt.push_back(rec.samples[i].time_s - rec.samples[i - 1].time_s);
    std::sort(dt.begin(), dt.end());
    const double median_dt = dt[dt.size() / 2];
    double max_rpm = 0.0;
    for (const auto& sample : rec.samples) max_rpm = std::max(max_rpm, sample.cadence_rpm);
    std::printf(
        "session %d on the bike: %.1f s wall, %zu samples over %.2f s = %.1f Hz (median step "
        "%.1f ms; the stimulator's update period %.0f ms), mean %.1f RPM, peak %.1f RPM\n",
        attempt, wall_ms / 1e3, rec.samples.size(), span_s, rate_Hz, median_dt * 1e3,
        rec.sample_period_s * 1e3, r.sessions.back().mean_rpm, max_rpm);
    // one sample per 25-ms stimulator update, in real time over the planned 10 s
    QVERIFY(span_s > 9.0 && span_s < 11.0);
    QVERIFY(rate_Hz > 30.0 && rate_Hz < 45.0);
    QVERIFY(std::abs(median_dt - rec.sample_period_s) < 0.005);
    QVERIFY(wall_ms > 9000.0);  // real time: the bike's clock, not a fast rehearsal
    QVERIFY(max_rpm > 5.0);     // the bike's crank turned
    QCOMPARE(w_->state().next().session_ordinal, attempt + 1);
    const auto c = signal_threads.counts();
    const bool permitted = fes::testing::realTimePermitted();
    std::printf(
        "ride signals: %d, from the session's thread %d, emitted SCHED_FIFO %d, while the "
        "session's thread ran SCHED_FIFO %d (%s)\n",
        c.rides, c.from_worker, c.emitted_fifo, c.while_session_fifo,
        permitted ? "SCHED_FIFO permitted" : "SCHED_FIFO not permitted here");
    QVERIFY(c.rides > 50);  // 20-ms thinning over 10 s: ~500
    QCOMPARE(c.from_worker, 0);
    QCOMPARE(c.emitted_fifo, 0);
    // the session did run real time meanwhile, so the check above means something
    if (permitted) QVERIFY(c.while_session_fifo > 0);
    kept_ = r.sessions.size();
    return;
  }
  QFAIL("three rides of session 1 stopped by the safety layer");
}

bool TestWizardDdsRig::startSessionAndWaitForStimulation() {
  SessionsPage* s = w_->sessionsPage();
  s->skipRest();
  if (!waitEnabled(s->startButton(), 5000)) return false;
  s->startButton()->click();
  if (!w_->state().stimulating()) return false;
  // the bike reports a current > 0 (a muscle's window is open)
  return QTest::qWaitFor([&] { return bikeAppliedMax_mA(ddsRig()) > 0.0; }, 10000);
}

void TestWizardDdsRig::emergencyStopDuringStimulation() {
  QVERIFY(startSessionAndWaitForStimulation());
  QVERIFY(w_->emergencyStopButton()->isEnabled());
  const auto t0 = Clock::now();
  const qint64 t0_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count();
  key(*w_, Qt::Key_Space);
  const double layer_ms = static_cast<double>(w_->state().lastEmergencyStopNs() - t0_ns) / 1e6;
  // the bike's status says off, with the stop's reason
  DdsWizardRig& rig = ddsRig();
  QVERIFY(QTest::qWaitFor(
      [&] {
        const auto st = rig.ddsRig().stimulator().latestStatus();
        return st && !st->stop_reason().empty() && bikeAppliedMax_mA(rig) == 0.0;
      },
      3000));
  const double bike_ms = msSince(t0);
  const std::string bike_reason = rig.ddsRig().stimulator().latestStatus()->stop_reason();
  std::printf(
      "Space -> the safety layer's emergency stop: %.3f ms; -> the bike's status reports "
      "stimulation off (\"%s\"): %.1f ms (goal <= 50 ms)\n",
      layer_ms, bike_reason.c_str(), bike_ms);
  QVERIFY(layer_ms >= 0.0 && layer_ms < 1000.0);
  QVERIFY(bike_ms < 3000.0);
  QVERIFY(waitIdle(*w_, 10000));
  QCOMPARE(rig.safety().fault(), session::StopCause::emergency_stop);
  for (const auto& c : rig.safety().lastSent().channels) QCOMPARE(c.current_mA, 0.0);
  QCOMPARE(bikeAppliedMax_mA(rig), 0.0);
  QCOMPARE(w_->state().result().sessions.size(), kept_);     // the stopped one not kept
  QVERIFY(!w_->sessionsPage()->startButton()->isEnabled());  // never with a latched stop
}

void TestWizardDdsRig::bikeKilledMidSession() {
  QTest::mouseClick(w_->releaseButton(), Qt::LeftButton);
  QVERIFY(QTest::qWaitFor([&] { return !w_->state().emergencyStopLatched(); }, 5000));
  QVERIFY(startSessionAndWaitForStimulation());
  DdsWizardRig& rig = ddsRig();
  const double killed_at_s = rig.ddsRig().clock().now_s();  // the session's clock
  bike_.kill(SIGKILL);
  QVERIFY(waitIdle(*w_, 15000));
  // stimulation off: the layer forwarded nothing but zero after the stop
  for (const auto& c : rig.safety().lastSent().channels) QCOMPARE(c.current_mA, 0.0);
  // the session ended through the safety layer: kept with its cause, or (a stop that
  // cannot be cleared) not kept; either way the page says why
  const pipeline::PipelineResult r = w_->state().result();
  const QString page = w_->sessionsPage()->statusLabel()->text();
  std::printf("Sessions page: %s\n", qPrintable(page));
  if (r.sessions.size() == kept_ + 1) {
    const session::Recording& rec = r.sessions.back().recording;
    QVERIFY(rec.stopped_by_safety);
    QVERIFY(!rec.stop_reason.empty());
    const double stop_ms = (rec.samples.back().time_s - killed_at_s) * 1e3;
    std::printf(
        "the killed session stored: %zu samples, stop_reason \"%s\"; bike killed -> the session's "
        "last stimulator update: %.1f ms (goal <= 125 ms: the 100-ms stale timeout + one "
        "25-ms update)\n",
        rec.samples.size(), rec.stop_reason.c_str(), stop_ms);
    QVERIFY(stop_ms < 3000.0);
    QVERIFY(rec.samples.back().time_s < 9.0);  // ended early, not at its planned 10 s
    QVERIFY(page.contains("stopped by the safety layer"));
    QVERIFY(page.contains(QString::fromStdString(rec.stop_reason)));
  } else {
    QCOMPARE(r.sessions.size(), kept_);
    QVERIFY(page.contains("did not complete"));
    QVERIFY(page.contains("safety"));
  }
  std::printf("whole test: %.1f s\n", static_cast<double>(wall_.elapsed()) / 1e3);
}

// The project reopened in a new window (whose own domain is the default 0): the run's
// rig, domain and profile come from its stored rig_spec, and the Rig page shows them.
void TestWizardDdsRig::resumedRunJoinsTheSameBus() {
  w_.reset();
  auto w = openWizard(reducedBudget(dir_.path()));
  altKey(*w, Qt::Key_C);
  QTreeWidget* list = w->welcomePage()->riderList();
  for (int k = 0; k < list->topLevelItemCount(); ++k) {
    if (list->topLevelItem(k)->text(0) == "Bus Rider") list->setCurrentItem(list->topLevelItem(k));
  }
  QTest::qWait(200);  // Alt+C "clicks" the radio button after a short animation
  altKey(*w, Qt::Key_N);
  QVERIFY(QTest::qWaitFor([&] { return w->state().settings().has_value(); }, 5000));
  const RigChoice resumed = w->state().runRigChoice();
  std::printf("resumed run: rig_spec '%s' -> backend %s, domain %d\n",
              w->state().settings()->rig_spec.c_str(), resumed.backend.c_str(), resumed.dds_domain);
  QCOMPARE(resumed.backend, std::string("dds"));
  QCOMPARE(resumed.dds_domain, domain_);
  QCOMPARE(resumed.dds_profile, std::string());
  RigPage* page = w->rigPage();
  page->initializePage();
  QCOMPARE(page->ddsDomainBox()->value(), domain_);
  QCOMPARE(page->choice().dds_domain, domain_);
  w.reset();
}

void TestWizardDdsRig::rigSpecKeepsDomainAndProfile() {
  RigChoice c;
  c.backend = "dds";
  c.dds_domain = 17;
  c.dds_profile = "/etc/fes cycle/lan&v=2%.xml";
  const std::string spec = rigSpecOf(c);
  QCOMPARE(spec, std::string("device:dds?domain=17&profile=/etc/fes%20cycle/lan%26v%3D2%25.xml"));
  const auto parts = parseRigSpec(spec);
  QVERIFY(parts);
  QCOMPARE(parts->backend, std::string("dds"));
  QCOMPARE(parts->dds_domain.value_or(-1), 17);
  QCOMPARE(parts->dds_profile.value_or(""), c.dds_profile);
  // an older run's spec: the backend, no bus
  const auto old = parseRigSpec("device:dds");
  QVERIFY(old && old->backend == "dds" && !old->dds_domain && !old->dds_profile);
  // the virtual cyclist's spec is its profile or seed
  const auto virtual_rider = parseRigSpec("spastic");
  QVERIFY(virtual_rider && virtual_rider->backend.empty() && virtual_rider->cyclist == "spastic");
  for (const char* bad : {"device:dds?domain=233", "device:dds?domain=x", "device:dds?port=1",
                          "device:dds?domain=1&profile=%G1", "device:dds?domain", "device:"}) {
    QVERIFY2(!parseRigSpec(bad), bad);
  }
}

void TestWizardDdsRig::cleanupTestCase() {
  w_.reset();
  bike_.kill(SIGKILL);
}

QTEST_MAIN(TestWizardDdsRig)
#include "test_wizard_dds_rig.moc"
