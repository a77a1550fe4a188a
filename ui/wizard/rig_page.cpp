#include "wizard/rig_page.h"

#include <QFileDialog>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QVBoxLayout>

#include "safety/safety_limits.h"

namespace fes::ui {

RigPage::RigPage(WizardState& state, QWidget* parent) : WizardPage(state, parent) {
  setTitle(tr("Rig and stimulation"));
  setSubTitle(
      tr("Choose what the sessions ride on and how strong the stimulation may be. "
         "Nothing can be set beyond the safety limits."));
  const devices::SafetyLimits limits;
  auto* layout = new QHBoxLayout(this);
  auto* left = new QVBoxLayout();
  auto* rig_box = new QGroupBox(tr("Rig"), this);
  auto* rl = new QVBoxLayout(rig_box);
  for (const RigBackend& b : rigBackends()) {
    auto* radio = new QRadioButton(tr(b.label.c_str()), rig_box);
    radio->setObjectName(QString::fromStdString(b.id));
    radio->setEnabled(b.available);
    if (!b.available) radio->setToolTip(tr(b.why_not.c_str()));
    radio->setAccessibleName(tr(b.label.c_str()));
    backends_.push_back(radio);
    rl->addWidget(radio);
    if (!b.available) {
      rl->addWidget(makeText("<small>" + tr(b.why_not.c_str()) + "</small>", rig_box));
    }
  }
  backends_.front()->setChecked(true);
  auto* cyclist_row = new QFormLayout();
  cyclist_ = new QComboBox(rig_box);
  cyclist_->addItem(tr("Typical rider"), "typical");
  cyclist_->addItem(tr("Weak muscles"), "weak");
  cyclist_->addItem(tr("Spastic (stiff joints)"), "spastic");
  cyclist_->addItem(tr("Tires quickly"), "fatigable");
  cyclist_->addItem(tr("Random rider from a seed"), "seed");
  cyclist_->setAccessibleName(tr("Virtual cyclist"));
  seed_ = new QSpinBox(rig_box);
  seed_->setRange(0, 1000000);
  seed_->setValue(7);
  seed_->setAccessibleName(tr("Virtual cyclist seed"));
  seed_->setEnabled(false);
  auto* cyclist_label = new QLabel(tr("&Virtual cyclist"), rig_box);
  cyclist_label->setBuddy(cyclist_);
  auto* seed_label = new QLabel(tr("S&eed"), rig_box);
  seed_label->setBuddy(seed_);
  cyclist_row->addRow(cyclist_label, cyclist_);
  cyclist_row->addRow(seed_label, seed_);
  // the chosen backend's own settings below the choices: the virtual cyclist's, or the bus's
  virtual_settings_ = new QWidget(rig_box);
  auto* vl = new QVBoxLayout(virtual_settings_);
  vl->setContentsMargins(0, 0, 0, 0);
  vl->addLayout(cyclist_row);
  real_time_ = new QCheckBox(tr("Sessions in &real time (untick for a fast rehearsal)"), rig_box);
  real_time_->setChecked(!state_.options().test_budget);
  real_time_->setAccessibleName(tr("Sessions in real time"));
  vl->addWidget(real_time_);
  vl->addWidget(makeText("<small>" +
                             tr("The virtual cyclist is a simulated person whose muscles "
                                "differ from your model, so you can rehearse every step "
                                "safely.") +
                             "</small>",
                         rig_box));
  rl->addWidget(virtual_settings_);
  // the devices on the bus: where they answer, and whether they do (polled, never pushed
  // by a DDS listener)
  dds_box_ = new QWidget(rig_box);
  auto* dl = new QFormLayout(dds_box_);
  dl->setContentsMargins(0, 0, 0, 0);
  dds_domain_ = new QSpinBox(dds_box_);
  dds_domain_->setRange(0, devices::kMaxDdsDomain);
  dds_domain_->setValue(0);
  dds_domain_->setAccessibleName(tr("DDS domain"));
  dds_domain_->setToolTip(
      tr("The number the bike and the stimulator were started with "
         "(--domain); 0 unless your rig says otherwise."));
  auto* domain_label = new QLabel(tr("&Domain"), dds_box_);
  domain_label->setBuddy(dds_domain_);
  dds_profile_ = new QLineEdit(dds_box_);
  dds_profile_->setPlaceholderText(tr("built in: this computer only"));
  dds_profile_->setAccessibleName(tr("DDS profile file"));
  dds_profile_->setToolTip(
      tr("Optional: a Fast DDS XML profile, e.g. resources/dds/lan.xml "
         "for a bike on another computer of your network."));
  dds_browse_ = new QPushButton(tr("Bro&wse..."), dds_box_);
  dds_browse_->setAccessibleName(tr("Choose a DDS profile file"));
  auto* profile_row = new QHBoxLayout();
  profile_row->addWidget(dds_profile_, 1);
  profile_row->addWidget(dds_browse_);
  auto* profile_label = new QLabel(tr("&Profile"), dds_box_);
  profile_label->setBuddy(dds_profile_);
  dds_status_ = makeText({}, dds_box_);
  dds_status_->setAccessibleName(tr("Devices found on the bus"));
  dds_missing_ = makeText({}, dds_box_);
  dds_missing_->setAccessibleName(tr("What is missing on the bus"));
  dl->addRow(domain_label, dds_domain_);
  dl->addRow(profile_label, profile_row);
  dl->addRow(dds_status_);
  dl->addRow(dds_missing_);
  rl->addWidget(dds_box_);
  left->addWidget(rig_box);
  auto* pulse_box = new QGroupBox(tr("Pulses (all channels)"), this);
  auto* pf = new QFormLayout(pulse_box);
  pulse_width_ = new QDoubleSpinBox(pulse_box);
  pulse_width_->setRange(50.0, limits.max_pulse_width_us);
  pulse_width_->setDecimals(0);
  pulse_width_->setSingleStep(10.0);
  pulse_width_->setSuffix(" µs");
  pulse_width_->setValue(session::StimulationSettings{}.pulse_width_us);
  pulse_width_->setAccessibleName(tr("Pulse width"));
  frequency_ = new QDoubleSpinBox(pulse_box);
  frequency_->setRange(limits.min_frequency_Hz, limits.max_frequency_Hz);
  frequency_->setDecimals(0);
  frequency_->setSuffix(" Hz");
  frequency_->setValue(session::StimulationSettings{}.frequency_Hz);
  frequency_->setAccessibleName(tr("Pulse frequency"));
  auto* pw_label = new QLabel(tr("Pulse &width"), pulse_box);
  pw_label->setBuddy(pulse_width_);
  auto* f_label = new QLabel(tr("&Frequency"), pulse_box);
  f_label->setBuddy(frequency_);
  pf->addRow(pw_label, pulse_width_);
  pf->addRow(f_label, frequency_);
  left->addWidget(pulse_box);
  left->addStretch(1);

  auto* right = new QVBoxLayout();
  auto* channels = new QGroupBox(tr("Maximum current per muscle"), this);
  auto* grid = new QGridLayout(channels);
  grid->addWidget(makeText("<b>" + tr("Muscle") + "</b>", channels), 0, 0);
  grid->addWidget(makeText("<b>" + tr("Maximum") + "</b>", channels), 0, 1);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const auto k = static_cast<size_t>(c);
    auto* label = new QLabel(channelName(c), channels);
    auto* spin = new QDoubleSpinBox(channels);
    spin->setRange(0.0, std::min(limits.max_current_mA[k], devices::kDeviceMaxCurrent_mA));
    spin->setDecimals(0);
    spin->setSuffix(" mA");
    spin->setValue(session::StimulationSettings{}.max_current_mA[k]);
    spin->setAccessibleName(tr("Maximum current, %1").arg(channelName(c)));
    label->setBuddy(spin);
    auto* ramp = new QPushButton(tr("Test ramp"), channels);
    ramp->setAccessibleName(tr("Test ramp, %1").arg(channelName(c)));
    ramp->setToolTip(
        tr("Raises this channel from 0 to its maximum over 3 s with the rider "
           "at rest, then stops. Space or Esc stops at once."));
    grid->addWidget(label, c + 1, 0);
    grid->addWidget(spin, c + 1, 1);
    grid->addWidget(ramp, c + 1, 2);
    current_[k] = spin;
    ramp_[k] = ramp;
    connect(ramp, &QPushButton::clicked, this, [this, c] { testRamp(c); });
  }
  limits_ = makeText(tr("<small>Safety limits: at most %1 mA per channel, %2 µs, %3-%4 Hz. "
                        "Set each maximum at the rider's comfortable level that gives a "
                        "clear contraction.</small>")
                         .arg(devices::kDeviceMaxCurrent_mA)
                         .arg(limits.max_pulse_width_us)
                         .arg(limits.min_frequency_Hz)
                         .arg(limits.max_frequency_Hz),
                     channels);
  grid->addWidget(limits_, session::kStimulationChannels + 1, 0, 1, 3);
  status_ = makeText({}, this);
  status_->setAccessibleName(tr("Rig status"));
  right->addWidget(channels);
  right->addWidget(status_);
  right->addStretch(1);
  layout->addLayout(left, 1);
  layout->addLayout(right, 1);
  applyControlSizes(this);

