#include "pipeline/report.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "pipeline/run_settings.h"

namespace fes::pipeline {

namespace {

using Json = nlohmann::ordered_json;

Json patternJson(const Pattern& p) { return Json::parse(toJson(p)); }

// JSON has no NaN/inf; a non-finite number would be a bug, so it is reported as null.
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json evaluationJson(const Evaluation& e) {
  return {
      {"pattern", patternJson(e.pattern)},
      {"mean_rpm", number(e.mean_rpm)},
      {"sd_rpm", number(e.sd_rpm)},
      {"seconds", number(e.recording.samples.empty() ? 0.0 : e.recording.samples.back().time_s)},
      {"stopped_by_safety", e.recording.stopped_by_safety}};
}

}  // namespace

std::string reportJson(const PipelineResult& r, const ReportContext& c) {
  Json j;
  j["format"] = kReportFormat;
  j["fescycle_version"] = c.version;
  j["setup"] = {{"name", c.setup.name}, {"source", c.setup_source}};
  j["rider"] = {{"spec", c.rider_spec}, {"description", r.rig}};
  j["settings"] = Json::parse(runSettingsJson(c.options));
  const Evaluation* model_based = findEvaluation(r, "model_based");
  const Evaluation* fine_tuned = findEvaluation(r, "fine_tuned");
  const Evaluation* emg = findEvaluation(r, "emg");
  Json mb = model_based ? evaluationJson(*model_based) : Json::object();
  if (!model_based) mb["pattern"] = patternJson(r.model_based);
  mb["on_model"] = {{"mean_rpm", number(r.training.selected_score.mean_rpm)},
                    {"starts_cycling", r.training.selected_score.rides_cycling},
                    {"starts", r.training.selected_score.rides}};
  j["model_based"] = mb;
  Json ft = fine_tuned ? evaluationJson(*fine_tuned) : Json::object();
  if (!fine_tuned) ft["pattern"] = patternJson(r.fine_tuned.pattern);
  if (const auto gain = fineTuningGainPercent(r)) ft["gain_percent"] = number(*gain);
  ft["extraction_steady"] = r.fine_tuned.steady;
  j["fine_tuned"] = ft;
  if (emg) j["emg"] = evaluationJson(*emg);
  // the start check (start_check.h): its rides' cadences and whether it ruled the
  // fine-tuned pattern out of the recommendation
  if (r.start_check) {
    const StartCheck& sc = *r.start_check;
    Json rides = Json::array();
    for (size_t k = 0; k < sc.start_deg.size(); ++k) {
      rides.push_back({{"start_crank_deg", number(sc.start_deg[k])},
                       {"model_based_rpm", number(sc.model_based_rpm[k])},
                       {"fine_tuned_rpm", number(sc.fine_tuned_rpm[k])}});
    }
    j["start_check"] = {{"ride_s", number(sc.ride_s)},
                        {"rides", rides},
                        {"spread_rpm", number(sc.comparison.spread_rpm)},
                        {"new_start_failures", sc.comparison.new_start_failures},
                        {"fine_tuned_may_be_recommended", sc.allows_fine_tuned},
                        {"fine_tuned_rescues_starts", sc.prefers_fine_tuned},
                        {"verdict", describeStartCheck(sc)}};
  }
  // what the evaluations favour, leaving out a fine-tuned pattern the start check ruled
  // out; the therapist approves a pattern, this only informs
  if (const Evaluation* best = recommended(r)) {
    j["recommended"] = {{"label", best->label}, {"mean_rpm", number(best->mean_rpm)}};
  }
  j["training"] = {{"episodes", r.training.episodes},
                   {"plateau_episode", r.training.plateau_episode},
                   {"selected_episode", r.training.selected_episode},
                   {"test_episodes", r.training.test_episodes},
                   {"test_returns", r.training.test_returns},
                   {"episode_returns", r.training.episode_returns}};
  Json sessions = Json::array();
  for (size_t k = 0; k < r.sessions.size(); ++k) {
    const SessionResult& s = r.sessions[k];
    Json sj = {{"ordinal", s.plan.ordinal},
               {"adjustment", s.plan.adjustment.name},
               {"pattern", patternJson(s.plan.pattern)},
               {"start_crank_deg", number(s.plan.start_crank_deg)},
               {"rest_before_s", number(s.plan.rest_before_s)},
               {"mean_rpm", number(s.mean_rpm)},
               {"sd_rpm", number(s.sd_rpm)},
               {"samples", s.recording.samples.size()},
               {"transitions", s.transitions},
               {"stopped_by_safety", s.recording.stopped_by_safety}};
    if (s.recording.stopped_by_safety) sj["stop_reason"] = s.recording.stop_reason;
    if (k < c.session_recordings.size()) sj["recording"] = c.session_recordings[k];
    sessions.push_back(sj);
  }
  j["sessions"] = sessions;
  // the rides cut short: kept in the history, not sessions, no transitions (pipeline.h)
  Json stopped = Json::array();
  for (const SessionResult& s : r.stopped_sessions) {
    const auto& samples = s.recording.samples;
    stopped.push_back({{"ordinal", s.plan.ordinal},
                       {"adjustment", s.plan.adjustment.name},
                       {"cause", s.stopped_early},
                       {"stop_reason", s.recording.stop_reason},
                       {"samples", samples.size()},
                       {"stopped_at_s", number(samples.empty() ? 0.0 : samples.back().time_s)}});
  }
  j["stopped_sessions"] = stopped;
  j["transitions"] = r.transitions.size();
  Json finetune = {{"steps", r.finetune.steps}, {"wall_s", number(r.finetune.wall_s)}};
  if (!r.finetune.stats.empty()) {
    const rl::OfflineStepStats& last = r.finetune.stats.back();
    finetune["final"] = {{"critic_loss", number(last.critic_loss)},
                         {"q_data", number(last.q_data)},
                         {"q_uniform", number(last.q_uniform)},
                         {"q_policy", number(last.q_policy)},
                         {"conservative_gap", number(last.gap)}};
  }
  j["finetune"] = finetune;
  j["timings_s"] = {{"model", number(c.model_build_s)},
                    {"train", number(r.timings.train_s)},
                    {"sessions", number(r.timings.sessions_s)},
                    {"finetune", number(r.timings.finetune_s)},
                    {"evaluation", number(r.timings.evaluation_s)},
                    {"total", number(r.timings.total_s + c.model_build_s)}};
  Json files = Json::object();
  for (const auto& [role, path] : c.files) files[role] = path;
  j["files"] = files;
  return j.dump(2) + "\n";
}

}  // namespace fes::pipeline
