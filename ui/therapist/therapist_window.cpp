#include "therapist/therapist_window.h"

#include <QAction>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QFileSystemWatcher>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QToolBar>
#include <QVBoxLayout>
#include <algorithm>
#include <functional>

#include "approval/checksum.h"
#include "model/cycling_model.h"
#include "pipeline/pipeline.h"
#include "project/stages.h"
#include "safety/safety_limits.h"
#include "safety/stimulation_bounds.h"
#include "sim/simulate.h"
#include "therapist/adjust_panel.h"
#include "therapist/approve_dialog.h"
#include "therapist/history_panel.h"
#include "therapist/patterns_panel.h"
#include "therapist/therapist_export.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::ui {

namespace {

QString fileStamp(const QString& path) {
  QString stamp;
  for (const QString& p : {path, path + QStringLiteral("-wal")}) {
    const QFileInfo info(p);
    stamp += QStringLiteral("%1:%2:%3;")
                 .arg(info.exists())
                 .arg(info.size())
                 .arg(info.lastModified().toMSecsSinceEpoch());
  }
  return stamp;
}

QString stageText(const project::NextStage& next) {
  if (next.stage == project::StageId::done) return QObject::tr("done");
  if (next.stage == project::StageId::session) {
    return QObject::tr("session %1").arg(next.session_ordinal);
  }
  return QString::fromUtf8(project::toString(next.stage));
}

}  // namespace

TherapistWindow::TherapistWindow(QWidget* parent) : QMainWindow(parent) {
  setObjectName(QStringLiteral("TherapistWindow"));
  bounds_ = devices::stimulationBounds(devices::SafetyLimits{});
  resize(1280, 860);
  setMinimumSize(1024, 640);

  auto* central = new QWidget(this);
  auto* layout = new QVBoxLayout(central);
  approval_banner_ = new QLabel(central);
  approval_banner_->setWordWrap(true);
  approval_banner_->setAccessibleName(tr("Approved pattern"));
  approval_banner_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(approval_banner_);
  tabs_ = new QTabWidget(central);
  patterns_ = new PatternsPanel(tabs_);
  adjust_ = new AdjustPanel(tabs_);
  history_ = new HistoryPanel(tabs_);
  adjust_->setBounds(bounds_);
  tabs_->addTab(patterns_, tr("&Patterns"));
  tabs_->addTab(adjust_, tr("&Adjust"));
  tabs_->addTab(history_, tr("&History"));
  layout->addWidget(tabs_, 1);
  setCentralWidget(central);

  auto* dock = new QDockWidget(tr("Riders"), this);
  dock->setObjectName(QStringLiteral("riders"));
  dock->setFeatures(QDockWidget::DockWidgetMovable);
  riders_ = new QTableWidget(0, 4, dock);
  riders_->setHorizontalHeaderLabels(
      {tr("Rider"), tr("Last session"), tr("Stage"), tr("Approved")});
  riders_->setSelectionBehavior(QAbstractItemView::SelectRows);
  riders_->setSelectionMode(QAbstractItemView::SingleSelection);
  riders_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  riders_->verticalHeader()->setVisible(false);
  riders_->verticalHeader()->setDefaultSectionSize(44);
  riders_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  riders_->setAccessibleName(tr("Riders; Enter opens the project"));
  riders_->setMinimumWidth(320);
  dock->setWidget(riders_);
  addDockWidget(Qt::LeftDockWidgetArea, dock);
  connect(riders_, &QTableWidget::itemActivated, this, [this](QTableWidgetItem* item) {
    openProject(riders_->item(item->row(), 0)->data(Qt::UserRole).toString());
  });

  buildMenus();
  watcher_ = new QFileSystemWatcher(this);
  connect(watcher_, &QFileSystemWatcher::fileChanged, this, &TherapistWindow::checkFiles);
  poll_.setInterval(1000);  // the WAL file may appear later; a watcher misses that
  connect(&poll_, &QTimer::timeout, this, &TherapistWindow::checkFiles);
  poll_.start();

  connect(patterns_, &PatternsPanel::adjustRequested, this, [this](store::RowId id) {
    if (adjustPattern(id)) tabs_->setCurrentWidget(adjust_);
  });
  connect(patterns_, &PatternsPanel::approveRequested, this, &TherapistWindow::approveDialog);
  connect(adjust_, &AdjustPanel::saveRequested, this, [this] {
    QString error;
    if (!saveEdit(&error)) showError(error);
  });
  connect(adjust_, &AdjustPanel::rideRequested, this, [this] { rideEditedOnModel(); });
  connect(adjust_, &AdjustPanel::riderRideRequested, this, [this] { rideEditedOnRider(); });
  connect(adjust_, &AdjustPanel::modifiedChanged, this, [this] { updateTitle(); });
  connect(history_, &HistoryPanel::noteRequested, this, &TherapistWindow::addSessionNote);
  updateTitle();
  statusBar()->showMessage(tr("Open a rider's project (File ▸ Open project…)."));
}

