#include "wizard/measure_page.h"

#include <QFormLayout>
#include <QHBoxLayout>
#include <QRegularExpression>
#include <QScrollArea>
#include <QVBoxLayout>

namespace fes::ui {
namespace {

struct FieldText {
  const char* name;
  const char* label;
  const char* unit;
  double lo, hi;            // the allowed range, screen units (engine/setup/FORMAT.md)
  double spin_lo, spin_hi;  // what can be typed: wider, so the engine's message shows
  int decimals;
  const char* how;
};

// The allowed ranges are engine/setup/FORMAT.md's, in screen units.
const FieldText kFieldTexts[] = {
    {"crank_to_hip_horizontal_m", QT_TRANSLATE_NOOP("fes::ui::MeasurePage", "Hip behind the crank"),
     "cm", 15, 120, 0, 200, 1,
     QT_TRANSLATE_NOOP("fes::ui::MeasurePage",
                       "Seated, measure along the floor from below the crank axle back to below "
                       "the hip joint (the bony point at the side of the hip).")},
    {"crank_to_hip_vertical_m", QT_TRANSLATE_NOOP("fes::ui::MeasurePage", "Hip above the crank"),
     "cm", -50, 90, -100, 150, 1,
     QT_TRANSLATE_NOOP("fes::ui::MeasurePage",
                       "Height of the hip joint above the crank axle (negative when the hip is "
                       "lower than the axle, as on a low recumbent).")},
    {"crank_arm_m", QT_TRANSLATE_NOOP("fes::ui::MeasurePage", "Crank arm"), "cm", 8, 22, 1, 50, 1,
     QT_TRANSLATE_NOOP("fes::ui::MeasurePage",
                       "From the centre of the crank axle to the centre of the pedal axle. "
                       "Often printed on the crank (e.g. 170 = 17.0 cm).")},
    {"thigh_m", QT_TRANSLATE_NOOP("fes::ui::MeasurePage", "Thigh"), "cm", 30, 55, 10, 100, 1,
     QT_TRANSLATE_NOOP("fes::ui::MeasurePage",
                       "From the bony point at the side of the hip (greater trochanter) to the "
                       "outer side of the knee joint (lateral epicondyle).")},
    {"shank_m", QT_TRANSLATE_NOOP("fes::ui::MeasurePage", "Shank (lower leg)"), "cm", 30, 55, 10,
     100, 1,
     QT_TRANSLATE_NOOP("fes::ui::MeasurePage",
                       "From the outer side of the knee joint to the outer ankle bone (lateral "
                       "malleolus).")},
    {"seat_angle_deg", QT_TRANSLATE_NOOP("fes::ui::MeasurePage", "Seat recline"), "°", -10, 75, -45,
     90, 0,
     QT_TRANSLATE_NOOP("fes::ui::MeasurePage",
                       "How far the backrest leans back from upright: 0° is sitting upright, a "
                       "recumbent trike is typically 30-50°.")},
    {"body_mass_kg", QT_TRANSLATE_NOOP("fes::ui::MeasurePage", "Body mass"), "kg", 30, 200, 10, 300,
     1, QT_TRANSLATE_NOOP("fes::ui::MeasurePage", "The rider's weight, without the wheelchair.")},
};

}  // namespace

MeasurePage::MeasurePage(WizardState& state, QWidget* parent) : WizardPage(state, parent) {
  setTitle(tr("Measure the rider and the trike"));
  setSubTitle(
      tr("Use a tape measure with the rider seated as they will ride. The drawing "
         "follows your numbers; the model is built from them."));
  fields_ = {{"crank_to_hip_horizontal_m", &Setup::crank_to_hip_horizontal_m, 100.0},
             {"crank_to_hip_vertical_m", &Setup::crank_to_hip_vertical_m, 100.0},
             {"crank_arm_m", &Setup::crank_arm_m, 100.0},
             {"thigh_m", &Setup::thigh_m, 100.0},
             {"shank_m", &Setup::shank_m, 100.0},
             {"seat_angle_deg", &Setup::seat_angle_deg, 1.0},
             {"body_mass_kg", &Setup::body_mass_kg, 1.0}};
  auto* outer = new QHBoxLayout(this);
  auto* form_host = new QWidget(this);
  auto* form = new QFormLayout(form_host);
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  for (const FieldText& t : kFieldTexts) {
    auto* spin = new QDoubleSpinBox(form_host);
    spin->setObjectName(t.name);
    spin->setDecimals(t.decimals);
    spin->setRange(t.spin_lo, t.spin_hi);
    spin->setSingleStep(t.decimals > 0 ? 0.5 : 1.0);
    spin->setSuffix(QString(" ") + t.unit);
    spin->setKeyboardTracking(true);
    spin->setAccessibleName(tr(t.label));
    const QString range = tr("Plausible: %1 to %2 %3").arg(t.lo).arg(t.hi).arg(t.unit);
    spin->setAccessibleDescription(tr(t.how) + " " + range);
    spin->setToolTip(tr(t.how));
    auto* label = new QLabel(tr(t.label), form_host);
    label->setBuddy(spin);
    auto* help = makeText("<small>" + tr(t.how) + " " + range + "</small>", form_host);
    auto* cell = new QWidget(form_host);
    auto* cell_layout = new QVBoxLayout(cell);
    cell_layout->setContentsMargins(0, 0, 0, 4);
    cell_layout->addWidget(spin);
    cell_layout->addWidget(help);
    form->addRow(label, cell);
    spins_.push_back(spin);
    connect(spin, &QDoubleSpinBox::valueChanged, this, &MeasurePage::revalidate);
  }
  auto* scroll = new QScrollArea(this);
  scroll->setWidget(form_host);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  scroll->setFocusPolicy(Qt::NoFocus);
  auto* right = new QVBoxLayout();
  rig_ = new RigView(this);
  rig_->setAccessibleName(tr("Drawing of the rider on the trike, to scale"));
  message_ = makeText({}, this);
  message_->setAccessibleName(tr("Measurement check"));
  message_->setMinimumHeight(80);
  message_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  right->addWidget(rig_, 1);
  right->addWidget(message_);
  outer->addWidget(scroll, 3);
  outer->addLayout(right, 2);
  applyControlSizes(this);
  const Setup defaults;
  for (size_t k = 0; k < fields_.size(); ++k) {
    spins_[k]->setValue(defaults.*(fields_[k].member) * fields_[k].to_screen);
  }
}

QDoubleSpinBox* MeasurePage::field(const QString& name) const {
  for (QDoubleSpinBox* s : spins_) {
    if (s->objectName() == name) return s;
  }
  return nullptr;
}

Setup MeasurePage::setup() const {
  Setup s;
  for (size_t k = 0; k < fields_.size(); ++k) {
    s.*(fields_[k].member) = spins_[k]->value() / fields_[k].to_screen;
  }
  const QString name = state_.riderName().trimmed();
  s.name = name.isEmpty() ? std::string("rider") : name.toStdString();
  s.description = "measured in the FES Cycle wizard";
  return s;
}

void MeasurePage::initializePage() {
  // a project that already has a setup (a new run for the same rider) starts from it
  if (const auto stored = state_.setup()) {
    for (size_t k = 0; k < fields_.size(); ++k) {
      spins_[k]->setValue((*stored).*(fields_[k].member) * fields_[k].to_screen);
    }
  }
  revalidate();
  focusLater(spins_.front());
}

void MeasurePage::revalidate() {
  const Setup s = setup();
  problem_ = QString::fromStdString(validateSetup(s, "measurements"));
  rig_->setSetup(s);
  if (problem_.isEmpty()) {
    rig_->setFailure(std::nullopt);
    message_->setText("<b>" +
                      tr("These measurements work: both feet reach the pedals all the "
                         "way round.") +
                      "</b>");
  } else {
    // the engine names the failing crank angle ("at crank angle 150° (left leg): ...;
    // move the seat closer"): mark it on the drawing with the remedy after the last ';'
    static const QRegularExpression angle_re(QStringLiteral("at crank angle (\\d+)°"));
    const auto match = angle_re.match(problem_);
    const qsizetype semicolon = problem_.lastIndexOf(';');
    const QString remedy = semicolon >= 0 ? problem_.mid(semicolon + 1).trimmed() : QString();
    if (match.hasMatch()) {
      rig_->setFailure(match.captured(1).toDouble(), remedy);
    } else {
      rig_->setFailure(std::nullopt);
    }
    QString text =
        "<b>" + tr("Please check the measurements:") + "</b><br>" + problem_.toHtmlEscaped();
    if (match.hasMatch() && !remedy.isEmpty()) {
      text += "<br>" + tr("What to do: %1 (the red mark on the drawing shows where).")
                           .arg(remedy.toHtmlEscaped());
    }
    message_->setText(text);
  }
  emit completeChanged();
}

bool MeasurePage::isComplete() const { return problem_.isEmpty(); }

bool MeasurePage::validatePage() {
  if (!problem_.isEmpty()) return false;
  if (state_.next().stage != project::StageId::measure) return true;  // already stored
  project::RunSettings settings;
  // the defaults until the Train page: 2 muscles, the endurance purpose (the paper's beta)
  settings.options = wizardPipelineOptions(state_.options(), 2, betaFor(Purpose::endurance));
  settings.rig_spec = "typical";
  settings.label = "wizard";
  QString error;
  if (!state_.startRun(setup(), settings, &error)) {
    message_->setText(error.toHtmlEscaped());
    return false;
  }
  return true;
}

}  // namespace fes::ui
