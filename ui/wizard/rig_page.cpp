#include "wizard/rig_page.h"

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
  rl->addLayout(cyclist_row);
  real_time_ = new QCheckBox(tr("Sessions in &real time (untick for a fast rehearsal)"), rig_box);
  real_time_->setChecked(!state_.options().test_budget);
  real_time_->setAccessibleName(tr("Sessions in real time"));
  rl->addWidget(real_time_);
  rl->addWidget(makeText("<small>" +
                             tr("The virtual cyclist is a simulated person whose muscles "
                                "differ from your model, so you can rehearse every step "
                                "safely.") +
                             "</small>",
                         rig_box));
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
  return c;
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

bool RigPage::isComplete() const { return !state_.busy(); }

bool RigPage::validatePage() {
  QString error;
  if (!state_.setRigChoice(choice(), &error)) {
    status_->setText(error);
    return false;
  }
  return true;
}

}  // namespace fes::ui
