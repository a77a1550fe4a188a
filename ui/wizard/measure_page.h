#pragma once
// 2. Measure: every Setup field with how to measure it, on screen in cm / deg / kg (SI
// inside), its plausible range, and instant validation with the engine's own message
// (validateSetup). A RigView to scale follows the values; where the reach check fails it
// marks the crank angle and says what to change. Next is disabled while invalid.
#include <QDoubleSpinBox>
#include <QLabel>
#include <array>

#include "widgets/rig_view.h"
#include "wizard/wizard_page.h"

namespace fes::ui {

class MeasurePage final : public WizardPage {
  Q_OBJECT
 public:
  explicit MeasurePage(WizardState& state, QWidget* parent = nullptr);
  void initializePage() override;
  bool isComplete() const override;
  bool validatePage() override;

  // The setup as entered (SI units).
  [[nodiscard]] Setup setup() const;
  // The engine's message for the entered setup; empty when valid.
  [[nodiscard]] QString problem() const { return problem_; }
  // for tests: the field's spin box, by Setup field name ("crank_arm_m", ...)
  QDoubleSpinBox* field(const QString& name) const;
  QLabel* messageLabel() const { return message_; }
  RigView* rigView() const { return rig_; }

 private:
  struct Field {
    const char* name;
    double Setup::*member;
    double to_screen;  // screen unit per SI unit
  };
  void revalidate();

  std::vector<Field> fields_;
  std::vector<QDoubleSpinBox*> spins_;
  QLabel* message_ = nullptr;
  RigView* rig_ = nullptr;
  QString problem_;
};

}  // namespace fes::ui