  discovery_timer_.setInterval(kDiscoveryPoll_ms);
  connect(&discovery_timer_, &QTimer::timeout, this, &RigPage::pollDiscovery);
  for (QRadioButton* b : backends_) {
    connect(b, &QRadioButton::toggled, this, [this](bool on) {
      if (on) backendChanged();
    });
  }
  connect(dds_browse_, &QPushButton::clicked, this, [this] {
    const QString file =
        QFileDialog::getOpenFileName(this, tr("DDS profile"), {}, tr("Fast DDS profiles (*.xml)"));
    if (!file.isEmpty()) dds_profile_->setText(file);
  });
  backendChanged();
  connect(cyclist_, &QComboBox::currentIndexChanged, this,
          [this] { seed_->setEnabled(cyclist_->currentData().toString() == "seed"); });
  connect(&state_, &WizardState::workFinished, this,
          [this](WorkKind kind, bool ok, bool cancelled, const QString& message) {
            if (kind != WorkKind::test_ramp) return;
            status_->setText(cancelled ? tr("Ramp stopped.") : message);
            (void)ok;
            enableChannels();
            emit completeChanged();
          });
}

RigChoice RigPage::choice() const {
  RigChoice c;
  for (QRadioButton* b : backends_) {
    if (b->isChecked()) c.backend = b->objectName().toStdString();
  }
  const QString cyclist = cyclist_->currentData().toString();
  c.cyclist = cyclist == "seed" ? std::to_string(seed_->value()) : cyclist.toStdString();
  for (size_t k = 0; k < current_.size(); ++k)
    c.stimulation.max_current_mA[k] = current_[k]->value();
  c.stimulation.pulse_width_us = pulse_width_->value();
  c.stimulation.frequency_Hz = frequency_->value();
  c.real_time = real_time_->isChecked();
  c.dds_domain = dds_domain_->value();
  c.dds_profile = dds_profile_->text().trimmed().toStdString();
  return c;
}

