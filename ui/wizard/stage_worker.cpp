#include "wizard/stage_worker.h"

#include <algorithm>
#include <chrono>
#include <memory>

#include "safety/real_time_thread.h"

namespace fes::ui {
namespace {

// at most one progress() and one ride() signal per 20 ms: a fast rehearsal (the virtual
// cyclist as fast as the CPU allows, fine-tuning's steps) cannot flood the GUI's queue;
// the relays pace them and deliver the newest (progress_relay.h), flushed before finished()
constexpr auto kSignalInterval = std::chrono::milliseconds(20);

// A ride on real devices runs SCHED_FIFO (when permitted), as --headless does: a session
// loop waiting for a core would trip the lapse rule (devices/safety/real_time_thread.h).
// The virtual cyclist can switch to as-fast-as-possible mid-ride, so it never does.
std::unique_ptr<devices::RealTimeThreadScope> realTimeFor(const WizardRig& rig) {
  if (rig.isVirtual()) return nullptr;
  return std::make_unique<devices::RealTimeThreadScope>(devices::kSessionLoopPriority);
}

}  // namespace

StageWorker::StageWorker(QObject* parent)
    : QObject(parent),
      progress_relay_(
          [this](const devices::ProgressUpdate& u) {
            emit progress(u.fraction, QString::fromStdString(u.detail));
          },
          kSignalInterval),
      ride_relay_(
          [this](const RideSample& r) { emit ride(r.time_s, r.cadence_rpm, r.crank_angle_deg); },
          kSignalInterval) {}

void StageWorker::openProject(const QString& path) {
  project_.reset();
  // a failure leaves no project: the next task reports it (ready())
  auto opened = project::RiderProject::open(path.toStdString());
  if (opened) project_.emplace(std::move(opened).value());
}

project::StageContext StageWorker::context() {
  cancel_.store(false);
  project::StageContext c;
  c.cancel = &cancel_;
  c.progress = [this](double fraction, const std::string& message) {
    progress_relay_.postInPlace([&](devices::ProgressUpdate& u) {
      u.fraction = fraction;
      u.detail.assign(message);
    });
  };
  c.episode = [this](int e, int n, double ret, double best) { emit episode(e, n, ret, best); };
  c.ride = [this](double t, double rpm, double angle) { ride_relay_.post({t, rpm, angle}); };
  return c;
}

project::StageContext StageWorker::stageContext(store::RowId run) {
  project::StageContext c = context();
  if (kill_hook_.active()) {
    if (const auto next = project::nextStage(*project_, run)) {
      kill_hook_.arm(&c, next.value());
      kill_hook_.armCommit(project_->store(), next.value());
    }
  }
  return c;
}

void StageWorker::emitFinished(WorkKind kind, bool ok, bool cancelled, const QString& message) {
  progress_relay_.flush();
  ride_relay_.flush();
  emit finished(kind, ok, cancelled, message);
}

bool StageWorker::ready(WorkKind kind) {
  if (project_) return true;
  emitFinished(kind, false, false, tr("No rider project is open."));
  return false;
}

void StageWorker::finish(WorkKind kind, const Result<project::StageOutcome>& outcome) {
  if (!outcome) {
    emitFinished(kind, false, false, QString::fromStdString(outcome.error()));
    return;
  }
  emitFinished(kind, true, outcome->cancelled, QString::fromStdString(outcome->summary));
}

void StageWorker::runModel(store::RowId run) {
  if (!ready(WorkKind::model)) return;
  finish(WorkKind::model, project::modelStage(*project_, run));
}

void StageWorker::runTraining(store::RowId run) {
  if (!ready(WorkKind::training)) return;
  finish(WorkKind::training, project::trainingStage(*project_, run, stageContext(run)));
}

void StageWorker::runSession(store::RowId run, std::shared_ptr<WizardRig> rig) {
  if (!ready(WorkKind::session)) return;
  auto ridden = [&] {
    const auto real_time = realTimeFor(*rig);
    return project::sessionStage(*project_, run, *rig, stageContext(run));
  }();
  finish(WorkKind::session, ridden);
}

void StageWorker::runFineTune(store::RowId run) {
  if (!ready(WorkKind::finetuning)) return;
  finish(WorkKind::finetuning, project::fineTuneStage(*project_, run, stageContext(run)));
}

void StageWorker::runEvaluation(store::RowId run, std::shared_ptr<WizardRig> rig) {
  if (!ready(WorkKind::evaluation)) return;
  auto ridden = [&] {
    const auto real_time = realTimeFor(*rig);
    return project::evaluationStage(*project_, run, *rig, stageContext(run));
  }();
  finish(WorkKind::evaluation, ridden);
}

void StageWorker::runTestRamp(std::shared_ptr<WizardRig> rig, int channel, double current_mA,
                              double pulse_width_us, double frequency_Hz, double seconds,
                              double rest_s) {
  project::StageContext c = context();
  if (rig->safety().latched()) {
    emitFinished(WorkKind::test_ramp, false, false,
                 tr("The emergency stop is engaged; release it first."));
    return;
  }
  rig->prepareSession(0.0);
  session::RigPorts ports = rig->ports();
  const double period = 0.025;
  bool refused = false;
  double peak_rpm = 0.0;
  for (double t = 0.0; t <= seconds + 1e-9 && !cancel_.load(); t += period) {
    session::StimulationCommand command;
    command.frequency_Hz = frequency_Hz;
    command.channels[static_cast<size_t>(channel)] = {current_mA * std::min(1.0, t / seconds),
                                                      pulse_width_us};
    if (!ports.stimulator->send(command)) {
      refused = true;
      break;
    }
    ports.clock->waitUntil(t + period);
    if (const auto reading = ports.sensor->latest()) {
      peak_rpm = std::max(peak_rpm, std::abs(reading->cadence_rpm));
      c.ride(reading->time_s, reading->cadence_rpm, reading->crank_angle_deg);
    }
    c.progress(std::min(1.0, t / seconds), {});
  }
  ports.stimulator->stopAll();
  const std::string reason = rig->safety().stopReason();
  rig->rest(rest_s);
  if (refused) {
    emitFinished(WorkKind::test_ramp, false, false,
                 tr("Stopped by the safety layer: %1").arg(QString::fromStdString(reason)));
    return;
  }
  emitFinished(WorkKind::test_ramp, true, cancel_.load(),
               tr("Ramp done: the crank moved at up to %1 RPM.").arg(peak_rpm, 0, 'f', 1));
}

void StageWorker::releaseEmergencyStop(std::shared_ptr<WizardRig> rig) {
  if (rig) rig->safety().reset();
}

}  // namespace fes::ui