TherapistWindow::~TherapistWindow() {
  if (ride_thread_ != nullptr) {
    ride_thread_->wait();
    delete ride_thread_;
  }
}

void TherapistWindow::buildMenus() {
  auto* toolbar = addToolBar(tr("Therapist"));
  toolbar->setObjectName(QStringLiteral("therapist"));
  toolbar->setMovable(false);
  toolbar->addWidget(new QLabel(tr(" Therapist: "), toolbar));
  therapist_ = new QLineEdit(toolbar);
  therapist_->setAccessibleName(tr("Therapist's name"));
  therapist_->setPlaceholderText(tr("your name (stored with edits and approvals)"));
  therapist_->setMinimumWidth(260);
  therapist_->setMaximumWidth(420);
  therapist_->setMinimumHeight(44);
  toolbar->addWidget(therapist_);

  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open project…"), this, [this] {
    const QString path =
        QFileDialog::getOpenFileName(this, tr("Open a rider's project"), QString(),
                                     tr("FES Cycle projects (*.fescycle *.db);;All files (*)"));
    if (!path.isEmpty()) {
      addProjects({path});
      openProject(path);
    }
  });
  open->setShortcut(QKeySequence::Open);
  QAction* reload = file->addAction(tr("&Refresh"), this, &TherapistWindow::refresh);
  reload->setShortcut(QKeySequence::Refresh);
  QMenu* exports = file->addMenu(tr("&Export"));
  exports->addAction(tr("Approved pattern (&JSON)…"), this, &TherapistWindow::exportJson);
  exports->addAction(tr("Selected &dials (SVG or PNG)…"), this,
                     &TherapistWindow::exportDialsDialog);
  exports->addAction(tr("&Report for the clinic record (PDF)…"), this, &TherapistWindow::exportPdf);
  exports->addAction(tr("Session &history (CSV)…"), this, &TherapistWindow::exportCsv);
  file->addSeparator();
  QAction* close_action = file->addAction(tr("&Close"), this, &QWidget::close);
  close_action->setShortcut(QKeySequence::Close);

  QMenu* pattern = menuBar()->addMenu(tr("&Pattern"));
  pattern->addAction(tr("&Adjust the selected pattern"), this, [this] {
    const auto ids = patterns_->selectedPatterns();
    if (!ids.empty() && adjustPattern(ids.front())) tabs_->setCurrentWidget(adjust_);
  });
  pattern->addAction(tr("Appro&ve the selected pattern…"), this, [this] {
    const auto ids = patterns_->selectedPatterns();
    if (!ids.empty()) approveDialog(ids.front());
  });
  pattern->addAction(tr("&Revoke the approval…"), this, &TherapistWindow::revokeDialog);
}

void TherapistWindow::setTherapistName(const QString& name) { therapist_->setText(name); }
QString TherapistWindow::therapistName() const { return therapist_->text().trimmed(); }

void TherapistWindow::showError(const QString& message) {
  last_error_ = message;
  statusBar()->showMessage(message);
  // a dialog on a display; offscreen (tests) the status bar and lastError() tell it
  if (isVisible() && QGuiApplication::platformName() != QStringLiteral("offscreen")) {
    QMessageBox::warning(this, tr("FES Cycle"), message);
  }
}

void TherapistWindow::addProjects(const QStringList& paths) {
  for (const QString& p : paths) {
    const QString absolute = QFileInfo(p).absoluteFilePath();
    if (!project_paths_.contains(absolute)) project_paths_ << absolute;
  }
  updateRiders();
}

