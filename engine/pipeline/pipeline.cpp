#include "pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "rl/pattern_extraction.h"

namespace fes::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool cancelled(const PipelineOptions& o) { return o.cancel && o.cancel->load(); }

void report(const PipelineOptions& o, Stage stage, double fraction, const std::string& message) {
  if (o.progress) o.progress(stage, fraction, message);
}

// One session on the rig: rest, park the crank, ride. A safety stop is recorded and
// cleared for the next session if the rig allows it; otherwise *run_ends says why the
// method ends here (the recording so far is returned all the same).
session::Recording ride(session::SessionRig& rig, const Pattern& pattern, const std::string& name,
                        double rest_s, double start_deg,
                        const session::StimulationSettings& settings,
                        const session::SessionOptions& session_options, std::string* run_ends) {
  rig.rest(rest_s);
  rig.prepareSession(start_deg);
  session::RigPorts ports = rig.ports();
  session::Recording rec = session::runSession(pattern, name, settings, session_options, ports);
  if (!rec.stopped_by_safety) return rec;
  // an emergency stop or a lost device is never the method's to clear, whatever the rig
  if (stopDecision(rec.stop_cause) == StopDecision::method_ends || !rig.clearSafetyStop()) {
    *run_ends = name + ": stopped by the safety layer (" + rec.stop_reason +
                ") and the stop cannot be cleared; the method ends here";
  }
  return rec;
}

}  // namespace

std::string validatePipelineOptions(const PipelineOptions& options) {
  if (options.muscles != 2 && options.muscles != 3) {
    return "pipeline: muscles must be 2 or 3, got " + std::to_string(options.muscles);
  }
  const double session_beta = sessionRewardBeta(options);
  if (!(options.beta >= 0.0 && options.beta <= 10.0) ||
      !(session_beta >= 0.0 && session_beta <= 10.0)) {
    return "pipeline: beta and finetune_beta must be in [0, 10]";
  }
  if (!(options.evaluation_s >= 5.0 && options.evaluation_s <= 600.0)) {
    return "pipeline: evaluation_s must be in [5, 600] s";
  }
  if (options.start_check_angles < 0 || options.start_check_angles > kMaxStartCheckAngles) {
    return "pipeline: start_check_angles must be in [0, " + std::to_string(kMaxStartCheckAngles) +
           "], got " + std::to_string(options.start_check_angles);
  }
  if (!(options.start_check_s >= 5.0 && options.start_check_s <= 60.0)) {
    return "pipeline: start_check_s must be in [5, 60] s";
  }
  if (options.max_session_stops < 1 || options.max_session_stops > 10) {
    return "pipeline: max_session_stops must be in [1, 10], got " +
           std::to_string(options.max_session_stops);
  }
  return {};
}

double sessionRewardBeta(const PipelineOptions& options) {
  return options.finetune_beta.value_or(options.beta);
}

rl::TrainingOptions modelBasedTrainingOptions(const PipelineOptions& options) {
  rl::TrainingOptions training = options.training;
  training.muscles = options.muscles;
  training.beta = options.beta;
  training.seed = options.seed;
  return training;
}

const char* toString(Stage stage) {
  switch (stage) {
    case Stage::model:
      return "model";
    case Stage::training:
      return "training";
    case Stage::sessions:
      return "sessions";
    case Stage::finetuning:
      return "fine-tuning";
    case Stage::evaluation:
      return "evaluation";
    case Stage::done:
      return "done";
  }
  return "?";
}

const Evaluation* findEvaluation(const PipelineResult& result, const std::string& label) {
  for (const Evaluation& e : result.evaluations) {
    if (e.label == label) return &e;
  }
  return nullptr;
}

