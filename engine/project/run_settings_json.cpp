#include "project/run_settings_json.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "pipeline/run_settings.h"

namespace fes::project {

namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kRunFormat = "fescycle.run-settings/1";

// JSON has no NaN: a NaN setting (e.g. an unset SAC target entropy) is stored as null
Json number(double v) { return std::isnan(v) ? Json(nullptr) : Json(v); }
double numberOf(const Json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

// The resumable settings, flat, in a fixed order (firstSettingDifference walks them).
Json runObject(const RunSettings& s) {
  const pipeline::PipelineOptions& o = s.options;
  const rl::TrainingOptions& t = o.training;
  Json j;
  j["format"] = kRunFormat;
  j["label"] = s.label;
  j["rig"] = s.rig_spec;
  j["muscles"] = o.muscles;
  j["beta"] = o.beta;
  j["finetune_beta"] = o.finetune_beta ? Json(*o.finetune_beta) : Json(nullptr);
  j["seed"] = o.seed;
  j["max_episodes"] = t.max_episodes;
  j["min_episodes"] = t.min_episodes;
  j["test_every"] = t.test_every;
  j["plateau_tests"] = t.plateau_tests;
  j["plateau_tolerance"] = t.plateau_tolerance;
  j["test_starts"] = t.test_starts;
  j["random_episodes"] = t.random_episodes;
  j["updates_per_episode"] = t.updates_per_episode;
  j["noise_exponent"] = t.noise_exponent;
  j["target_entropy_per_muscle"] = t.target_entropy_per_muscle;
  j["cadence_input"] = rl::cadenceInputName(t.cadence_input);
  j["candidate_fraction"] = t.candidate_fraction;
  j["selection_start_angles"] = t.selection.start_angles;
  j["selection_seconds"] = t.selection.seconds;
  j["selection_min_revolutions"] = t.selection.min_revolutions;
  j["screen_starts"] = t.screen_starts;
  j["screen_margin_rpm"] = t.screen_margin_rpm;
  j["learners"] = t.learners;
  j["sac_hidden"] = t.sac.hidden;
  j["sac_gamma"] = t.sac.gamma;
  j["sac_tau"] = t.sac.tau;
  j["sac_actor_lr"] = t.sac.actor_lr;
  j["sac_critic_lr"] = t.sac.critic_lr;
  j["sac_alpha_lr"] = t.sac.alpha_lr;
  j["sac_batch_size"] = t.sac.batch_size;
  j["sac_initial_alpha"] = t.sac.initial_alpha;
  j["sac_target_entropy"] = number(t.sac.target_entropy);
  j["sac_actor_interval"] = t.sac.actor_interval;
  j["sessions"] = o.plan.sessions;
  j["session_s"] = o.plan.seconds;
  j["rest_between_sessions_s"] = o.plan.rest_s;
  j["update_period_s"] = o.session.update_period_s;
  j["assisted_start"] = o.session.assisted_start;
  j["assist_torque_Nm"] = o.session.assist_torque_Nm;
  j["assist_s"] = o.session.assist_s;
  j["start_up_deg"] = o.session.start_up_deg;
  j["transition_step_s"] = o.transitions.step_s;
  j["discard_assisted"] = o.transitions.discard_assisted;
  j["discard_start_up"] = o.transitions.discard_start_up;
  j["finetune_steps"] = o.finetune.gradient_steps;
  j["return_steps"] = o.finetune.return_steps;
  j["cql_weight"] = o.finetune.cql.weight;
  j["cql_samples"] = o.finetune.cql.samples;
  j["cql_temperature"] = o.finetune.cql.temperature;
  j["max_current_mA"] = o.stimulation.max_current_mA;
  j["pulse_width_us"] = o.stimulation.pulse_width_us;
  j["frequency_Hz"] = o.stimulation.frequency_Hz;
  j["evaluation_s"] = o.evaluation_s;
  j["evaluation_rest_s"] = o.evaluation_rest_s;
  j["evaluation_start_crank_deg"] = o.evaluation_start_crank_deg;
  j["start_check_angles"] = o.start_check_angles;
  j["start_check_s"] = o.start_check_s;
  j["emg_pattern"] = o.emg_pattern ? Json::parse(toJson(*o.emg_pattern)) : Json(nullptr);
  // schema 3, only when set (a run without an approved base is stored as before)
  if (s.base_pattern_id) j["base_pattern_id"] = *s.base_pattern_id;
  if (s.base_approval_id) j["base_approval_id"] = *s.base_approval_id;
  return j;
}

}  // namespace

std::string runSettingsToJson(const RunSettings& settings) {
  Json j = Json::parse(pipeline::runSettingsJson(settings.options));
  j["run"] = runObject(settings);
  return j.dump();
}

Result<RunSettings> runSettingsFromJson(const std::string& text, const std::string& where) {
  RunSettings s;
  std::string field = "run";
  try {
    const Json doc = Json::parse(text);
    const Json& j = doc.at("run");
    if (j.at("format") != kRunFormat) {
      return Error{where + ": settings: format " + j.at("format").dump() + ", expected " +
                   kRunFormat};
    }
    auto get = [&](const char* key) -> const Json& {
      field = key;
      return j.at(key);
    };
    pipeline::PipelineOptions& o = s.options;
    rl::TrainingOptions& t = o.training;
    s.label = get("label").get<std::string>();
    s.rig_spec = get("rig").get<std::string>();
    o.muscles = get("muscles").get<int>();
    o.beta = get("beta").get<double>();
    if (!get("finetune_beta").is_null()) o.finetune_beta = get("finetune_beta").get<double>();
    o.seed = get("seed").get<std::uint64_t>();
    t.max_episodes = get("max_episodes").get<int>();
    t.min_episodes = get("min_episodes").get<int>();
    t.test_every = get("test_every").get<int>();
    t.plateau_tests = get("plateau_tests").get<int>();
    t.plateau_tolerance = get("plateau_tolerance").get<double>();
    t.test_starts = get("test_starts").get<int>();
    t.random_episodes = get("random_episodes").get<int>();
    t.updates_per_episode = get("updates_per_episode").get<int>();
    t.noise_exponent = get("noise_exponent").get<double>();
    t.target_entropy_per_muscle = get("target_entropy_per_muscle").get<double>();
    const auto cadence = rl::parseCadenceInput(get("cadence_input").get<std::string>());
    if (!cadence) return Error{where + ": settings: unknown cadence_input"};
    t.cadence_input = *cadence;
    t.candidate_fraction = get("candidate_fraction").get<double>();
    t.selection.start_angles = get("selection_start_angles").get<int>();
    t.selection.seconds = get("selection_seconds").get<double>();
    t.selection.min_revolutions = get("selection_min_revolutions").get<double>();
    t.screen_starts = get("screen_starts").get<int>();
    t.screen_margin_rpm = get("screen_margin_rpm").get<double>();
    t.learners = get("learners").get<int>();
    t.sac.hidden = get("sac_hidden").get<int>();
    t.sac.gamma = get("sac_gamma").get<double>();
    t.sac.tau = get("sac_tau").get<double>();
    t.sac.actor_lr = get("sac_actor_lr").get<double>();
    t.sac.critic_lr = get("sac_critic_lr").get<double>();
    t.sac.alpha_lr = get("sac_alpha_lr").get<double>();
    t.sac.batch_size = get("sac_batch_size").get<int>();
    t.sac.initial_alpha = get("sac_initial_alpha").get<double>();
    t.sac.target_entropy = numberOf(get("sac_target_entropy"));
    // absent in projects from before the delayed actor: their SAC stepped it every update
    t.sac.actor_interval =
        j.contains("sac_actor_interval") ? get("sac_actor_interval").get<int>() : 1;
    o.plan.sessions = get("sessions").get<int>();
    o.plan.seconds = get("session_s").get<double>();
    o.plan.rest_s = get("rest_between_sessions_s").get<double>();
    o.session.update_period_s = get("update_period_s").get<double>();
    o.session.assisted_start = get("assisted_start").get<bool>();
    o.session.assist_torque_Nm = get("assist_torque_Nm").get<double>();
    o.session.assist_s = get("assist_s").get<double>();
    o.session.start_up_deg = get("start_up_deg").get<double>();
    o.transitions.step_s = get("transition_step_s").get<double>();
    o.transitions.discard_assisted = get("discard_assisted").get<bool>();
    o.transitions.discard_start_up = get("discard_start_up").get<bool>();
    o.finetune.gradient_steps = get("finetune_steps").get<int>();
    o.finetune.return_steps = get("return_steps").get<int>();
    o.finetune.cql.weight = get("cql_weight").get<double>();
    o.finetune.cql.samples = get("cql_samples").get<int>();
    o.finetune.cql.temperature = get("cql_temperature").get<double>();
    o.stimulation.max_current_mA =
        get("max_current_mA").get<std::array<double, session::kStimulationChannels>>();
    o.stimulation.pulse_width_us = get("pulse_width_us").get<double>();
    o.stimulation.frequency_Hz = get("frequency_Hz").get<double>();
    o.evaluation_s = get("evaluation_s").get<double>();
    o.evaluation_rest_s = get("evaluation_rest_s").get<double>();
    o.evaluation_start_crank_deg = get("evaluation_start_crank_deg").get<double>();
    // absent in projects from before the start check: their evaluation rode none
    o.start_check_angles =
        j.contains("start_check_angles") ? get("start_check_angles").get<int>() : 0;
    o.start_check_s = j.contains("start_check_s") ? get("start_check_s").get<double>() : 10.0;
    if (!get("emg_pattern").is_null()) {
      auto pattern = parsePattern(get("emg_pattern").dump(), where + ": settings: emg_pattern");
      if (!pattern) return Error{pattern.error()};
      o.emg_pattern = std::move(pattern).value();
    }
    if (j.contains("base_pattern_id"))
      s.base_pattern_id = get("base_pattern_id").get<store::RowId>();
    if (j.contains("base_approval_id")) {
      s.base_approval_id = get("base_approval_id").get<store::RowId>();
    }
  } catch (const std::exception& e) {
    return Error{where + ": settings: " + field + ": " + e.what()};
  }
  return s;
}

std::string SettingDifference::text() const {
  return field + ": " + stored + " in the project, " + given + " given";
}

std::vector<SettingDifference> settingDifferences(const RunSettings& stored,
                                                  const RunSettings& given) {
  const Json a = runObject(stored), b = runObject(given);
  std::vector<SettingDifference> out;
  auto value = [](const Json& j, const std::string& key) {
    return j.contains(key) ? j.at(key) : Json(nullptr);
  };
  for (auto it = a.begin(); it != a.end(); ++it) {
    const Json other = value(b, it.key());
    if (it.value() != other) out.push_back({it.key(), it.value().dump(), other.dump()});
  }
  // the optional keys only the given settings have (the approved base)
  for (auto it = b.begin(); it != b.end(); ++it) {
    if (!a.contains(it.key())) out.push_back({it.key(), "null", it.value().dump()});
  }
  return out;
}

std::string firstSettingDifference(const RunSettings& stored, const RunSettings& given) {
  for (const SettingDifference& d : settingDifferences(stored, given)) {
    if (d.field == "label") continue;  // who started it, not how the method runs
    // the approved base comes from the project when the run starts, not from the caller
    if (d.field == "base_pattern_id" || d.field == "base_approval_id") continue;
    return d.text();
  }
  return {};
}

StageId settingFixedBy(const std::string& field) {
  static const std::set<std::string> kTraining = {"muscles",
                                                  "beta",
                                                  "seed",
                                                  "max_episodes",
                                                  "min_episodes",
                                                  "test_every",
                                                  "plateau_tests",
                                                  "plateau_tolerance",
                                                  "test_starts",
                                                  "random_episodes",
                                                  "updates_per_episode",
                                                  "noise_exponent",
                                                  "target_entropy_per_muscle",
                                                  "cadence_input",
                                                  "candidate_fraction",
                                                  "selection_start_angles",
                                                  "selection_seconds",
                                                  "selection_min_revolutions",
                                                  "screen_starts",
                                                  "screen_margin_rpm",
                                                  "learners",
                                                  "sac_hidden",
                                                  "sac_gamma",
                                                  "sac_tau",
                                                  "sac_actor_lr",
                                                  "sac_critic_lr",
                                                  "sac_alpha_lr",
                                                  "sac_batch_size",
                                                  "sac_initial_alpha",
                                                  "sac_target_entropy",
                                                  "sac_actor_interval"};
  static const std::set<std::string> kSession = {"rig",
                                                 "max_current_mA",
                                                 "pulse_width_us",
                                                 "frequency_Hz",
                                                 "sessions",
                                                 "session_s",
                                                 "rest_between_sessions_s",
                                                 "update_period_s",
                                                 "assisted_start",
                                                 "assist_torque_Nm",
                                                 "assist_s",
                                                 "start_up_deg",
                                                 "transition_step_s",
                                                 "discard_assisted",
                                                 "discard_start_up"};
  static const std::set<std::string> kFineTuning = {"finetune_beta", "finetune_steps",
                                                    "return_steps",  "cql_weight",
                                                    "cql_samples",   "cql_temperature"};
  static const std::set<std::string> kEvaluation = {
      "evaluation_s", "evaluation_rest_s",  "evaluation_start_crank_deg",
      "emg_pattern",  "start_check_angles", "start_check_s"};
  if (field == "label") return StageId::done;
  if (kTraining.count(field)) return StageId::training;
  if (kSession.count(field)) return StageId::session;
  if (kFineTuning.count(field)) return StageId::finetuning;
  if (kEvaluation.count(field)) return StageId::evaluation;
  return StageId::measure;  // the approved base, the format: fixed when the run starts
}

}  // namespace fes::project