void TherapistWindow::updateRiders() {
  riders_->setRowCount(static_cast<int>(project_paths_.size()));
  for (int row = 0; row < project_paths_.size(); ++row) {
    const QString path = project_paths_.at(row);
    QString name = QFileInfo(path).fileName(), last = QStringLiteral("—"), stage, approved;
    if (project_ && QString::fromStdString(project_->path()) == path && snapshot_) {
      name = QString::fromStdString(snapshot_->summary.rider_name);
      if (!snapshot_->last_session_at.empty()) last = shortTime(snapshot_->last_session_at);
      stage = stageText(snapshot_->summary.next);
      approved = snapshot_->approved ? tr("yes") : tr("no");
    } else if (auto p = project::RiderProject::open(path.toStdString())) {
      auto summary = p->summary();
      if (summary) {
        name = QString::fromStdString(summary->rider_name);
        stage = stageText(summary->next);
      }
      auto history = approval::sessionHistory(p->store());
      if (history && !history->empty()) last = shortTime(history->back().created_at);
      auto active = p->store().activeApproval();
      approved = active && active.value() ? tr("yes") : tr("no");
    } else {
      stage = tr("cannot open");
    }
    const QStringList cells{name, last, stage, approved};
    for (int c = 0; c < cells.size(); ++c) {
      auto* item = new QTableWidgetItem(cells.at(c));
      item->setData(Qt::UserRole, path);
      item->setToolTip(path);
      riders_->setItem(row, c, item);
    }
  }
  // every column visible without scrolling (within reason)
  riders_->resizeColumnsToContents();
  const int wanted = riders_->horizontalHeader()->length() + 2 * riders_->frameWidth() + 4;
  riders_->setMinimumWidth(std::clamp(wanted, 300, 480));
}

bool TherapistWindow::openProject(const QString& path, QString* error) {
  if (hasUnsavedChanges()) {
    const auto answer = QMessageBox::question(this, tr("Unsaved edit"),
                                              tr("The adjusted pattern is not saved. Discard it?"),
                                              QMessageBox::Discard | QMessageBox::Cancel);
    if (answer != QMessageBox::Discard) return false;
  }
  auto opened = project::RiderProject::open(path.toStdString());
  if (!opened) {
    const QString message = QString::fromStdString(opened.error());
    if (error != nullptr) *error = message;
    showError(message);
    return false;
  }
  if (!watcher_->files().isEmpty()) watcher_->removePaths(watcher_->files());
  project_ = std::make_unique<project::RiderProject>(std::move(opened).value());
  addProjects({path});
  watcher_->addPath(path);
  if (QFileInfo::exists(path + QStringLiteral("-wal")))
    watcher_->addPath(path + QStringLiteral("-wal"));
  snapshot_.reset();
  stamp_.clear();
  refresh();
  if (snapshot_ && !snapshot_->approvals.empty() && therapistName().isEmpty()) {
    setTherapistName(QString::fromStdString(snapshot_->approvals.back().record.therapist));
  }
  // compare the newest model-based, fine-tuned and therapist's patterns to begin with
  if (snapshot_) {
    std::vector<store::RowId> pick;
    for (const char* origin : {"model_based", "fine_tuned", "therapist", "emg"}) {
      for (auto it = snapshot_->patterns.rbegin(); it != snapshot_->patterns.rend(); ++it) {
        if (it->origin == origin) {
          pick.push_back(it->stored.id);
          break;
        }
      }
      if (pick.size() == 3) break;
    }
    patterns_->selectPatterns(pick);
  }
  return snapshot_.has_value();
}

void TherapistWindow::checkFiles() {
  if (!project_) return;
  const QString path = QString::fromStdString(project_->path());
  if (watcher_->files().size() < 2 && QFileInfo::exists(path + QStringLiteral("-wal"))) {
    watcher_->addPath(path + QStringLiteral("-wal"));
  }
  if (fileStamp(path) != stamp_) refresh();
}

