#pragma once
// The wizard's one worker: every long piece of work (model, training, sessions,
// fine-tuning, evaluation, a test ramp) runs here, on one QThread, with the worker's own
// RiderProject connection. Progress reaches the GUI through queued signals; the GUI cancels
// by setting cancelFlag(), the engine's atomic flag, directly. A ride on real devices runs
// this thread SCHED_FIFO, and a queued signal allocates and takes the GUI's event-queue lock:
// so the engine's progress and ride callbacks only post to a ProgressRelay
// (devices/safety/progress_relay.h), whose own thread of normal scheduling emits progress()
// and ride(); finished() waits until the relays have emitted what was posted. The relays
// pace both to one per 20 ms of wall time, the newest, so a fast rehearsal cannot flood the
// GUI's queue and the last one (100 %, a session's last sample) still arrives.
// episode() (training, never real time: every episode is a point of the curve) is direct.
#include <QObject>
#include <QString>
#include <atomic>
#include <memory>
#include <optional>

#include "project/rider_project.h"
#include "project/stages.h"
#include "project/test_kill_hook.h"
#include "safety/progress_relay.h"
#include "session/rig_ports.h"
#include "wizard/wizard_rig.h"

namespace fes::ui {

enum class WorkKind { model, training, session, finetuning, evaluation, test_ramp };

class StageWorker : public QObject {
  Q_OBJECT
 public:
  // Starts the relays' threads: construct the worker outside any real-time scope.
  explicit StageWorker(QObject* parent = nullptr);

  // GUI thread: the engine's cancel flag; cleared by the worker when a task starts.
  std::atomic<bool>& cancelFlag() { return cancel_; }

  // These run on the worker's thread (call them through QMetaObject::invokeMethod with a
  // functor, queued). Each ends with finished().
  void openProject(const QString& path);
  void runModel(store::RowId run);
  void runTraining(store::RowId run);
  void runSession(store::RowId run, std::shared_ptr<WizardRig> rig);
  void runFineTune(store::RowId run);
  void runEvaluation(store::RowId run, std::shared_ptr<WizardRig> rig);
  // Ramps one channel from 0 to `current_mA` over `seconds` through the safety layer with
  // the rider at rest, then stops and lets the rider rest `rest_s`.
  void runTestRamp(std::shared_ptr<WizardRig> rig, int channel, double current_mA,
                   double pulse_width_us, double frequency_Hz, double seconds, double rest_s);
  // Clears a latched emergency stop (the safety layer's reset belongs to the thread that
  // sends, this one).
  void releaseEmergencyStop(std::shared_ptr<WizardRig> rig);

 signals:
  void progress(double fraction, const QString& message);
  void episode(int episode, int max_episodes, double episode_return, double best_test_return);
  void ride(double time_s, double cadence_rpm, double crank_angle_deg);
  // ok: the stage completed (or was cancelled: nothing committed); message: the error or
  // the stage's one-line summary
  void finished(fes::ui::WorkKind kind, bool ok, bool cancelled, const QString& message);

 private:
  project::StageContext context();
  // context() for a stage call on `run`, with the test hook FESCYCLE_TEST_KILL_AT armed for
  // it as `fescycle --headless` arms it (engine/project/test_kill_hook.h; unset: nothing).
  project::StageContext stageContext(store::RowId run);
  void finish(WorkKind kind, const Result<project::StageOutcome>& outcome);
  // emits finished() after everything the relays hold (nothing of a task arrives after it)
  void emitFinished(WorkKind kind, bool ok, bool cancelled, const QString& message);
  bool ready(WorkKind kind);

  struct RideSample {
    double time_s = 0.0, cadence_rpm = 0.0, crank_angle_deg = 0.0;
  };

  std::optional<project::RiderProject> project_;
  std::atomic<bool> cancel_{false};
  project::TestKillHook kill_hook_;  // tests only; reads FESCYCLE_TEST_KILL_AT once
  // last: their threads emit this object's signals, so they stop first
  devices::ProgressRelay<devices::ProgressUpdate> progress_relay_;
  devices::ProgressRelay<RideSample> ride_relay_;
};

}  // namespace fes::ui

Q_DECLARE_METATYPE(fes::ui::WorkKind)
