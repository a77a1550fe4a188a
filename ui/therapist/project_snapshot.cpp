#include "therapist/project_snapshot.h"

#include <QCoreApplication>
#include <QObject>

#include "widgets/widget_style.h"

namespace fes::ui {

Result<ProjectSnapshot> readSnapshot(const project::RiderProject& project) {
  // one snapshot of the file for every query below, whatever a writer commits meanwhile
  auto read = project.store().beginReadTransaction();
  if (!read) return Error{read.error()};
  ProjectSnapshot s;
  s.path = project.path();
  auto summary = project.summary();
  if (!summary) return Error{summary.error()};
  s.summary = std::move(summary).value();
  auto run = project.currentRun();
  if (!run) return Error{run.error()};
  s.current_run = run.value();
  const store::Store& db = project.store();
  auto patterns = approval::patternCatalogue(db);
  if (!patterns) return Error{patterns.error()};
  s.patterns = std::move(patterns).value();
  auto history = approval::sessionHistory(db);
  if (!history) return Error{history.error()};
  s.history = std::move(history).value();
  for (const auto& row : s.history) {
    if (row.created_at > s.last_session_at) s.last_session_at = row.created_at;
  }
  auto approved = approval::approvedPattern(db);
  if (!approved) return Error{approved.error()};
  s.approved = std::move(approved).value();
  auto approvals = db.approvals();
  if (!approvals) return Error{approvals.error()};
  s.approvals = std::move(approvals).value();
  return s;
}

QString differenceMuscleText(const approval::WindowDifference& d) {
  const QString muscle = muscleDisplayName(d.muscle);
  if (!d.per_leg) return muscle;
  return d.leg == Leg::left ? QObject::tr("left %1").arg(muscle)
                            : QObject::tr("right %1").arg(muscle);
}

QString patternOriginText(const approval::PatternEntry& entry) {
  const QString origin = QString::fromStdString(approval::originLabel(entry.origin));
  if (entry.origin == "therapist" && !entry.therapist.empty()) {
    return QCoreApplication::translate("fes::ui::Therapist", "%1 (%2)")
        .arg(origin, QString::fromStdString(entry.therapist));
  }
  return origin;
}

QString shortTime(const std::string& iso) {
  if (iso.size() < 16) return QString::fromStdString(iso);
  return QString::fromStdString(iso.substr(0, 10) + " " + iso.substr(11, 5));
}

QString patternLabel(const approval::PatternEntry& entry) {
  return QStringLiteral("#%1 %2").arg(entry.stored.id).arg(patternOriginText(entry));
}

}  // namespace fes::ui
