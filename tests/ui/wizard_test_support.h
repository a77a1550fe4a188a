#pragma once
// Helpers shared by the wizard's QtTests (tests/ui/test_wizard_*.cpp, test_estop.cpp):
// a wizard on a temporary projects folder with the reduced budget, keyboard input to the
// focused widget, and waiting for the worker.
#include <QAbstractButton>
#include <QApplication>
#include <QElapsedTimer>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QTreeWidget>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "wizard/setup_wizard.h"
#include "wizard/stage_worker.h"
#include "wizard/train_page.h"
#include "wizard/welcome_page.h"
#include "wizard/wizard_config.h"

namespace fes::ui::test {

inline WizardConfig reducedBudget(const QString& projects_dir) {
  WizardConfig c;
  c.projects_dir = projects_dir;
  c.test_budget = true;
  c.seed = 1;
  return c;
}

inline std::unique_ptr<SetupWizard> openWizard(const WizardConfig& config) {
  auto w = std::make_unique<SetupWizard>(config);
  w->show();
  w->activateWindow();
  if (!QTest::qWaitForWindowActive(w.get())) QTest::qWait(50);
  QTest::qWait(20);  // the first page's focus is given after it is shown
  return w;
}

// A key to whatever has the keyboard focus (as a person typing), else to the window.
inline void key(QWidget& window, Qt::Key k, Qt::KeyboardModifiers m = Qt::NoModifier) {
  QWidget* target = QApplication::focusWidget() ? QApplication::focusWidget() : &window;
  QTest::keyClick(target, k, m);
}
inline void altKey(QWidget& window, Qt::Key k) { key(window, k, Qt::AltModifier); }
inline void typeText(QWidget& window, const QString& text) {
  QWidget* target = QApplication::focusWidget() ? QApplication::focusWidget() : &window;
  QTest::keyClicks(target, text);
}

inline bool waitIdle(SetupWizard& w, int timeout_ms = 120000) {
  return QTest::qWaitFor([&] { return !w.state().busy(); }, timeout_ms);
}
inline bool waitEnabled(QAbstractButton* b, int timeout_ms = 120000) {
  return QTest::qWaitFor([&] { return b->isEnabled(); }, timeout_ms);
}
inline QAbstractButton* nextButton(SetupWizard& w) { return w.button(QWizard::NextButton); }

// Alt+N once Next is enabled; true when the wizard then shows page `expected`.
inline bool next(SetupWizard& w, int expected) {
  if (!waitEnabled(nextButton(w), 20000)) return false;
  altKey(w, Qt::Key_N);
  const bool there = QTest::qWaitFor([&] { return w.currentId() == expected; }, 5000);
  QTest::qWait(30);  // the page gives its focus once shown
  return there;
}

// A second visit to `dir`: "Continue a rider" (Alt+C), `rider` chosen in the list, Alt+N.
inline std::unique_ptr<SetupWizard> reopenRider(const QString& dir, const QString& rider) {
  auto w = openWizard(reducedBudget(dir));
  altKey(*w, Qt::Key_C);
  QTreeWidget* list = w->welcomePage()->riderList();
  if (list->topLevelItemCount() < 1) return w;
  for (int k = 0; k < list->topLevelItemCount(); ++k) {
    if (list->topLevelItem(k)->text(0) == rider) list->setCurrentItem(list->topLevelItem(k));
  }
  QTest::qWait(200);  // Alt+C "clicks" the radio button after a short animation
  altKey(*w, Qt::Key_N);
  QTest::qWait(30);
  return w;
}

// From the Welcome page to the Rig page for `rider_name`: measurement, the model, and the
// training on the wizard's budget (up to 5 min). False at the first step that does not get
// there, which it names on stderr.
inline bool trainToTheRigPage(SetupWizard& w, const QString& rider_name) {
  const auto step = [](bool ok, const char* what) {
    if (!ok) std::fprintf(stderr, "trainToTheRigPage: %s failed\n", what);
    return ok;
  };
  w.welcomePage()->nameEdit()->setText(rider_name);
  if (!step(next(w, kMeasurePage), "Next to Measure")) return false;
  if (!step(next(w, kModelPage), "Next to Model")) return false;
  if (!step(waitIdle(w), "the model")) return false;
  if (!step(next(w, kTrainPage), "Next to Train")) return false;
  w.trainPage()->startButton()->click();
  if (!step(waitIdle(w, 300000), "the training")) return false;
  return step(next(w, kRigPage), "Next to Rig");
}

// Event-loop latency: a 10-ms QTimer and how late each tick came.
class LatencyProbe {
 public:
  LatencyProbe() {
    timer_.setTimerType(Qt::PreciseTimer);
    timer_.setInterval(10);
    QObject::connect(&timer_, &QTimer::timeout, [this] {
      const qint64 now = clock_.nsecsElapsed();
      if (last_ >= 0) lateness_ms_.push_back(static_cast<double>(now - last_) / 1e6 - 10.0);
      last_ = now;
    });
  }
  void start() {
    clock_.start();
    last_ = -1;
    timer_.start();
  }
  void stop() { timer_.stop(); }
  double percentile(double p) const {
    if (lateness_ms_.empty()) return 0.0;
    std::vector<double> v = lateness_ms_;
    std::sort(v.begin(), v.end());
    const auto k = static_cast<size_t>(p * static_cast<double>(v.size() - 1));
    return std::max(0.0, v[k]);
  }
  void print(const char* what) const {
    std::printf(
        "%s: event-loop lateness of a 10-ms timer over %zu ticks: p50 %.2f ms, p99 %.2f "
        "ms, max %.2f ms (goal p99 <= 50 ms)\n",
        what, lateness_ms_.size(), percentile(0.5), percentile(0.99), percentile(1.0));
    std::fflush(stdout);
  }
  size_t ticks() const { return lateness_ms_.size(); }

 private:
  QTimer timer_;
  QElapsedTimer clock_;
  qint64 last_ = -1;
  std::vector<double> lateness_ms_;
};

// What the worker sends the pages, as it is emitted (direct connections, on the relays'
// thread): the time of every ride signal and every progress signal.
class WorkerSignals {
 public:
  explicit WorkerSignals(StageWorker* worker) {
    ride_connection_ = QObject::connect(
        worker, &StageWorker::ride, worker,
        [this](double time_s, double, double) {
          const std::lock_guard lock(mutex_);
          ride_times_.push_back(time_s);
        },
        Qt::DirectConnection);
    progress_connection_ = QObject::connect(
        worker, &StageWorker::progress, worker,
        [this](double fraction, const QString& message) {
          const std::lock_guard lock(mutex_);
          progress_.emplace_back(fraction, message);
        },
        Qt::DirectConnection);
  }
  ~WorkerSignals() {
    QObject::disconnect(ride_connection_);
    QObject::disconnect(progress_connection_);
  }
  WorkerSignals(const WorkerSignals&) = delete;
  WorkerSignals& operator=(const WorkerSignals&) = delete;
  std::vector<double> rideTimes() {
    const std::lock_guard lock(mutex_);
    return ride_times_;
  }
  std::vector<std::pair<double, QString>> progress() {
    const std::lock_guard lock(mutex_);
    return progress_;
  }

 private:
  QMetaObject::Connection ride_connection_, progress_connection_;
  std::mutex mutex_;
  std::vector<double> ride_times_;
  std::vector<std::pair<double, QString>> progress_;
};

}  // namespace fes::ui::test
