#pragma once
// The therapist's workspace (a main window, not a wizard): the riders' projects on the
// left (name, last session, stage, approved pattern yes/no); for the open project its
// patterns on dials (compare up to three), an adjust panel (edit, save as a new pattern,
// ride it on the model), sign-off (approve / revoke) and the session history; exports.
// The open project is read through the workspace's own connection and re-read whenever
// its database or WAL file changes (another FES Cycle process may be writing it: WAL
// readers never block that writer); writes (an edit, an approval, a note) are one short
// transaction each.
#include <QMainWindow>
#include <QThread>
#include <QTimer>
#include <memory>
#include <optional>

#include "approval/stimulation_settings.h"
#include "therapist/project_snapshot.h"

class QFileSystemWatcher;
class QLabel;
class QLineEdit;
class QTableWidget;
class QTabWidget;

namespace fes::ui {

class AdjustPanel;
class HistoryPanel;
class PatternsPanel;

class TherapistWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit TherapistWindow(QWidget* parent = nullptr);
  ~TherapistWindow() override;

  // Lists these project files in the rider list (unreadable ones are named in the status).
  void addProjects(const QStringList& paths);
  // Opens one (read-write); false with the reason in the status bar and `error`.
  bool openProject(const QString& path, QString* error = nullptr);
  // Re-reads the open project now (the watcher and the timer call this too).
  void refresh();

  // Operations the menus and buttons call, for tests too.
  bool adjustPattern(store::RowId pattern_id);
  std::optional<store::RowId> saveEdit(QString* error = nullptr);  // the new pattern's id
  // Rides the adjusted pattern on the run's model for `seconds` (off the GUI thread);
  // rideFinished is emitted with its mean cadence.
  void rideEditedOnModel(double seconds = 30.0);
  // The same on the run's virtual cyclist (a fresh one, with the edit's stimulation
  // settings); refused for a run on a real rig.
  void rideEditedOnRider(double seconds = 30.0);
  std::optional<store::RowId> approve(store::RowId pattern_id, const QString& therapist,
                                      const QString& note, QString* error = nullptr);
  bool revoke(const QString& therapist, const QString& note, QString* error = nullptr);
  bool addSessionNote(store::RowId session_id, const QString& text);
  void setTherapistName(const QString& name);
  [[nodiscard]] QString therapistName() const;

  [[nodiscard]] const std::optional<ProjectSnapshot>& snapshot() const { return snapshot_; }
  [[nodiscard]] int refreshCount() const { return refreshes_; }
  [[nodiscard]] QString lastError() const { return last_error_; }
  [[nodiscard]] PatternsPanel* patternsPanel() const { return patterns_; }
  [[nodiscard]] AdjustPanel* adjustPanel() const { return adjust_; }
  [[nodiscard]] HistoryPanel* historyPanel() const { return history_; }
  [[nodiscard]] QTabWidget* tabs() const { return tabs_; }
  [[nodiscard]] QTableWidget* riderList() const { return riders_; }
  [[nodiscard]] bool hasUnsavedChanges() const;
  // closeEvent asks about unsaved changes; tests answer here instead of a dialog:
  // Save, Discard or Cancel (a QMessageBox::StandardButton); 0 = ask
  void setCloseAnswerForTests(int answer) { close_answer_ = answer; }

 signals:
  void refreshed();
  void rideFinished(double mean_rpm);

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildMenus();
  void rideEdited(bool on_rider, double seconds);
  void updateRiders();
  void updateTitle();
  void showError(const QString& message);
  void approveDialog(store::RowId pattern_id);
  void revokeDialog();
  void exportJson();
  void exportDialsDialog();
  void exportCsv();
  void exportPdf();
  void checkFiles();
  [[nodiscard]] approval::StimulationSettingsEdit runStimulation() const;
  [[nodiscard]] const approval::PatternEntry* entry(store::RowId id) const;
  [[nodiscard]] QString comparisonText() const;

  QStringList project_paths_;
  std::unique_ptr<project::RiderProject> project_;
  std::optional<ProjectSnapshot> snapshot_;
  approval::StimulationBounds bounds_;
  QString stamp_;  // size and time of the db and WAL files when last read
  int refreshes_ = 0;
  QString last_error_;
  int close_answer_ = 0;
  QThread* ride_thread_ = nullptr;

  QTableWidget* riders_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  PatternsPanel* patterns_ = nullptr;
  AdjustPanel* adjust_ = nullptr;
  HistoryPanel* history_ = nullptr;
  QLabel* approval_banner_ = nullptr;
  QLineEdit* therapist_ = nullptr;
  QFileSystemWatcher* watcher_ = nullptr;
  QTimer poll_;
};

}  // namespace fes::ui