std::optional<double> fineTuningGainPercent(const PipelineResult& result,
                                            double min_model_based_rpm) {
  const Evaluation* model_based = findEvaluation(result, "model_based");
  const Evaluation* fine_tuned = findEvaluation(result, "fine_tuned");
  if (!model_based || !fine_tuned || !(model_based->mean_rpm > min_model_based_rpm)) {
    return std::nullopt;
  }
  return 100.0 * (fine_tuned->mean_rpm / model_based->mean_rpm - 1.0);
}

const Evaluation* recommended(const PipelineResult& result) {
  const Evaluation* best = nullptr;
  const bool fine_tuned_ruled_out = result.start_check && !result.start_check->allows_fine_tuned;
  // a start rescue leaves out the model-based pattern the fine-tuned one started better
  const bool model_based_ruled_out = result.start_check && result.start_check->prefers_fine_tuned &&
                                     findEvaluation(result, "fine_tuned") != nullptr;
  for (const Evaluation& e : result.evaluations) {
    if (fine_tuned_ruled_out && e.label == "fine_tuned") continue;
    if (model_based_ruled_out && e.label == "model_based") continue;
    if (!best || e.mean_rpm > best->mean_rpm) best = &e;
  }
  return best;
}

void cadenceStatistics(const session::Recording& recording, double from_s, double* mean_rpm,
                       double* sd_rpm) {
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (const auto& s : recording.samples) {
    if (s.time_s + 1e-9 < from_s) continue;
    sum += s.cadence_rpm;
    sum2 += s.cadence_rpm * s.cadence_rpm;
    ++n;
  }
  *mean_rpm = n > 0 ? sum / n : 0.0;
  *sd_rpm = n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0;
}

rl::TrainingResult trainModelBased(const CyclingModel& model, const PipelineOptions& options) {
  rl::TrainingOptions training = modelBasedTrainingOptions(options);
  training.cancel = options.cancel;
  training.progress = [&](int episode, int max_episodes, double episode_return, double best,
                          double) {
    if (options.on_episode) options.on_episode(episode, max_episodes, episode_return, best);
    report(options, Stage::training, static_cast<double>(episode) / max_episodes,
           "episode " + std::to_string(episode) + ", best test return " +
               std::to_string(static_cast<int>(std::lround(best))));
  };
  return rl::trainModelBasedPattern(model, training);
}

Result<Pattern> modelBasedPattern(const rl::TrainingResult& training) {
  if (training.extracted.pattern.muscles.empty()) {
    return Error{
        "pipeline: the learned policy never stimulates above the threshold, so there "
        "is no model-based pattern (try more episodes or a smaller beta)"};
  }
  Pattern pattern = training.extracted.pattern;
  pattern.name = "model-based";
  return pattern;
}

Result<std::vector<session::PlannedSession>> plannedSessions(const PipelineOptions& options,
                                                             const Pattern& model_based) {
  return session::planSessions(model_based, options.plan);
}

Result<RiddenSession> ridePlannedSession(session::SessionRig& rig, const PipelineOptions& options,
                                         const session::PlannedSession& planned) {
  session::SessionOptions so = options.session;
  so.seconds = planned.seconds;
  so.cancel = options.cancel;
  so.on_sample = options.on_sample;
  const std::string name =
      "session " + std::to_string(planned.ordinal) + ": " + planned.adjustment.name;
  RiddenSession out;
  SessionResult& s = out.session;
  s.plan = planned;
  s.recording = ride(rig, planned.pattern, name, planned.rest_before_s, planned.start_crank_deg,
                     options.stimulation, so, &out.run_ends);
  cadenceStatistics(s.recording, 0.5 * planned.seconds, &s.mean_rpm, &s.sd_rpm);
  s.first_transition = 0;
  if (stoppedForAFault(s.recording) || !out.run_ends.empty()) {
    // kept as stopped early, never a session: no transitions (why: pipeline.h)
    s.stopped_early = out.run_ends.empty() ? "safety stop" : "devices lost";
    if (s.recording.stop_cause == session::StopCause::emergency_stop) {
      s.stopped_early = "emergency stop";
    }
    out.ride_again = out.run_ends.empty();
    return out;
  }
  session::TransitionOptions to = options.transitions;
  to.muscles = options.muscles;
  to.beta = sessionRewardBeta(options);
  out.transitions = session::toTransitions(s.recording, to).transitions;
  s.transitions = static_cast<int>(out.transitions.size());
  return out;
}

