#include "therapist/history_panel.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>

#include "widgets/cadence_chart.h"

namespace fes::ui {

namespace {

enum Column { kWhen, kSession, kPattern, kRpm, kRevs, kDistance, kDose, kLegs, kNotes, kColumns };

}  // namespace

HistoryPanel::HistoryPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  summary_ = new QLabel(this);
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
  auto* splitter = new QSplitter(Qt::Vertical, this);
  table_ = new QTableWidget(0, kColumns, splitter);
  table_->setHorizontalHeaderLabels({tr("When (UTC)"), tr("Session"), tr("Pattern"),
                                     tr("Mean cadence"), tr("Revolutions"), tr("Pedal distance"),
                                     tr("Dose (charge)"), tr("Per leg"), tr("Notes")});
  table_->horizontalHeaderItem(kDose)->setToolTip(
      tr("Electric charge delivered: current × pulse width × frequency × time, summed over "
         "the six channels"));
  table_->horizontalHeaderItem(kDistance)->setToolTip(
      tr("Revolutions × 2π × crank arm: the path a pedal travelled"));
  table_->horizontalHeaderItem(kLegs)->setToolTip(
      tr("Right leg's share of the crank work, where the rig measures it per leg (this rig "
         "does not: —)"));
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->verticalHeader()->setVisible(false);
  table_->verticalHeader()->setDefaultSectionSize(44);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setSectionResizeMode(kSession, QHeaderView::Stretch);
  table_->horizontalHeader()->setSectionResizeMode(kNotes, QHeaderView::Interactive);
  table_->horizontalHeader()->setStretchLastSection(false);
  table_->setColumnWidth(kNotes, 220);
  table_->setAccessibleName(tr("Sessions of the rider"));
  auto* lower = new QWidget(splitter);
  auto* lower_layout = new QVBoxLayout(lower);
  chart_ = new CadenceChart(lower);
  chart_->setAccessibleName(tr("Cadence trace of the selected session"));
  chart_->setMinimumHeight(220);
  lower_layout->addWidget(chart_, 1);
  auto* note_row = new QHBoxLayout;
  topic_ = new QComboBox(lower);
  topic_->addItems({tr("electrode placement"), tr("skin"), tr("comfort"), tr("other")});
  topic_->setAccessibleName(tr("Topic of the note"));
  topic_->setMinimumHeight(44);
  note_ = new QLineEdit(lower);
  note_->setAccessibleName(tr("Note about the selected session"));
  note_->setPlaceholderText(tr("Note about the selected session"));
  note_->setMinimumHeight(44);
  add_ = new QPushButton(tr("Add &note"), lower);
  add_->setMinimumHeight(44);
  note_row->addWidget(topic_);
  note_row->addWidget(note_, 1);
  note_row->addWidget(add_);
  lower_layout->addLayout(note_row);
  splitter->addWidget(table_);
  splitter->addWidget(lower);
  layout->addWidget(splitter, 1);
  connect(table_, &QTableWidget::itemSelectionChanged, this, &HistoryPanel::showSelected);
  auto add = [this] {
    if (shown_ == 0 || note_->text().trimmed().isEmpty()) return;
    emit noteRequested(shown_,
                       topic_->currentText() + QStringLiteral(": ") + note_->text().trimmed());
    note_->clear();
  };
  connect(add_, &QPushButton::clicked, this, add);
  connect(note_, &QLineEdit::returnPressed, this, add);
}

void HistoryPanel::setSnapshot(const ProjectSnapshot& snapshot, const store::Store* db) {
  db_ = db;
  rows_ = snapshot.history;
  const store::RowId keep = shown_;
  table_->blockSignals(true);
  table_->setRowCount(static_cast<int>(rows_.size()));
  double dose = 0.0, distance = 0.0;
  for (int r = 0; r < static_cast<int>(rows_.size()); ++r) {
    const auto& h = rows_[static_cast<std::size_t>(r)];
    dose += h.charge_mC;
    distance += h.pedal_distance_m;
    auto set = [&](int column, const QString& text, bool number = false) {
      auto* item = new QTableWidgetItem(text);
      item->setData(Qt::UserRole, QVariant::fromValue<qlonglong>(h.session_id));
      if (number) item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      table_->setItem(r, column, item);
    };
    set(kWhen, shortTime(h.created_at));
    QString label = QString::fromStdString(h.label);
    if (label.isEmpty()) {
      label = QString::fromStdString(h.kind) + QStringLiteral(" ") + QString::number(h.ordinal);
    }
    if (h.kind == "evaluation" || h.kind == "start_check")
      label.replace(QLatin1Char('_'), QLatin1Char('-'));
    if (h.run_id) label = tr("run %1, %2").arg(*h.run_id).arg(label);
    if (h.stopped_by_safety) label += tr(" — stopped by safety");
    set(kSession, label);
    set(kPattern, QStringLiteral("#%1").arg(h.pattern_id), true);
    set(kRpm, h.mean_rpm ? tr("%1 RPM").arg(*h.mean_rpm, 0, 'f', 1) : QStringLiteral("—"), true);
    set(kRevs, QString::number(h.revolutions, 'f', 1), true);
    set(kDistance, tr("%1 m").arg(h.pedal_distance_m, 0, 'f', 1), true);
    set(kDose, tr("%1 mC").arg(h.charge_mC, 0, 'f', 2), true);
    set(kLegs, h.leg_share_right ? tr("%1 % right").arg(*h.leg_share_right * 100, 0, 'f', 0)
                                 : QStringLiteral("—"));
    QStringList notes;
    for (const auto& n : h.notes) notes << QString::fromStdString(n);
    set(kNotes, notes.join(QStringLiteral("; ")));
  }
  table_->blockSignals(false);
  summary_->setText(tr("%n session(s); total pedal distance %1 m; total dose %2 mC.", nullptr,
                       static_cast<int>(rows_.size()))
                        .arg(distance, 0, 'f', 0)
                        .arg(dose, 0, 'f', 1));
  shown_ = 0;
  if (keep != 0) selectSession(keep);
}

void HistoryPanel::selectSession(store::RowId session_id) {
  for (int r = 0; r < table_->rowCount(); ++r) {
    if (table_->item(r, 0)->data(Qt::UserRole).toLongLong() == session_id) {
      table_->selectRow(r);
      showSelected();
      return;
    }
  }
}

void HistoryPanel::showSelected() {
  const auto selected = table_->selectionModel()->selectedRows();
  if (selected.isEmpty() || db_ == nullptr) return;
  const store::RowId id = table_->item(selected.front().row(), 0)->data(Qt::UserRole).toLongLong();
  if (id == shown_) return;
  shown_ = id;
  chart_->clear();
  auto samples = db_->sessionSamples(id);
  if (!samples) return;
  const int trace = chart_->addTrace(table_->item(selected.front().row(), kSession)->text());
  double end = 1.0;
  for (const auto& s : samples.value()) {
    chart_->addPoint(trace, s.time_s, s.cadence_rpm);
    end = std::max(end, s.time_s);
  }
  chart_->setTimeRange(end);
  chart_->flush();
}

}  // namespace fes::ui
