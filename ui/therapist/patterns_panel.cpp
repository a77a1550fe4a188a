#include "therapist/patterns_panel.h"

#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>
#include <algorithm>

#include "approval/pattern_edits.h"
#include "widgets/pattern_dial_widget.h"
#include "widgets/widget_style.h"

namespace fes::ui {

namespace {

enum Column { kId, kOrigin, kName, kCreated, kParent, kRider, kModel, kApproved, kColumns };

QString windowsText(const Pattern& p) {
  const auto windows = [](const std::vector<StimulationWindow>& list) {
    QStringList parts;
    for (const auto& w : list) {
      parts << QObject::tr("%1 %2°–%3°")
                   .arg(muscleDisplayName(w.muscle))
                   .arg(w.on_deg, 0, 'f', 0)
                   .arg(w.off_deg, 0, 'f', 0);
    }
    return parts.join(QStringLiteral("; "));
  };
  if (p.linked()) return windows(p.muscles);
  return QObject::tr("right: %1 · left: %2").arg(windows(p.muscles), windows(p.left_muscles));
}

}  // namespace

QString cadenceText(const approval::PatternEntry& e) {
  if (e.rider_evaluation) {
    return QObject::tr("%1 RPM (%2-s ride)")
        .arg(e.rider_evaluation->record.mean_rpm, 0, 'f', 1)
        .arg(e.rider_evaluation->record.duration_s, 0, 'f', 0);
  }
  return QStringLiteral("—");
}

PatternsPanel::PatternsPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* splitter = new QSplitter(Qt::Vertical, this);
  table_ = new QTableWidget(0, kColumns, splitter);
  table_->setHorizontalHeaderLabels({tr("#"), tr("Origin"), tr("Name / windows"), tr("Made"),
                                     tr("Parent"), tr("Cadence on rider"), tr("On model"),
                                     tr("Approved")});
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::MultiSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->verticalHeader()->setVisible(false);
  table_->verticalHeader()->setDefaultSectionSize(44);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setSectionResizeMode(kName, QHeaderView::Stretch);
  table_->setAccessibleName(tr("Patterns of the rider; select up to three to compare"));
  table_->setWordWrap(true);
  auto* lower = new QWidget(splitter);
  auto* lower_layout = new QVBoxLayout(lower);
  dial_ = new PatternDialWidget(lower);
  dial_->setAccessibleName(tr("Selected patterns on dials"));
  dial_->setMinimumHeight(300);
  lower_layout->addWidget(dial_, 1);
  difference_ = new QLabel(lower);
  difference_->setWordWrap(true);
  difference_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  difference_->setAccessibleName(tr("Difference between the selected patterns"));
  lower_layout->addWidget(difference_);
  auto* buttons = new QHBoxLayout;
  adjust_ = new QPushButton(tr("A&djust the first selected…"), lower);
  approve_ = new QPushButton(tr("A&pprove the first selected…"), lower);
  for (QPushButton* b : {adjust_, approve_}) {
    b->setMinimumHeight(44);
    buttons->addWidget(b);
  }
  buttons->addStretch(1);
  lower_layout->addLayout(buttons);
  splitter->addWidget(table_);
  splitter->addWidget(lower);
  splitter->setStretchFactor(0, 1);
  splitter->setStretchFactor(1, 1);
  layout->addWidget(splitter);
  connect(table_, &QTableWidget::itemSelectionChanged, this, &PatternsPanel::selectionChanged);
  connect(adjust_, &QPushButton::clicked, this, [this] {
    if (!order_.empty()) emit adjustRequested(order_.front());
  });
  connect(approve_, &QPushButton::clicked, this, [this] {
    if (!order_.empty()) emit approveRequested(order_.front());
  });
  selectionChanged();
}

const approval::PatternEntry* PatternsPanel::entry(store::RowId id) const {
  for (const auto& e : patterns_) {
    if (e.stored.id == id) return &e;
  }
  return nullptr;
}