void TherapistWindow::refresh() {
  if (!project_) return;
  stamp_ = fileStamp(QString::fromStdString(project_->path()));
  auto read = readSnapshot(*project_);
  if (!read) {
    showError(QString::fromStdString(read.error()));
    return;
  }
  snapshot_ = std::move(read).value();
  ++refreshes_;
  patterns_->setSnapshot(*snapshot_);
  history_->setSnapshot(*snapshot_, &project_->store());
  if (snapshot_->approved) {
    const auto& a = *snapshot_->approved;
    approval_banner_->setText(
        tr("<b>Approved pattern:</b> #%1 “%2” by %3 on %4 UTC%5")
            .arg(a.pattern.id)
            .arg(QString::fromStdString(a.pattern.record.pattern.name).toHtmlEscaped(),
                 QString::fromStdString(a.approval.record.therapist).toHtmlEscaped(),
                 shortTime(a.approval.record.approved_at),
                 a.checksum_ok ? QString()
                               : tr(" — <b>its stored content no longer matches the approval; "
                                    "it is not used</b>")));
  } else {
    approval_banner_->setText(
        tr("<b>No pattern approved</b> — later sessions use the "
           "model-based pattern."));
  }
  adjust_->setComparison(comparisonText());
  updateRiders();
  updateTitle();
  statusBar()->showMessage(tr("%1: %2 patterns, %3 sessions (read %4)")
                               .arg(QString::fromStdString(project_->path()))
                               .arg(snapshot_->patterns.size())
                               .arg(snapshot_->history.size())
                               .arg(QTime::currentTime().toString(QStringLiteral("HH:mm:ss"))));
  emit refreshed();
}

const approval::PatternEntry* TherapistWindow::entry(store::RowId id) const {
  if (!snapshot_) return nullptr;
  for (const auto& e : snapshot_->patterns) {
    if (e.stored.id == id) return &e;
  }
  return nullptr;
}

QString TherapistWindow::comparisonText() const {
  if (!snapshot_) return {};
  QStringList parts;
  for (const auto& e : snapshot_->patterns) {
    if (!e.rider_evaluation && !e.model_evaluation) continue;
    QString text = patternLabel(e) + QStringLiteral(": ");
    if (e.rider_evaluation) {
      text += tr("%1 RPM on the rider").arg(e.rider_evaluation->record.mean_rpm, 0, 'f', 1);
    }
    if (e.model_evaluation) {
      text += (e.rider_evaluation ? QStringLiteral(", ") : QString()) +
              tr("%1 RPM on the model").arg(e.model_evaluation->record.mean_rpm, 0, 'f', 1);
    }
    parts << text;
  }
  return parts.isEmpty()
             ? QString()
             : tr("Cadence beside the others — %1").arg(parts.join(QStringLiteral("; ")));
}

approval::StimulationSettingsEdit TherapistWindow::runStimulation() const {
  if (project_ && snapshot_ && snapshot_->current_run) {
    if (auto settings = project_->runSettings(*snapshot_->current_run)) {
      return approval::settingsFrom(settings->options.stimulation);
    }
  }
  return {};
}

bool TherapistWindow::adjustPattern(store::RowId pattern_id) {
  const approval::PatternEntry* e = entry(pattern_id);
  if (e == nullptr) return false;
  if (hasUnsavedChanges()) {
    const auto answer = QMessageBox::question(this, tr("Unsaved edit"),
                                              tr("The adjusted pattern is not saved. Discard it?"),
                                              QMessageBox::Discard | QMessageBox::Cancel);
    if (answer != QMessageBox::Discard) return false;
  }
  adjust_->setParentPattern(*e, runStimulation());
  return true;
}

std::optional<store::RowId> TherapistWindow::saveEdit(QString* error) {
  auto fail = [&](const QString& message) -> std::optional<store::RowId> {
    if (error != nullptr) *error = message;
    last_error_ = message;
    return std::nullopt;
  };
  if (!project_ || !adjust_->hasParent()) return fail(tr("no pattern is being adjusted"));
  if (therapistName().isEmpty()) return fail(tr("enter your name (toolbar) before saving"));
  approval::TherapistEdit edit;
  edit.pattern = adjust_->pattern();
  edit.pattern.name = adjust_->patternName().toStdString();
  if (edit.pattern.name.empty()) edit.pattern.name = "therapist edit";
  edit.parent_id = adjust_->parentId();
  edit.therapist = therapistName().toStdString();
  edit.stimulation = adjust_->stimulation();
  auto id = approval::saveTherapistEdit(project_->store(), edit, bounds_);
  if (!id) return fail(QString::fromStdString(id.error()));
  adjust_->markSaved();
  refresh();
  if (const approval::PatternEntry* saved = entry(id.value())) {
    adjust_->setParentPattern(*saved, runStimulation());
  }
  statusBar()->showMessage(
      tr("Saved as pattern %1 (from %2).").arg(id.value()).arg(edit.parent_id));
  return id.value();
}

