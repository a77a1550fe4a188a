#include "wizard/wizard_state.h"

#include <QDir>
#include <algorithm>
#include <chrono>

#include "dds/dds_options.h"
#include "dds/dds_rig_spec.h"

namespace fes::ui {
namespace {

qint64 monotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::string rigSpecOf(const RigChoice& choice) {
  if (choice.backend == "virtual") return choice.cyclist;
  if (choice.backend == "dds") return devices::ddsRigSpec(choice.dds_domain, choice.dds_profile);
  return "device:" + choice.backend;
}

WizardState::WizardState(WizardConfig options, QObject* parent)
    : QObject(parent), options_(std::move(options)), real_time_(!options_.test_budget) {
  qRegisterMetaType<fes::ui::WorkKind>("fes::ui::WorkKind");
  worker_ = new StageWorker();
  worker_->moveToThread(&thread_);
  connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
  connect(
      worker_, &StageWorker::finished, this,
      [this](WorkKind kind, bool ok, bool cancelled, const QString& message) {
        busy_.reset();
        if (stimulating_) {
          stimulating_ = false;
          emit stimulatingChanged(false);
        }
        emit busyChanged(false);
        emit workFinished(kind, ok, cancelled, message);
        emit emergencyStopChanged(emergencyStopLatched());
      },
      Qt::QueuedConnection);
  thread_.setObjectName("fescycle-worker");
  thread_.start();
  QDir().mkpath(options_.projects_dir);
}

WizardState::~WizardState() {
  // a closed window must not leave a stage running: cancel, stop any stimulation, wait
  worker_->cancelFlag().store(true);
  if (rig_) rig_->safety().stopAll();
  thread_.quit();
  thread_.wait();
}

bool WizardState::createProject(const QString& rider_name, QString* error) {
  const std::string name = rider_name.trimmed().toStdString();
  if (name.empty()) {
    *error = tr("Please type the rider's name.");
    return false;
  }
  const std::string path = project::newProjectPath(options_.projects_dir.toStdString(), name);
  auto created = project::RiderProject::create(path, name);
  if (!created) {
    *error = QString::fromStdString(created.error());
    return false;
  }
  project_.emplace(std::move(created).value());
  rig_choice_.reset();
  rig_.reset();
  QMetaObject::invokeMethod(worker_,
                            [w = worker_, p = QString::fromStdString(path)] { w->openProject(p); });
  emit projectChanged();
  return true;
}

bool WizardState::openProject(const QString& path, QString* error) {
  auto opened = project::RiderProject::open(path.toStdString());
  if (!opened) {
    *error = QString::fromStdString(opened.error());
    return false;
  }
  project_.emplace(std::move(opened).value());
  rig_.reset();
  loadRigChoice();
  QMetaObject::invokeMethod(worker_, [w = worker_, path] { w->openProject(path); });
  emit projectChanged();
  return true;
}

std::optional<store::RowId> WizardState::run() const {
  if (!project_) return std::nullopt;
  auto run = project_->currentRun();
  if (!run) return std::nullopt;
  return run.value();
}

bool WizardState::startRun(const Setup& setup, const project::RunSettings& settings,
                           QString* error) {
  auto run = project::measureStage(*project_, setup, settings);
  if (!run) {
    *error = QString::fromStdString(run.error());
    return false;
  }
  rig_.reset();
  rig_choice_.reset();
  emit projectChanged();
  return true;
}

project::NextStage WizardState::next() const {
  const auto r = run();
  if (!r) return {};
  auto n = project::nextStage(*project_, *r);
  return n ? n.value() : project::NextStage{};
}

std::optional<Setup> WizardState::setup() const {
  const auto r = run();
  if (!r) return std::nullopt;
  auto s = project_->runSetup(*r);
  if (!s) return std::nullopt;
  return s.value();
}

std::optional<project::RunSettings> WizardState::settings() const {
  const auto r = run();
  if (!r) return std::nullopt;
  auto s = project_->runSettings(*r);
  if (!s) return std::nullopt;
  return s.value();
}

bool WizardState::updateSettings(const project::RunSettings& settings, QString* error) {
  const auto r = run();
  if (!r) {
    *error = tr("There is no measured setup yet.");
    return false;
  }
  if (busy()) {
    *error = tr("Wait until the current work has finished.");
    return false;
  }
  auto updated = project_->updateRunSettings(*r, settings);
  if (!updated) {
    *error = QString::fromStdString(updated.error());
    return false;
  }
  if (updated.value()) emit projectChanged();
  return true;
}

pipeline::PipelineResult WizardState::result() const {
  const auto r = run();
  if (!r) return {};
  auto loaded = project::loadRunResult(*project_, *r);
  return loaded ? std::move(loaded).value() : pipeline::PipelineResult{};
}

QString WizardState::riderName() const {
  if (!project_) return {};
  auto name = project_->riderName();
  return name ? QString::fromStdString(name.value()) : QString();
}

devices::SafetyLimits WizardState::limitsFor(const RigChoice& choice) {
  // the rider's configured stimulation is the limit; settings beyond the device's range
  // (the Rig page cannot produce them) are first brought into it, so the limits are never
  // above the device nor above the settings
  session::StimulationSettings within = choice.stimulation;
  const devices::SafetyLimits device;
  for (size_t k = 0; k < within.max_current_mA.size(); ++k) {
    within.max_current_mA[k] = std::clamp(within.max_current_mA[k], 0.0, device.max_current_mA[k]);
  }
  within.pulse_width_us = std::clamp(within.pulse_width_us, 0.0, device.max_pulse_width_us);
  within.frequency_Hz =
      std::clamp(within.frequency_Hz, device.min_frequency_Hz, devices::kDeviceMaxFrequency_Hz);
  auto limits = devices::limitsFromSettings(within, "rig settings");
  if (limits) return limits.value();
  devices::SafetyLimits nothing;  // unreadable settings (NaN): no stimulation at all
  nothing.max_current_mA.fill(0.0);
  nothing.max_charge_per_pulse_uC = 0.0;
  return nothing;
}

std::shared_ptr<WizardRig> WizardState::buildRig(const RigChoice& choice, QString* error) const {
  const auto measured = setup();
  if (!measured) {
    *error = tr("There is no measured setup yet.");
    return nullptr;
  }
  if (choice.backend == "dds") {
    // the bus answers only after discovery: the Rig page opens it and waits (ddsRig())
    *error = tr("Choose the devices on the bus on the Rig page; they answer there.");
    return nullptr;
  }
  if (choice.backend != "virtual") {
    *error = tr("Real devices are not available in this version.");
    return nullptr;
  }
  auto rig =
      PacedVirtualRig::create(*measured, choice.cyclist, choice.stimulation, limitsFor(choice));
  if (!rig) {
    *error = QString::fromStdString(rig.error());
    return nullptr;
  }
  rig.value()->setRealTime(choice.real_time);
  return std::shared_ptr<WizardRig>(std::move(rig).value());
}

RigChoice WizardState::runRigChoice() const {
  RigChoice c;
  c.real_time = real_time_;
  c.dds_domain = dds_domain_;
  c.dds_profile = dds_profile_;
  const auto s = settings();
  if (!s) return c;
  // the run's bus (domain and profile) when it stores one; this window's otherwise
  if (const auto parts = parseRigSpec(s->rig_spec)) {
    if (parts->backend.empty()) {
      c.cyclist = parts->cyclist;
    } else {
      c.backend = parts->backend;
      if (parts->dds_domain) c.dds_domain = *parts->dds_domain;
      if (parts->dds_domain || parts->dds_profile) c.dds_profile = parts->dds_profile.value_or("");
    }
  }
  c.stimulation = s->options.stimulation;
  return c;
}

bool WizardState::setRigChoice(const RigChoice& choice, QString* error) {
  if (busy()) {
    *error = tr("Wait until the current work has finished.");
    return false;
  }
  auto current = settings();
  if (!current) {
    *error = tr("There is no measured setup yet.");
    return false;
  }
  // the same rig and stimulation keep the rig (and the virtual rider's fatigue): only the
  // pace changes
  const bool same = rig_ && rig_choice_ && rig_choice_->backend == choice.backend &&
                    rig_choice_->cyclist == choice.cyclist &&
                    rig_choice_->stimulation.max_current_mA == choice.stimulation.max_current_mA &&
                    rig_choice_->stimulation.pulse_width_us == choice.stimulation.pulse_width_us &&
                    rig_choice_->stimulation.frequency_Hz == choice.stimulation.frequency_Hz &&
                    rig_choice_->dds_domain == choice.dds_domain &&
                    rig_choice_->dds_profile == choice.dds_profile;
  std::shared_ptr<WizardRig> rig;
  if (same) {
    rig = rig_;
  } else if (choice.backend == "dds") {
    // the open bus rig, once both devices answer (the Rig page enables Next only then)
    auto dds = ddsRig(choice, error);
    if (!dds) return false;
    if (const DdsDiscoveryStatus status = dds->discoveryStatus(); !status.ready()) {
      *error = status.missing;
      return false;
    }
    rig = dds;
  } else {
    rig = buildRig(choice, error);
  }
  if (!rig) return false;
  project::RunSettings wanted = *current;
  wanted.rig_spec = rigSpecOf(choice);
  wanted.options.stimulation = choice.stimulation;
  if (!updateSettings(wanted, error)) return false;
  rig->setRealTime(choice.real_time);
  rig_ = std::move(rig);
  rig_choice_ = choice;
  real_time_ = choice.real_time;
  dds_domain_ = choice.dds_domain;
  dds_profile_ = choice.dds_profile;
  if (choice.backend != "dds") closeDdsRig();
  return true;
}

std::shared_ptr<DdsWizardRig> WizardState::ddsRig(const RigChoice& choice, QString* error) {
  devices::DdsOptions options;
  const std::optional<std::string> profile =
      choice.dds_profile.empty() ? std::nullopt : std::optional<std::string>(choice.dds_profile);
  if (const std::string e =
          devices::parseDdsOptions(std::to_string(choice.dds_domain), profile,
                                   options_.resources_dir.toStdString(), &options);
      !e.empty()) {
    *error = tr("The DDS settings are not usable: %1").arg(QString::fromStdString(e));
    return nullptr;
  }
  const session::StimulationSettings& st = choice.stimulation;
  if (dds_rig_ && dds_rig_->options().domain == options.domain &&
      dds_rig_->options().profile_path == options.profile_path &&
      dds_stimulation_.max_current_mA == st.max_current_mA &&
      dds_stimulation_.pulse_width_us == st.pulse_width_us &&
      dds_stimulation_.frequency_Hz == st.frequency_Hz) {
    return dds_rig_;
  }
  // a new address or new limits: a new participant (the layer's limits are fixed); never
  // while the old one is riding
  if (busy() && dds_rig_ && rig_ == dds_rig_) {
    *error = tr("Wait until the current work has finished.");
    return nullptr;
  }
  closeDdsRig();
  if (rig_ && rig_ == dds_rig_) {
    rig_.reset();
    rig_choice_.reset();
  }
  dds_rig_.reset();  // leave the bus before joining it again
  auto opened = DdsWizardRig::open(options, limitsFor(choice));
  if (!opened) {
    *error = QString::fromStdString(opened.error());
    return nullptr;
  }
  dds_rig_ = std::shared_ptr<DdsWizardRig>(std::move(opened).value());
  dds_stimulation_ = st;
  return dds_rig_;
}

void WizardState::closeDdsRig() {
  if (dds_rig_ && rig_ != dds_rig_) dds_rig_.reset();
}

void WizardState::loadRigChoice() {
  rig_choice_.reset();
  // once session 1 has been ridden, the run's rig and stimulation are fixed: rebuild that
  // rig; before, the Rig page shows them to confirm (or change)
  const project::NextStage n = next();
  const bool ridden = (n.stage == project::StageId::session && n.session_ordinal > 1) ||
                      n.stage == project::StageId::finetuning ||
                      n.stage == project::StageId::evaluation || n.stage == project::StageId::done;
  if (!ridden) return;
  const RigChoice c = runRigChoice();
  QString ignored;
  if (auto rig = buildRig(c, &ignored)) {
    rig_ = std::move(rig);
    rig_choice_ = c;
  }
}

bool WizardState::runOnWorker(WorkKind kind, std::function<void(StageWorker&)> task) {
  if (busy_) return false;
  busy_ = kind;
  const bool stimulates =
      kind == WorkKind::session || kind == WorkKind::evaluation || kind == WorkKind::test_ramp;
  emit busyChanged(true);
  if (stimulates) {
    stimulating_ = true;
    emit stimulatingChanged(true);
  }
  QMetaObject::invokeMethod(worker_, [w = worker_, task = std::move(task)] { task(*w); });
  return true;
}

void WizardState::cancel() { worker_->cancelFlag().store(true); }

void WizardState::emergencyStop() {
  if (rig_) rig_->emergencyStop();
  worker_->cancelFlag().store(true);
  last_estop_ns_ = monotonicNs();
  emit emergencyStopChanged(true);
}

bool WizardState::emergencyStopLatched() const {
  return rig_ && rig_->safety().fault() == session::StopCause::emergency_stop;
}

void WizardState::releaseEmergencyStop() {
  if (!rig_ || busy_) return;
  QMetaObject::invokeMethod(worker_, [w = worker_, rig = rig_, this] {
    w->releaseEmergencyStop(rig);
    QMetaObject::invokeMethod(this, [this] { emit emergencyStopChanged(emergencyStopLatched()); });
  });
}

}  // namespace fes::ui