QRadioButton* RigPage::backendButton(const QString& id) const {
  for (QRadioButton* b : backends_) {
    if (b->objectName() == id) return b;
  }
  return nullptr;
}

bool RigPage::ddsChosen() const {
  const QRadioButton* dds = backendButton("dds");
  return dds && dds->isChecked();
}

void RigPage::backendChanged() {
  const bool dds = ddsChosen();
  cyclist_->setEnabled(!dds);
  seed_->setEnabled(!dds && cyclist_->currentData().toString() == "seed");
  real_time_->setEnabled(!dds);  // devices ride in real time
  virtual_settings_->setVisible(!dds);
  dds_box_->setVisible(dds);
  dds_ready_ = false;
  if (!dds) {
    dds_status_->clear();
    dds_missing_->clear();
  }
  if (isVisible()) pollDiscovery();
  emit completeChanged();
}

void RigPage::pollDiscovery() {
  if (!ddsChosen()) {
    state_.closeDdsRig();  // not on the bus for nothing
    if (dds_ready_) {
      dds_ready_ = false;
      emit completeChanged();
    }
    return;
  }
  QString error;
  const auto rig = state_.busy() ? std::dynamic_pointer_cast<DdsWizardRig>(state_.rig())
                                 : state_.ddsRig(choice(), &error);
  bool ready = false;
  if (!rig) {
    dds_status_->clear();
    dds_missing_->setText(error);
  } else {
    const DdsDiscoveryStatus status = rig->discoveryStatus();
    ready = status.ready();
    dds_status_->setText(status.text);
    dds_missing_->setText(ready ? tr("Both devices answer: you can go on.")
                                : "<b>" + status.missing + "</b>");
  }
  if (ready != dds_ready_) {
    dds_ready_ = ready;
    emit completeChanged();
  }
}

