#pragma once
// 8. Compare and export: the model-based and fine-tuned patterns on dials side by side,
// their evaluations (30-s rides, evaluationStage on the worker, emergency stop armed) on
// one cadence chart, and exports: the chosen pattern (JSON, the engine's toJson), the dials
// (SVG from the engine's plot::patternDialSvg, PNG from the widget) and a PDF report.
// Before the rides the user chooses whether the start check follows the evaluations (the
// run's start_check_angles, stored through WizardState::updateSettings).
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <optional>

#include "widgets/cadence_chart.h"
#include "widgets/pattern_dial_widget.h"
#include "wizard/wizard_page.h"

namespace fes::ui {

class ComparePage final : public WizardPage {
  Q_OBJECT
 public:
  explicit ComparePage(WizardState& state, QWidget* parent = nullptr);
  void initializePage() override;
  bool isComplete() const override;

  QPushButton* evaluateButton() const { return evaluate_; }
  // Ticked: the evaluation stage also rides the start check (the run's
  // start_check_angles > 0); unticked: start_check_angles = 0. Enabled while the
  // evaluation is next and nothing runs.
  QCheckBox* startCheckBox() const { return start_check_; }
  QLabel* summary() const { return summary_; }
  QLineEdit* folderEdit() const { return folder_; }
  QComboBox* patternChoice() const { return choice_; }
  // Writes every export into the folder; returns the files written (empty on error).
  QStringList exportAll();
  CadenceChart* chart() const { return chart_; }
  PatternDialWidget* dial() const { return dial_; }

 private:
  void evaluate();
  void showResult();
  // Writes the box's choice into the run's settings; false (the error shown, the box
  // back to the stored choice) when the project refuses it.
  bool storeStartCheckChoice();
  bool ensureFolder(QString* dir);
  QString exportPattern();
  QString exportSvg();
  QString exportPng();
  QString exportPdf();
  void reportWritten(const QStringList& files);

  PatternDialWidget* dial_ = nullptr;
  CadenceChart* chart_ = nullptr;
  QCheckBox* start_check_ = nullptr;
  QPushButton* evaluate_ = nullptr;
  QLabel* summary_ = nullptr;
  QComboBox* choice_ = nullptr;
  QLineEdit* folder_ = nullptr;
  QPushButton* json_ = nullptr;
  QPushButton* svg_ = nullptr;
  QPushButton* png_ = nullptr;
  QPushButton* pdf_ = nullptr;
  QLabel* written_ = nullptr;
  // the angles ticking the box restores: the run's count while it was above 0, else the
  // default; and the run it belongs to
  int check_angles_ = 0;
  std::optional<store::RowId> check_angles_run_;
  int trace_ = -1;
  int riding_ = 0;
  double last_t_ = 0.0;
};

}  // namespace fes::ui
