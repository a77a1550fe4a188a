#pragma once
// The rider's sessions over time: per session its date, kind, pattern, mean cadence,
// revolutions, pedal distance, stimulation dose (charge) and notes (definitions:
// engine/approval/session_history.h); the cadence trace of any selected session; and
// notes per session (electrode placement, skin, comfort).
#include <QWidget>

#include "therapist/project_snapshot.h"

class QComboBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QTableWidget;

namespace fes::ui {

class CadenceChart;

class HistoryPanel : public QWidget {
  Q_OBJECT
 public:
  explicit HistoryPanel(QWidget* parent = nullptr);
  void setSnapshot(const ProjectSnapshot& snapshot, const store::Store* db);
  void selectSession(store::RowId session_id);
  [[nodiscard]] QTableWidget* table() const { return table_; }
  [[nodiscard]] CadenceChart* chart() const { return chart_; }

 signals:
  // "electrode placement: ..." about this session
  void noteRequested(store::RowId session_id, const QString& text);

 private:
  void showSelected();
  std::vector<approval::SessionHistoryRow> rows_;
  const store::Store* db_ = nullptr;
  QTableWidget* table_ = nullptr;
  CadenceChart* chart_ = nullptr;
  QLabel* summary_ = nullptr;
  QComboBox* topic_ = nullptr;
  QLineEdit* note_ = nullptr;
  QPushButton* add_ = nullptr;
  store::RowId shown_ = 0;
};

}  // namespace fes::ui