StopDecision stopDecision(session::StopCause cause) {
  using session::StopCause;
  switch (cause) {
    case StopCause::none:
    case StopCause::cancelled:
    case StopCause::crank_stall:
      return StopDecision::session;
    case StopCause::stale_crank_data:
    case StopCause::controller_lapse:
    case StopCause::device_fault:
    case StopCause::refused:
      return StopDecision::ride_again;
    case StopCause::emergency_stop:
    case StopCause::lost_device:
      return StopDecision::method_ends;
  }
  return StopDecision::method_ends;  // an unknown cause: the safe way
}

bool stoppedForAFault(const session::Recording& recording) {
  return recording.stopped_by_safety && stopDecision(recording.stop_cause) != StopDecision::session;
}

std::string stoppedSessionText(const SessionResult& stopped) {
  const auto& samples = stopped.recording.samples;
  char at[48];
  std::snprintf(at, sizeof at, " at %.2f s", samples.empty() ? 0.0 : samples.back().time_s);
  return stopped.recording.session + ": stopped by the safety layer (" +
         stopped.recording.stop_reason + ")" + at;
}

Result<FineTuneStep> fineTuneOnSessions(const PipelineOptions& options,
                                        const std::string& model_based_agent,
                                        const std::vector<rl::LegTransition>& transitions) {
  if (transitions.empty()) {
    return Error{"pipeline: the sessions gave no usable transitions (all discarded or stopped)"};
  }
  rl::OfflineFineTuneOptions ft = options.finetune;
  ft.seed = options.seed;
  ft.cancel = options.cancel;
  ft.progress = [&](int step, int steps, const rl::OfflineStepStats&) {
    report(options, Stage::finetuning, static_cast<double>(step) / steps,
           "gradient step " + std::to_string(step) + " of " + std::to_string(steps));
  };
  const int state_dim = 3 + options.muscles;
  auto tuned = rl::fineTuneOffline(model_based_agent, transitions, state_dim, options.muscles, ft);
  if (!tuned) return Error{"pipeline: fine-tuning: " + tuned.error()};
  FineTuneStep out;
  out.finetune = std::move(tuned).value();
  if (out.finetune.cancelled || cancelled(options)) {
    out.finetune.cancelled = true;
    return out;
  }
  // the fine-tuned policy knows the rider's states, not the model's: extract it on the
  // recorded states themselves, with a(t-1) as the rider got it. A self-fed ride (on the
  // model or at the rider's cadence) lets a policy that leans on a(t-1) stretch its own
  // windows; measured over riders 1-10 (CQL.md): -22.5 % (at cadence), -17.2 % (model),
  // -14.7 % (states) at CQL weight 0.5 (the default then)
  auto extracted = rl::fineTunedPatternOnStates(out.finetune.agent, options.muscles, transitions);
  if (!extracted) return Error{"pipeline: " + extracted.error()};
  out.fine_tuned = std::move(extracted).value();
  report(options, Stage::finetuning, 1.0, "fine-tuned pattern extracted");
  return out;
}

std::vector<std::pair<std::string, Pattern>> evaluationCandidates(const PipelineOptions& options,
                                                                  const Pattern& model_based,
                                                                  const Pattern& fine_tuned) {
  std::vector<std::pair<std::string, Pattern>> candidates = {{"model_based", model_based},
                                                             {"fine_tuned", fine_tuned}};
  if (options.emg_pattern) candidates.emplace_back("emg", *options.emg_pattern);
  return candidates;
}