void RigPage::showEvent(QShowEvent* event) {
  WizardPage::showEvent(event);
  pollDiscovery();
  discovery_timer_.start();
}

void RigPage::hideEvent(QHideEvent* event) {
  discovery_timer_.stop();
  WizardPage::hideEvent(event);
}

void RigPage::enableChannels() {
  // only the run's muscles are stimulated: the others stay greyed out
  const auto settings = state_.settings();
  const int muscles = settings ? settings->options.muscles : 2;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const bool used = c % kMuscleGroupCount < muscles;
    current_[static_cast<size_t>(c)]->setEnabled(used);
    ramp_[static_cast<size_t>(c)]->setEnabled(used && !state_.busy());
  }
}

void RigPage::initializePage() {
  enableChannels();
  // the run's rig and stimulation (its settings hold what was chosen before)
  const RigChoice chosen = state_.runRigChoice();
  const int index = cyclist_->findData(QString::fromStdString(chosen.cyclist));
  if (index >= 0) {
    cyclist_->setCurrentIndex(index);
  } else {
    cyclist_->setCurrentIndex(cyclist_->findData("seed"));
    seed_->setValue(QString::fromStdString(chosen.cyclist).toInt());
  }
  for (size_t k = 0; k < current_.size(); ++k) {
    current_[k]->setValue(chosen.stimulation.max_current_mA[k]);
  }
  pulse_width_->setValue(chosen.stimulation.pulse_width_us);
  frequency_->setValue(chosen.stimulation.frequency_Hz);
  real_time_->setChecked(chosen.real_time);
  dds_domain_->setValue(chosen.dds_domain);
  dds_profile_->setText(QString::fromStdString(chosen.dds_profile));
  if (QRadioButton* b = backendButton(QString::fromStdString(chosen.backend));
      b && b->isEnabled()) {
    b->setChecked(true);
  }
  const project::NextStage n = state_.next();
  const bool fixed = (n.stage == project::StageId::session && n.session_ordinal > 1) ||
                     n.stage == project::StageId::finetuning ||
                     n.stage == project::StageId::evaluation || n.stage == project::StageId::done;
  status_->setText((fixed
                        ? tr("Session 1 has been ridden with these settings, so they stay for this "
                             "run. ")
                        : QString()) +
                   tr("A test ramp shows how a muscle responds before the sessions. The "
                      "EMERGENCY STOP button, Space and Esc stop it at once."));
  focusLater(cyclist_);
}

void RigPage::testRamp(int channel) {
  QString error;
  if (!state_.setRigChoice(choice(), &error)) {
    status_->setText(error);
    return;
  }
  const RigChoice c = choice();
  const double current = c.stimulation.max_current_mA[static_cast<size_t>(channel)];
  status_->setText(tr("Ramping %1 up to %2 mA...").arg(channelName(channel)).arg(current));
  for (QPushButton* b : ramp_) b->setEnabled(false);
  auto rig = state_.rig();
  const double pw = c.stimulation.pulse_width_us, hz = c.stimulation.frequency_Hz;
  state_.runOnWorker(WorkKind::test_ramp, [rig, channel, current, pw, hz](StageWorker& w) {
    w.runTestRamp(rig, channel, current, pw, hz, 3.0, 60.0);
  });
}

bool RigPage::isComplete() const { return !state_.busy() && (!ddsChosen() || dds_ready_); }

bool RigPage::validatePage() {
  QString error;
  if (!state_.setRigChoice(choice(), &error)) {
    status_->setText(error);
    return false;
  }
  return true;
}

}  // namespace fes::ui