void TherapistWindow::rideEditedOnModel(double seconds) { rideEdited(false, seconds); }
void TherapistWindow::rideEditedOnRider(double seconds) { rideEdited(true, seconds); }

namespace {

struct RideOutcome {
  QString error;
  double mean_rpm = 0.0, sd_rpm = 0.0, revolutions = 0.0;
  std::vector<std::pair<double, double>> trace;  // (s, RPM) every 0.1 s
};

}  // namespace

void TherapistWindow::rideEdited(bool on_rider, double seconds) {
  if (!project_ || !snapshot_ || !snapshot_->current_run || !adjust_->hasParent()) {
    showError(tr("open a project with a run and adjust a pattern first"));
    return;
  }
  if (ride_thread_ != nullptr) return;  // one ride at a time
  const store::RowId run = *snapshot_->current_run;
  const Pattern pattern = adjust_->pattern();
  // stored as an evaluation (of no run) when the ridden pattern is a saved one
  const std::optional<store::RowId> saved_id =
      adjust_->isModified() ? std::nullopt : std::optional<store::RowId>(adjust_->parentId());
  std::optional<store::RowId> rider_id;
  std::function<RideOutcome()> work;
  if (on_rider) {
    auto settings = project_->runSettings(run);
    auto setup = project_->runSetup(run);
    auto stored = project_->store().loadPipelineRun(run);
    if (!settings || !setup || !stored) {
      showError(QString::fromStdString(!settings ? settings.error()
                                       : !setup  ? setup.error()
                                                 : stored.error()));
      return;
    }
    if (settings->rig_spec.rfind("device:", 0) == 0) {
      showError(tr("the run rides a real rig; ride it there (wizard), not from the workspace"));
      return;
    }
    rider_id = stored->record.rider_id;
    pipeline::PipelineOptions options = settings->options;
    options.evaluation_s = seconds;
    options.stimulation = approval::toRunSettings(adjust_->stimulation());  // the edit's
    options.progress = nullptr;
    const Setup measured = setup.value();
    const std::string spec = settings->rig_spec;
    work = [options, measured, spec, pattern] {
      RideOutcome out;
      // the edit's own settings are the layer's limits (never the device's range)
      auto limits = devices::limitsFromSettings(options.stimulation, "the edited stimulation");
      if (!limits) {
        out.error = QString::fromStdString(limits.error());
        return out;
      }
      auto rig = devices::VirtualRig::create(measured, spec, options.stimulation, limits.value());
      if (!rig) {
        out.error = QString::fromStdString(rig.error());
        return out;
      }
      auto e = pipeline::evaluateOnRider(*rig.value(), options, "therapist", pattern);
      if (!e) {
        out.error = QString::fromStdString(e.error());
        return out;
      }
      out.mean_rpm = e->mean_rpm;
      out.sd_rpm = e->sd_rpm;
      out.revolutions = approval::revolutionsOf(e->recording);
      double next = 0.0;
      for (const auto& sample : e->recording.samples) {
        if (sample.time_s + 1e-9 >= next) {
          out.trace.emplace_back(sample.time_s, sample.cadence_rpm);
          next += 0.1;
        }
      }
      return out;
    };
  } else {
    auto model = project::runModel(*project_, run);
    if (!model) {
      showError(QString::fromStdString(model.error()));
      return;
    }
    auto shared = std::make_shared<CyclingModel>(std::move(model).value());
    work = [shared, pattern, seconds] {
      RideOutcome out;
      SimulationOptions options;
      options.seconds = seconds;
      double next = 0.0;
      const SimulationSummary summary =
          simulatePattern(*shared, pattern, options, [&](const TraceSample& s) {
            if (s.time_s + 1e-9 >= next) {
              out.trace.emplace_back(s.time_s, s.cadence_rpm);
              next += 0.1;
            }
          });
      out.mean_rpm = summary.mean_rpm;
      out.sd_rpm = summary.sd_rpm;
      out.revolutions = summary.revolutions;
      return out;
    };
  }
  adjust_->setRideRunning(true, on_rider);
  ride_thread_ = QThread::create([this, work, saved_id, rider_id, seconds, on_rider] {
    auto outcome = std::make_shared<RideOutcome>(work());
    QMetaObject::invokeMethod(
        this,
        [this, outcome, saved_id, rider_id, seconds, on_rider] {
          if (ride_thread_ != nullptr) {
            ride_thread_->wait();
            delete ride_thread_;
            ride_thread_ = nullptr;
          }
          adjust_->setRideRunning(false, on_rider);
          if (!outcome->error.isEmpty()) {
            showError(outcome->error);
            return;
          }
          if (saved_id && project_) {
            store::EvaluationRecord e;
            e.pattern_id = *saved_id;
            e.rider_id = on_rider ? rider_id : std::nullopt;  // NULL: on the model
            e.duration_s = seconds;
            e.mean_rpm = outcome->mean_rpm;
            e.sd_rpm = outcome->sd_rpm;
            if (auto id = project_->store().insertEvaluation(e); !id) {
              showError(QString::fromStdString(id.error()));
            }
            refresh();
          }
          const QString where = on_rider
                                    ? tr("On the virtual cyclist, %1 s").arg(seconds, 0, 'f', 0)
                                    : tr("On the model, %1 s from rest").arg(seconds, 0, 'f', 0);
          adjust_->showRide(
              tr("%1: %2 ± %3 RPM (%4), %5 revolutions%6.")
                  .arg(where)
                  .arg(outcome->mean_rpm, 0, 'f', 1)
                  .arg(outcome->sd_rpm, 0, 'f', 1)
                  .arg(on_rider ? tr("after the first 5 s") : tr("over the last half"))
                  .arg(outcome->revolutions, 0, 'f', 1)
                  .arg(saved_id ? tr(" (stored with pattern %1)").arg(*saved_id)
                                : tr(" (not stored: save the edit first)")),
              outcome->trace, on_rider);
          emit rideFinished(outcome->mean_rpm);
        },
        Qt::QueuedConnection);
  });
  ride_thread_->start();
}

