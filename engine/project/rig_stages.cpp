// The stages that ride the rig: the planned sessions, one at a time, and the evaluations.
// Before riding, the rig gets the state the run's previous ride left it in (a virtual
// rider's fatigue and sensor noise), so a run resumed in a new process, on a new rig
// object, rides on exactly as if it had never stopped.
#include <chrono>
#include <cmath>

#include "project/run_rows.h"
#include "project/stages.h"

namespace fes::project {

namespace {

using Clock = std::chrono::steady_clock;
using detail::cancelled;
using detail::cancelledOutcome;
using detail::rowsAt;
using detail::secondsSince;

// The rig as the session `after` left it: restored from its snapshot unless the rig is in
// that state already (an uninterrupted run: then nothing is touched).
Result<bool> restoreRigAfter(const store::Store& db, store::RowId session_id,
                             session::SessionRig& rig) {
  auto snapshot = db.rigSnapshot(session_id);
  if (!snapshot) return Error{snapshot.error()};
  if (!snapshot.value() || !snapshot.value()->state) return true;
  const std::string& state = *snapshot.value()->state;
  const std::optional<std::string> current = rig.saveState();
  if (current && *current == state) return true;
  if (!rig.restoreState(state)) {
    return Error{db.path() + ": the rig (" + rig.describe() +
                 ") cannot take the state the run's previous session left (is it the rig the "
                 "run began on?)"};
  }
  return true;
}

// The rig as the run's newest ride with a snapshot left it: the previous session, or a
// ride of this one that the safety layer stopped (its rider rode, tired and rested, as
// far as the stop), so a run resumed after a re-ridden session rides on as if never
// stopped. Rows cut short by a signal or a lost device have no snapshot (skipped).
Result<bool> restoreRigAfterNewestRide(const store::Store& db, store::RowId run,
                                       session::SessionRig& rig) {
  auto ids = db.sessionIds(run);
  if (!ids) return Error{ids.error()};
  for (auto it = ids->rbegin(); it != ids->rend(); ++it) {
    auto snapshot = db.rigSnapshot(*it);
    if (!snapshot) return Error{snapshot.error()};
    if (snapshot.value()) return restoreRigAfter(db, *it, rig);
  }
  return true;
}

Result<store::StoredPattern> modelBasedOf(const store::Store& db, const detail::RunRows& rows) {
  auto sac = db.loadTrainingRun(*rows.sac_id);
  if (!sac) return Error{sac.error()};
  if (!sac->produced_pattern_id) return Error{db.path() + ": the SAC training has no pattern"};
  return db.loadPattern(*sac->produced_pattern_id);
}

store::SessionRecord sessionRecord(const detail::RunRows& rows, int ordinal,
                                   store::RowId pattern_id, store::SessionKind kind,
                                   double planned_s, double start_crank_deg, double mean_rpm,
                                   double sd_rpm) {
  store::SessionRecord rec;
  rec.pipeline_run_id = rows.run.id;
  rec.ordinal = ordinal;
  rec.pattern_id = pattern_id;
  rec.rider_id = rows.run.record.rider_id.value_or(0);
  rec.kind = kind;
  rec.planned_s = planned_s;
  rec.start_crank_deg = start_crank_deg;
  rec.assisted = rows.settings.options.session.assisted_start;
  rec.mean_rpm = mean_rpm;
  rec.sd_rpm = sd_rpm;
  return rec;
}

// The pattern row of a planned session: the base itself, or a new session variant.
Result<store::RowId> plannedPatternId(store::Store& db, const store::StoredPattern& base,
                                      const session::PlannedSession& planned) {
  if (planned.pattern == base.record.pattern) return base.id;
  return db.insertPattern({planned.pattern, store::PatternOrigin::session_variant, base.id});
}

// Session k cut short before its stage completed: what it rode and why, in one
// transaction, without a stage completion (schema 4), with the rig's state after it when
// given (a stop the rig cleared: the re-ride starts from it); nothing when it rode no sample.
Result<bool> keepStoppedEarly(store::Store& db, const detail::RunRows& rows, int k,
                              const store::StoredPattern& base,
                              const session::PlannedSession& planned,
                              const pipeline::SessionResult& s, const std::string& cause,
                              const std::optional<store::RigSnapshot>& snapshot = {}) {
  if (s.recording.samples.empty()) return true;
  auto begun = db.beginTransaction();
  if (!begun) return Error{begun.error()};
  store::Store::Transaction transaction = std::move(begun).value();
  auto pattern_id = plannedPatternId(db, base, planned);
  if (!pattern_id) return Error{pattern_id.error()};
  store::SessionRecord record =
      sessionRecord(rows, k, pattern_id.value(), store::SessionKind::adjustment, planned.seconds,
                    planned.start_crank_deg, s.mean_rpm, s.sd_rpm);
  // a session stopped before its second half has no cadence statistics
  if (!std::isfinite(s.mean_rpm) || !std::isfinite(s.sd_rpm)) {
    record.mean_rpm.reset();
    record.sd_rpm.reset();
  }
  record.stopped_early = cause;
  auto id = db.insertSession(record, s.recording);
  if (!id) return Error{id.error()};
  if (snapshot) {
    if (auto saved = db.insertRigSnapshot(id.value(), *snapshot); !saved) {
      return Error{saved.error()};
    }
  }
  auto committed = transaction.commit();
  if (!committed) return Error{committed.error()};
  return true;
}

}  // namespace

Result<StageOutcome> sessionStage(RiderProject& project, store::RowId run, session::SessionRig& rig,
                                  const StageContext& context) {
  NextStage at;
  auto rows = rowsAt(project, run, StageId::session, &at);
  if (!rows) return Error{rows.error()};
  store::Store& db = project.store();
  // the sessions vary the run's base: the approved pattern when the run began with one
  auto base = detail::sessionBaseOf(db, rows.value());
  if (!base) return Error{base.error()};
  const pipeline::PipelineOptions options = detail::stageOptions(rows->settings, context);
  auto plan = pipeline::plannedSessions(options, base->record.pattern);
  if (!plan) return Error{plan.error()};
  const int k = at.session_ordinal;
  if (k < 1 || k > static_cast<int>(plan->size())) {
    return Error{db.path() + ": session " + std::to_string(k) + " is not in the plan"};
  }
  if (auto restored = restoreRigAfterNewestRide(db, run, rig); !restored) {
    return Error{restored.error()};
  }
  const session::PlannedSession& planned = plan.value()[static_cast<std::size_t>(k - 1)];
  const auto t0 = Clock::now();
  auto ridden = pipeline::ridePlannedSession(rig, options, planned);
  if (!ridden) return Error{ridden.error()};
  const double wall_s = secondsSince(t0);
  if (cancelled(context)) {
    const std::string cause = context.stop_cause ? context.stop_cause() : std::string();
    if (!cause.empty()) {
      auto kept =
          keepStoppedEarly(db, rows.value(), k, base.value(), planned, ridden->session, cause);
      if (!kept) return Error{kept.error()};
    }
    return cancelledOutcome(at);
  }
  if (!ridden->run_ends.empty()) {
    auto kept = keepStoppedEarly(db, rows.value(), k, base.value(), planned, ridden->session,
                                 ridden->session.stopped_early);
    if (!kept) return Error{ridden->run_ends + "; keeping what it rode failed: " + kept.error()};
    return Error{ridden->run_ends};
  }
  if (ridden->ride_again) {
    // stopped by the safety layer, the stop cleared: kept as stopped early (schema 5), not
    // one of the sessions; the next call rides session k again (pipeline.h, RiddenSession)
    const store::RigSnapshot snapshot{rig.describe(), rig.saveState()};
    auto kept = keepStoppedEarly(db, rows.value(), k, base.value(), planned, ridden->session,
                                 ridden->session.stopped_early, snapshot);
    if (!kept) return Error{kept.error()};
    StageOutcome outcome;
    outcome.completed = at;
    outcome.next = at;
    outcome.stopped = true;
    outcome.stop_reason = ridden->session.recording.stop_reason;
    outcome.summary = pipeline::stoppedSessionText(ridden->session) +
                      "; kept as stopped early, not one of the sessions: ride it again";
    return outcome;
  }
  const pipeline::SessionResult& s = ridden->session;
  const std::string summary = s.recording.session + ": " +
                              std::to_string(static_cast<int>(std::lround(s.mean_rpm))) + " RPM";
  const store::RigSnapshot snapshot{rig.describe(), rig.saveState()};
  auto done = detail::commitStage(
      db, {run, "session", k, wall_s, summary, std::nullopt},
      [&]() -> Result<std::optional<store::RowId>> {
        auto planned_id = plannedPatternId(db, base.value(), planned);
        if (!planned_id) return Error{planned_id.error()};
        const store::RowId pattern_id = planned_id.value();
        auto session_id = db.insertSession(
            sessionRecord(rows.value(), k, pattern_id, store::SessionKind::adjustment,
                          planned.seconds, planned.start_crank_deg, s.mean_rpm, s.sd_rpm),
            s.recording);
        if (!session_id) return Error{session_id.error()};
        auto count = db.insertTransitions(session_id.value(), ridden->transitions,
                                          3 + options.muscles, options.muscles);
        if (!count) return Error{count.error()};
        if (auto saved = db.insertRigSnapshot(session_id.value(), snapshot); !saved) {
          return Error{saved.error()};
        }
        return std::optional<store::RowId>(session_id.value());
      });
  if (!done) return Error{done.error()};
  return detail::completedOutcome(project, run, at, summary);
}

Result<StageOutcome> evaluationStage(RiderProject& project, store::RowId run,
                                     session::SessionRig& rig, const StageContext& context) {
  NextStage at;
  auto rows = rowsAt(project, run, StageId::evaluation, &at);
  if (!rows) return Error{rows.error()};
  store::Store& db = project.store();
  auto model_based = modelBasedOf(db, rows.value());
  if (!model_based) return Error{model_based.error()};
  auto cql = db.loadTrainingRun(*rows->cql_id);
  if (!cql) return Error{cql.error()};
  std::optional<store::StoredPattern> fine_tuned;
  if (cql->produced_pattern_id) {
    auto loaded = db.loadPattern(*cql->produced_pattern_id);
    if (!loaded) return Error{loaded.error()};
    fine_tuned = std::move(loaded).value();
  }
  if (!rows->sessions.empty()) {
    if (auto restored = restoreRigAfter(db, rows->sessions.rbegin()->second, rig); !restored) {
      return Error{restored.error()};
    }
  }
  const pipeline::PipelineOptions options = detail::stageOptions(rows->settings, context);
  const auto candidates = pipeline::evaluationCandidates(
      options, model_based->record.pattern, fine_tuned ? fine_tuned->record.pattern : Pattern{});
  const auto t0 = Clock::now();
  std::vector<pipeline::Evaluation> evaluations;
  std::vector<store::RigSnapshot> snapshots;
  std::string summary = "evaluation:";
  for (const auto& [label, pattern] : candidates) {
    if (cancelled(context)) return cancelledOutcome(at);
    auto e = pipeline::evaluateOnRider(rig, options, label, pattern);
    if (!e) return Error{e.error()};
    summary +=
        " " + label + " " + std::to_string(static_cast<int>(std::lround(e->mean_rpm))) + " RPM";
    evaluations.push_back(std::move(e).value());
    snapshots.push_back({rig.describe(), rig.saveState()});
  }
  // the start check, after the evaluations (runRiderStages' order, so a run through the
  // stages and an uninterrupted one ride the same)
  std::optional<pipeline::StartCheck> check;
  if (fine_tuned && pipeline::startCheckApplies(options, fine_tuned->record.pattern)) {
    if (cancelled(context)) return cancelledOutcome(at);
    auto ridden = pipeline::runStartCheck(rig, options, model_based->record.pattern,
                                          fine_tuned->record.pattern);
    if (!ridden) return Error{ridden.error()};
    check = std::move(ridden).value();
    summary += check->prefers_fine_tuned  ? "; start check: fine-tuned rescues starts"
               : check->allows_fine_tuned ? "; start check passed"
                                          : "; start check: fine-tuned ruled out";
  }
  if (cancelled(context)) return cancelledOutcome(at);
  const store::RigSnapshot after_check{rig.describe(), rig.saveState()};
  const double wall_s = secondsSince(t0);
  auto done = detail::commitStage(
      db, {run, "evaluation", 0, wall_s, summary, std::nullopt},
      [&]() -> Result<std::optional<store::RowId>> {
        int ordinal = 0;
        for (std::size_t i = 0; i < evaluations.size(); ++i) {
          const pipeline::Evaluation& e = evaluations[i];
          store::RowId pattern_id = model_based->id;
          if (e.label == "fine_tuned") {
            // an empty fine-tuned pattern (never above threshold) cannot be stored
            if (!fine_tuned) continue;
            pattern_id = fine_tuned->id;
          } else if (e.label == "emg") {
            auto id = db.insertPattern({e.pattern, store::PatternOrigin::emg, std::nullopt});
            if (!id) return Error{id.error()};
            pattern_id = id.value();
          }
          auto session_id = db.insertSession(
              sessionRecord(rows.value(), ++ordinal, pattern_id, store::SessionKind::evaluation,
                            options.evaluation_s, options.evaluation_start_crank_deg, e.mean_rpm,
                            e.sd_rpm),
              e.recording);
          if (!session_id) return Error{session_id.error()};
          store::EvaluationRecord ev;
          ev.pipeline_run_id = run;
          ev.pattern_id = pattern_id;
          ev.rider_id = rows->run.record.rider_id;
          ev.session_id = session_id.value();
          ev.duration_s = options.evaluation_s;
          ev.mean_rpm = e.mean_rpm;
          ev.sd_rpm = e.sd_rpm;
          if (auto id = db.insertEvaluation(ev); !id) return Error{id.error()};
          if (auto saved = db.insertRigSnapshot(session_id.value(), snapshots[i]); !saved) {
            return Error{saved.error()};
          }
        }
        if (check) {
          // per angle the model-based then the fine-tuned ride, as ridden; the rig's state
          // is known after the last one only
          for (std::size_t k = 0; k < check->start_deg.size(); ++k) {
            for (const bool is_fine_tuned : {false, true}) {
              const auto& rides =
                  is_fine_tuned ? check->fine_tuned_rides : check->model_based_rides;
              const auto& rpm = is_fine_tuned ? check->fine_tuned_rpm : check->model_based_rpm;
              double mean = 0.0, sd = 0.0;
              pipeline::cadenceStatistics(rides[k], pipeline::kEvaluationStartUpS, &mean, &sd);
              auto session_id =
                  db.insertSession(sessionRecord(rows.value(), ++ordinal,
                                                 is_fine_tuned ? fine_tuned->id : model_based->id,
                                                 store::SessionKind::start_check, check->ride_s,
                                                 check->start_deg[k], rpm[k], sd),
                                   rides[k]);
              if (!session_id) return Error{session_id.error()};
              const bool last = is_fine_tuned && k + 1 == check->start_deg.size();
              if (last) {
                if (auto saved = db.insertRigSnapshot(session_id.value(), after_check); !saved) {
                  return Error{saved.error()};
                }
              }
            }
          }
        }
        return std::optional<store::RowId>{};
      });
  if (!done) return Error{done.error()};
  return detail::completedOutcome(project, run, at, summary);
}

}  // namespace fes::project