void PatternsPanel::setSnapshot(const ProjectSnapshot& snapshot) {
  const std::vector<store::RowId> keep = order_;
  patterns_ = snapshot.patterns;
  updating_ = true;
  table_->clearSelection();
  table_->setRowCount(static_cast<int>(patterns_.size()));
  for (int row = 0; row < static_cast<int>(patterns_.size()); ++row) {
    const auto& e = patterns_[static_cast<std::size_t>(row)];
    auto set = [&](int column, const QString& text) {
      auto* item = new QTableWidgetItem(text);
      item->setData(Qt::UserRole, QVariant::fromValue<qlonglong>(e.stored.id));
      table_->setItem(row, column, item);
    };
    set(kId, QString::number(e.stored.id));
    set(kOrigin, patternOriginText(e));
    set(kName, QStringLiteral("%1\n%2").arg(QString::fromStdString(e.stored.record.pattern.name),
                                            windowsText(e.stored.record.pattern)));
    set(kCreated, shortTime(e.stored.created_at));
    set(kParent, e.stored.record.parent_pattern_id
                     ? QStringLiteral("#%1").arg(*e.stored.record.parent_pattern_id)
                     : QStringLiteral("—"));
    set(kRider, cadenceText(e));
    set(kModel, e.model_evaluation
                    ? tr("%1 RPM").arg(e.model_evaluation->record.mean_rpm, 0, 'f', 1)
                    : QStringLiteral("—"));
    set(kApproved,
        e.approved ? tr("✔ approved") : (e.approvals.empty() ? QString() : tr("revoked")));
  }
  table_->resizeRowsToContents();
  updating_ = false;
  order_.clear();
  std::vector<store::RowId> still;
  for (store::RowId id : keep) {
    if (entry(id) != nullptr) still.push_back(id);
  }
  selectPatterns(still);
}

void PatternsPanel::selectPatterns(const std::vector<store::RowId>& ids) {
  updating_ = true;
  table_->clearSelection();
  order_.clear();
  for (store::RowId id : ids) {
    if (order_.size() >= static_cast<std::size_t>(PatternDialWidget::kMaxPatterns)) break;
    for (int row = 0; row < table_->rowCount(); ++row) {
      if (table_->item(row, kId)->data(Qt::UserRole).toLongLong() == id) {
        table_->selectRow(row);
        order_.push_back(id);
      }
    }
  }
  updating_ = false;
  selectionChanged();
}

std::vector<store::RowId> PatternsPanel::selectedPatterns() const { return order_; }

void PatternsPanel::selectionChanged() {
  if (!updating_) {
    std::vector<store::RowId> now;
    for (const QModelIndex& index : table_->selectionModel()->selectedRows()) {
      now.push_back(table_->item(index.row(), kId)->data(Qt::UserRole).toLongLong());
    }
    // keep the picking order: drop what was deselected, append what is new
    std::erase_if(order_, [&](store::RowId id) {
      return std::find(now.begin(), now.end(), id) == now.end();
    });
    for (store::RowId id : now) {
      if (std::find(order_.begin(), order_.end(), id) == order_.end()) order_.push_back(id);
    }
    if (order_.size() > static_cast<std::size_t>(PatternDialWidget::kMaxPatterns)) {
      // a fourth pick replaces the oldest one
      const std::vector<store::RowId> last(order_.end() - PatternDialWidget::kMaxPatterns,
                                           order_.end());
      selectPatterns(last);
      return;
    }
  }
  std::vector<plot::DialPattern> dials;
  for (store::RowId id : order_) {
    if (const auto* e = entry(id)) {
      QString label = patternLabel(*e);
      if (e->approved) label += tr(" ✔");
      dials.push_back({label.toStdString(), e->stored.record.pattern, {}});
    }
  }
  dial_->setPatterns(dials);
  difference_->setText(differenceText());
  adjust_->setEnabled(!order_.empty());
  approve_->setEnabled(!order_.empty());
}

QString PatternsPanel::differenceText() const {
  if (order_.size() < 2) {
    return tr(
        "Select two or three patterns to see how they differ (ON/OFF shift per muscle "
        "against the first; positive = later in the crank cycle).");
  }
  const auto* base = entry(order_.front());
  if (base == nullptr) return {};
  QStringList lines;
  for (std::size_t i = 1; i < order_.size(); ++i) {
    const auto* other = entry(order_[i]);
    if (other == nullptr) continue;
    QStringList parts;
    for (const auto& d :
         approval::difference(base->stored.record.pattern, other->stored.record.pattern)) {
      const QString muscle = differenceMuscleText(d);
      if (!d.in_other) {
        parts << tr("%1: not stimulated").arg(muscle);
      } else if (!d.in_base) {
        parts << tr("%1: only in #%2").arg(muscle).arg(other->stored.id);
      } else {
        parts << tr("%1: ON %2°, OFF %3°")
                     .arg(muscle, QString::asprintf("%+.0f", d.on_shift_deg),
                          QString::asprintf("%+.0f", d.off_shift_deg));
      }
    }
    lines << tr("#%1 against #%2 — %3")
                 .arg(other->stored.id)
                 .arg(base->stored.id)
                 .arg(parts.join(QStringLiteral("; ")));
  }
  return lines.join(QStringLiteral("\n"));
}

}  // namespace fes::ui