std::optional<store::RowId> TherapistWindow::approve(store::RowId pattern_id,
                                                     const QString& therapist, const QString& note,
                                                     QString* error) {
  if (!project_) return std::nullopt;
  auto id = approval::approvePattern(project_->store(), pattern_id, therapist.toStdString(),
                                     note.toStdString());
  if (!id) {
    if (error != nullptr) *error = QString::fromStdString(id.error());
    last_error_ = QString::fromStdString(id.error());
    return std::nullopt;
  }
  setTherapistName(therapist);
  refresh();
  statusBar()->showMessage(tr("Pattern %1 approved by %2.").arg(pattern_id).arg(therapist));
  return id.value();
}

bool TherapistWindow::revoke(const QString& therapist, const QString& note, QString* error) {
  if (!project_) return false;
  auto id = approval::revokeActiveApproval(project_->store(), therapist.toStdString(),
                                           note.toStdString());
  if (!id) {
    if (error != nullptr) *error = QString::fromStdString(id.error());
    return false;
  }
  refresh();
  return true;
}

void TherapistWindow::approveDialog(store::RowId pattern_id) {
  const approval::PatternEntry* e = entry(pattern_id);
  if (e == nullptr || !project_) return;
  auto json = project_->store().patternJson(pattern_id);
  if (!json) {
    showError(QString::fromStdString(json.error()));
    return;
  }
  ApproveDialog dialog(
      tr("#%1 %2 “%3”")
          .arg(pattern_id)
          .arg(patternOriginText(*e), QString::fromStdString(e->stored.record.pattern.name)),
      QString::fromStdString(approval::checksumHex(json.value())), therapistName(), this);
  if (dialog.exec() != QDialog::Accepted) return;
  QString error;
  if (!approve(pattern_id, dialog.therapist(), dialog.note(), &error)) showError(error);
}

