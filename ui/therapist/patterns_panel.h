#pragma once
// Every pattern of the rider (model-based, session variants, fine-tuned, EMG-based,
// therapist-edited) with origin, date, parent, approval and the 30-s cadence where one
// exists; up to three selected ones on dials side by side with the ON/OFF shift per
// muscle of the second and third against the first.
#include <QWidget>
#include <vector>

#include "therapist/project_snapshot.h"

class QLabel;
class QPushButton;
class QTableWidget;

namespace fes::ui {

class PatternDialWidget;

class PatternsPanel : public QWidget {
  Q_OBJECT
 public:
  explicit PatternsPanel(QWidget* parent = nullptr);
  // Shows the snapshot's patterns, keeping the selection where the ids still exist.
  void setSnapshot(const ProjectSnapshot& snapshot);
  // Selects these pattern ids (at most three are compared), in this order.
  void selectPatterns(const std::vector<store::RowId>& ids);
  [[nodiscard]] std::vector<store::RowId> selectedPatterns() const;
  [[nodiscard]] QString differenceText() const;
  [[nodiscard]] PatternDialWidget* dial() const { return dial_; }
  [[nodiscard]] QTableWidget* table() const { return table_; }

 signals:
  void adjustRequested(store::RowId pattern_id);
  void approveRequested(store::RowId pattern_id);

 private:
  void selectionChanged();
  const approval::PatternEntry* entry(store::RowId id) const;

  std::vector<approval::PatternEntry> patterns_;
  std::vector<store::RowId> order_;  // selected ids in the order they were picked
  QTableWidget* table_ = nullptr;
  PatternDialWidget* dial_ = nullptr;
  QLabel* difference_ = nullptr;
  QPushButton* adjust_ = nullptr;
  QPushButton* approve_ = nullptr;
  bool updating_ = false;
};

// "38.2 RPM (30 s on the rider)" or "—"
QString cadenceText(const approval::PatternEntry& entry);

}  // namespace fes::ui
