#include "project/training_summary.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace fes::project {

namespace {

using Json = nlohmann::ordered_json;

// JSON has no NaN or infinity: those are stored as strings and read back exactly
Json number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
double numberOf(const Json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::quiet_NaN();
  }
  return j.get<double>();
}
Json numbers(const std::vector<double>& values) {
  Json a = Json::array();
  for (const double v : values) a.push_back(number(v));
  return a;
}
std::vector<double> numbersOf(const Json& j) {
  std::vector<double> out;
  for (const Json& v : j) out.push_back(numberOf(v));
  return out;
}

Json scoreJson(const PatternScore& s) {
  Json per_start = Json::array();
  for (const SimulationSummary& r : s.per_start) {
    per_start.push_back({number(r.mean_rpm), number(r.sd_rpm), number(r.revolutions),
                         number(r.max_loop_error_m), number(r.final_rpm), number(r.seconds)});
  }
  return {{"mean_rpm", number(s.mean_rpm)},
          {"rides_cycling", s.rides_cycling},
          {"rides", s.rides},
          {"per_start", per_start}};
}
PatternScore scoreOf(const Json& j) {
  PatternScore s;
  s.mean_rpm = numberOf(j.at("mean_rpm"));
  s.rides_cycling = j.at("rides_cycling").get<int>();
  s.rides = j.at("rides").get<int>();
  for (const Json& r : j.at("per_start")) {
    s.per_start.push_back({numberOf(r.at(0)), numberOf(r.at(1)), numberOf(r.at(2)),
                           numberOf(r.at(3)), numberOf(r.at(4)), numberOf(r.at(5))});
  }
  return s;
}

Json curveJson(const rl::PolicyCurve& c) {
  Json intensity = Json::array();
  for (const auto& muscle : c.intensity) intensity.push_back(numbers(muscle));
  return {{"bins", c.bins},
          {"intensity", intensity},
          {"steady_rpm", number(c.steady_rpm)},
          {"revolutions", c.revolutions}};
}
rl::PolicyCurve curveOf(const Json& j) {
  rl::PolicyCurve c;
  c.bins = j.at("bins").get<int>();
  const Json& intensity = j.at("intensity");
  for (std::size_t m = 0; m < c.intensity.size() && m < intensity.size(); ++m) {
    c.intensity[m] = numbersOf(intensity[m]);
  }
  c.steady_rpm = numberOf(j.at("steady_rpm"));
  c.revolutions = j.at("revolutions").get<int>();
  return c;
}

// the extraction's curve and flags (its pattern is a patterns row, or `pattern` when kept)
Json extractionJson(const rl::ExtractedPattern& e, bool with_pattern) {
  Json j = {{"curve", curveJson(e.curve)},
            {"steady", e.steady},
            {"start_gap_closed_deg", number(e.start_gap_closed_deg)}};
  if (with_pattern) j["pattern"] = Json::parse(toJson(e.pattern));
  return j;
}
Result<bool> extractionOf(const Json& j, const std::string& where, rl::ExtractedPattern* e) {
  e->curve = curveOf(j.at("curve"));
  e->steady = j.at("steady").get<bool>();
  e->start_gap_closed_deg = numberOf(j.at("start_gap_closed_deg"));
  if (j.contains("pattern")) {
    auto pattern = parsePattern(j.at("pattern").dump(), where + ": extracted pattern");
    if (!pattern) return Error{pattern.error()};
    e->pattern = std::move(pattern).value();
  }
  return true;
}

}  // namespace