void TherapistWindow::revokeDialog() {
  if (!snapshot_ || !snapshot_->approved) {
    showError(tr("no pattern is approved"));
    return;
  }
  if (therapistName().isEmpty()) {
    showError(tr("enter your name (toolbar) before revoking"));
    return;
  }
  const auto answer = QMessageBox::question(
      this, tr("Revoke approval"),
      tr("Revoke the approval of pattern %1? The approval stays in the history.")
          .arg(snapshot_->approved->pattern.id));
  if (answer != QMessageBox::Yes) return;
  QString error;
  if (!revoke(therapistName(), tr("revoked in the workspace"), &error)) showError(error);
}

bool TherapistWindow::addSessionNote(store::RowId session_id, const QString& text) {
  if (!project_) return false;
  store::NoteRecord note;
  note.author = therapistName().isEmpty() ? "therapist" : therapistName().toStdString();
  note.text = text.toStdString();
  note.session_id = session_id;
  for (const auto& h :
       snapshot_ ? snapshot_->history : std::vector<approval::SessionHistoryRow>{}) {
    if (h.session_id == session_id) {
      note.pipeline_run_id = h.run_id;
      note.pattern_id = h.pattern_id;
    }
  }
  if (auto id = project_->store().insertNote(note); !id) {
    showError(QString::fromStdString(id.error()));
    return false;
  }
  refresh();
  return true;
}

bool TherapistWindow::hasUnsavedChanges() const { return adjust_->isModified(); }

void TherapistWindow::updateTitle() {
  QString title = tr("FES Cycle — Therapist's workspace");
  if (snapshot_)
    title += QStringLiteral(" — ") + QString::fromStdString(snapshot_->summary.rider_name);
  setWindowTitle(title + (hasUnsavedChanges() ? QStringLiteral(" *") : QString()));
}

void TherapistWindow::closeEvent(QCloseEvent* event) {
  if (!hasUnsavedChanges()) {
    event->accept();
    return;
  }
  int answer = close_answer_;
  if (answer == 0) {
    answer = QMessageBox::question(this, tr("Unsaved edit"),
                                   tr("The adjusted pattern is not saved. Save it as a new "
                                      "pattern before closing?"),
                                   QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
  }
  if (answer == QMessageBox::Cancel) {
    event->ignore();
    return;
  }
  if (answer == QMessageBox::Save) {
    QString error;
    if (!saveEdit(&error)) {
      showError(error);
      event->ignore();
      return;
    }
  }
  event->accept();
}

void TherapistWindow::exportJson() {
  if (!snapshot_) return;
  const QString path =
      QFileDialog::getSaveFileName(this, tr("Export the approved pattern"),
                                   QStringLiteral("approved-pattern.json"), tr("JSON (*.json)"));
  if (path.isEmpty()) return;
  if (const QString e = exportApprovedPattern(*snapshot_, path); !e.isEmpty()) showError(e);
}

void TherapistWindow::exportDialsDialog() {
  if (!snapshot_) return;
  const QString path =
      QFileDialog::getSaveFileName(this, tr("Export the selected dials"),
                                   QStringLiteral("dials.svg"), tr("SVG (*.svg);;PNG (*.png)"));
  if (path.isEmpty()) return;
  std::vector<approval::PatternEntry> selected;
  for (store::RowId id : patterns_->selectedPatterns()) {
    if (const auto* e = entry(id)) selected.push_back(*e);
  }
  if (const QString e = exportDials(selected, path); !e.isEmpty()) showError(e);
}

void TherapistWindow::exportCsv() {
  if (!snapshot_) return;
  const QString path = QFileDialog::getSaveFileName(
      this, tr("Export the session history"), QStringLiteral("sessions.csv"), tr("CSV (*.csv)"));
  if (path.isEmpty()) return;
  if (const QString e = exportHistoryCsv(*snapshot_, path); !e.isEmpty()) showError(e);
}

void TherapistWindow::exportPdf() {
  if (!snapshot_) return;
  const QString path = QFileDialog::getSaveFileName(
      this, tr("Export the report"), QStringLiteral("therapist-report.pdf"), tr("PDF (*.pdf)"));
  if (path.isEmpty()) return;
  std::vector<approval::PatternEntry> selected;
  for (store::RowId id : patterns_->selectedPatterns()) {
    if (const auto* e = entry(id)) selected.push_back(*e);
  }
  if (const QString e = exportReportPdf(*snapshot_, selected, path); !e.isEmpty()) showError(e);
}

}  // namespace fes::ui