Result<Evaluation> evaluateOnRider(session::SessionRig& rig, const PipelineOptions& options,
                                   const std::string& label, const Pattern& pattern) {
  session::SessionOptions eo = options.session;
  eo.seconds = options.evaluation_s;
  eo.cancel = options.cancel;
  eo.on_sample = options.on_sample;
  Evaluation e;
  e.label = label;
  e.pattern = pattern;
  std::string run_ends;
  e.recording = ride(rig, e.pattern, "evaluation: " + e.label, options.evaluation_rest_s,
                     options.evaluation_start_crank_deg, options.stimulation, eo, &run_ends);
  if (!run_ends.empty()) return Error{run_ends};
  cadenceStatistics(e.recording, kEvaluationStartUpS, &e.mean_rpm, &e.sd_rpm);
  return e;
}

bool startCheckApplies(const PipelineOptions& options, const Pattern& fine_tuned) {
  return options.start_check_angles > 0 && !fine_tuned.muscles.empty();
}

Result<StartCheck> runStartCheck(session::SessionRig& rig, const PipelineOptions& options,
                                 const Pattern& model_based, const Pattern& fine_tuned) {
  StartCheck check;
  check.ride_s = options.start_check_s;
  check.start_deg = checkStartAngles(options.start_check_angles);
  for (const double deg : check.start_deg) {
    PipelineOptions at = options;
    at.evaluation_start_crank_deg = deg;
    at.evaluation_s = options.start_check_s;
    auto mb = evaluateOnRider(rig, at, "check model_based", model_based);
    if (!mb) return Error{mb.error()};
    auto ft = evaluateOnRider(rig, at, "check fine_tuned", fine_tuned);
    if (!ft) return Error{ft.error()};
    Evaluation mb_ride = std::move(mb).value(), ft_ride = std::move(ft).value();
    // named for the history; the name does not change the ride
    const std::string from = "start check from " + std::to_string(std::lround(deg)) + " deg: ";
    mb_ride.recording.session = from + "model_based";
    ft_ride.recording.session = from + "fine_tuned";
    check.model_based_rpm.push_back(mb_ride.mean_rpm);
    check.fine_tuned_rpm.push_back(ft_ride.mean_rpm);
    check.model_based_rides.push_back(std::move(mb_ride.recording));
    check.fine_tuned_rides.push_back(std::move(ft_ride.recording));
  }
  judgeStartCheck(&check);
  return check;
}

Result<PipelineResult> runPipeline(const CyclingModel& model, session::SessionRig& rig,
                                   const PipelineOptions& options) {
  if (const std::string problem = validatePipelineOptions(options); !problem.empty()) {
    return Error{problem};
  }
  const auto total_t0 = Clock::now();
  PipelineResult out;
  out.rig = rig.describe();

  // 1. model-based pattern
  auto t0 = Clock::now();
  out.training = trainModelBased(model, options);
  out.timings.train_s = secondsSince(t0);
  if (out.training.cancelled || cancelled(options)) {
    out.cancelled = true;
    return out;
  }
  report(options, Stage::training, 1.0, "model-based pattern learned");
  auto rest = runRiderStages(rig, options, std::move(out.training));
  if (!rest) return rest;
  PipelineResult done = std::move(rest).value();
  done.timings.train_s = out.timings.train_s;
  done.timings.total_s = secondsSince(total_t0);
  return done;
}