std::string sacSummaryJson(const rl::TrainingResult& t) {
  Json learners = Json::array();
  for (const auto& l : t.learners) {
    learners.push_back({{"seed", l.seed},
                        {"cadence_scaled", l.cadence_scaled},
                        {"episodes", l.episodes},
                        {"selected_episode", l.selected_episode},
                        {"selected_score", scoreJson(l.selected_score)},
                        {"wall_s", number(l.wall_s)}});
  }
  // the extracted pattern is kept here as the policy gave it (the patterns row is the
  // model-based pattern, renamed); an empty one cannot be a patterns row at all
  const Json j = {{"episodes", t.episodes},
                  {"plateau_episode", t.plateau_episode},
                  {"selected_episode", t.selected_episode},
                  {"episode_returns", numbers(t.episode_returns)},
                  {"test_episodes", t.test_episodes},
                  {"test_returns", numbers(t.test_returns)},
                  {"wall_s", number(t.wall_s)},
                  {"simulation_s", number(t.simulation_s)},
                  {"update_s", number(t.update_s)},
                  {"extracted", extractionJson(t.extracted, true)},
                  {"selected_score", scoreJson(t.selected_score)},
                  {"learners", learners},
                  {"kept_learner", t.kept_learner}};
  return j.dump();
}

Result<rl::TrainingResult> sacSummaryFromJson(const std::string& text, const std::string& where) {
  rl::TrainingResult t;
  try {
    const Json j = Json::parse(text);
    t.episodes = j.at("episodes").get<int>();
    t.plateau_episode = j.at("plateau_episode").get<int>();
    t.selected_episode = j.at("selected_episode").get<int>();
    t.episode_returns = numbersOf(j.at("episode_returns"));
    t.test_episodes = j.at("test_episodes").get<std::vector<int>>();
    t.test_returns = numbersOf(j.at("test_returns"));
    t.wall_s = numberOf(j.at("wall_s"));
    t.simulation_s = numberOf(j.at("simulation_s"));
    t.update_s = numberOf(j.at("update_s"));
    if (auto ok = extractionOf(j.at("extracted"), where, &t.extracted); !ok) {
      return Error{ok.error()};
    }
    t.selected_score = scoreOf(j.at("selected_score"));
    for (const Json& l : j.at("learners")) {
      rl::TrainingResult::Learner learner;
      learner.seed = l.at("seed").get<std::uint64_t>();
      learner.cadence_scaled = l.at("cadence_scaled").get<bool>();
      learner.episodes = l.at("episodes").get<int>();
      learner.selected_episode = l.at("selected_episode").get<int>();
      learner.selected_score = scoreOf(l.at("selected_score"));
      learner.wall_s = numberOf(l.at("wall_s"));
      t.learners.push_back(learner);
    }
    t.kept_learner = j.at("kept_learner").get<int>();
  } catch (const std::exception& e) {
    return Error{where + ": SAC summary: " + e.what()};
  }
  return t;
}

std::string cqlSummaryJson(const rl::OfflineFineTuneResult& f, const rl::ExtractedPattern& e) {
  Json stats = Json::array();
  for (const rl::OfflineStepStats& s : f.stats) {
    stats.push_back({s.step, number(s.critic_loss), number(s.actor_loss), number(s.alpha),
                     number(s.q_data), number(s.q_uniform), number(s.q_policy), number(s.gap)});
  }
  const Json j = {{"steps", f.steps},
                  {"wall_s", number(f.wall_s)},
                  {"stats", stats},
                  {"fine_tuned", extractionJson(e, false)}};
  return j.dump();
}

Result<bool> cqlSummaryFromJson(const std::string& text, const std::string& where,
                                rl::OfflineFineTuneResult* f, rl::ExtractedPattern* e) {
  try {
    const Json j = Json::parse(text);
    f->steps = j.at("steps").get<int>();
    f->wall_s = numberOf(j.at("wall_s"));
    f->stats.clear();
    for (const Json& s : j.at("stats")) {
      f->stats.push_back({s.at(0).get<int>(), numberOf(s.at(1)), numberOf(s.at(2)),
                          numberOf(s.at(3)), numberOf(s.at(4)), numberOf(s.at(5)),
                          numberOf(s.at(6)), numberOf(s.at(7))});
    }
    return extractionOf(j.at("fine_tuned"), where, e);
  } catch (const std::exception& ex) {
    return Error{where + ": CQL summary: " + ex.what()};
  }
}

}  // namespace fes::project