Result<PipelineResult> runRiderStages(session::SessionRig& rig, const PipelineOptions& options,
                                      rl::TrainingResult training) {
  if (const std::string problem = validatePipelineOptions(options); !problem.empty()) {
    return Error{problem};
  }
  auto model_based = modelBasedPattern(training);
  if (!model_based) return Error{model_based.error()};
  const auto total_t0 = Clock::now();
  PipelineResult out;
  out.rig = rig.describe();
  out.training = std::move(training);
  out.model_based = std::move(model_based).value();
  // 2. ten sessions
  auto t0 = Clock::now();
  const auto plan = plannedSessions(options, out.model_based);
  if (!plan) return Error{plan.error()};
  for (const session::PlannedSession& planned : plan.value()) {
    // a ride the safety layer stopped is kept apart and the same session ridden again
    // (pipeline.h, RiddenSession), at most max_session_stops times in a row
    int stops = 0;
    std::optional<RiddenSession> complete;
    while (!complete) {
      if (cancelled(options)) {
        out.cancelled = true;
        return out;
      }
      auto ridden = ridePlannedSession(rig, options, planned);
      if (!ridden) return Error{ridden.error()};
      if (!ridden->run_ends.empty()) return Error{ridden->run_ends};
      if (cancelled(options)) {
        out.cancelled = true;
        return out;
      }
      if (!ridden->ride_again) {
        complete = std::move(ridden).value();
        break;
      }
      const std::string text = stoppedSessionText(ridden->session);
      out.stopped_sessions.push_back(std::move(ridden->session));
      if (++stops >= options.max_session_stops) {
        return Error{text + "; stopped " + std::to_string(stops) +
                     " times in a row, the method ends here: check the rider and the rig"};
      }
      report(options, Stage::sessions, (planned.ordinal - 1) / static_cast<double>(plan->size()),
             text + "; riding it again");
    }
    RiddenSession done = std::move(*complete);
    SessionResult& s = done.session;
    s.first_transition = out.transitions.size();
    out.transitions.insert(out.transitions.end(), done.transitions.begin(), done.transitions.end());
    report(options, Stage::sessions, planned.ordinal / static_cast<double>(plan->size()),
           s.recording.session + ": " + std::to_string(static_cast<int>(std::lround(s.mean_rpm))) +
               " RPM");
    out.sessions.push_back(std::move(s));
  }
  out.timings.sessions_s = secondsSince(t0);

  // 3. offline fine-tuning from the model-based agent, then the same extraction
  t0 = Clock::now();
  auto tuned = fineTuneOnSessions(options, out.training.agent, out.transitions);
  if (!tuned) return Error{tuned.error()};
  FineTuneStep step = std::move(tuned).value();
  out.finetune = std::move(step.finetune);
  if (out.finetune.cancelled) {
    out.cancelled = true;
    return out;
  }
  out.fine_tuned = std::move(step.fine_tuned);
  out.timings.finetune_s = secondsSince(t0);

  // 4. 30-s evaluations on an equally rested rider
  t0 = Clock::now();
  const auto candidates = evaluationCandidates(options, out.model_based, out.fine_tuned.pattern);
  for (size_t k = 0; k < candidates.size(); ++k) {
    if (cancelled(options)) {
      out.cancelled = true;
      return out;
    }
    auto e = evaluateOnRider(rig, options, candidates[k].first, candidates[k].second);
    if (!e) return Error{e.error()};
    report(options, Stage::evaluation,
           static_cast<double>(k + 1) / static_cast<double>(candidates.size()),
           e->label + ": " + std::to_string(e->mean_rpm) + " RPM");
    out.evaluations.push_back(std::move(e).value());
  }
  // 5. the start check, before the fine-tuned pattern may be recommended
  if (startCheckApplies(options, out.fine_tuned.pattern)) {
    if (cancelled(options)) {
      out.cancelled = true;
      return out;
    }
    auto check = runStartCheck(rig, options, out.model_based, out.fine_tuned.pattern);
    if (!check) return Error{check.error()};
    if (cancelled(options)) {
      out.cancelled = true;
      return out;
    }
    report(options, Stage::evaluation, 1.0, describeStartCheck(check.value()));
    out.start_check = std::move(check).value();
  }
  out.timings.evaluation_s = secondsSince(t0);
  out.timings.total_s = secondsSince(total_t0);
  report(options, Stage::done, 1.0, "done");
  return out;
}

}  // namespace fes::pipeline
