#include "study/sim_to_real.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>

#include "study/statistics.h"

namespace fes::study {
namespace {

bool cancelled(const SimToRealOptions& o) { return o.cancel && o.cancel->load(); }

// Rides `rider.spec` through the method from `training`; the study's verdict on it.
Result<StudyRider> rideRider(session::SessionRig& rig, const pipeline::PipelineOptions& method,
                             const rl::TrainingResult& training, const std::string& spec,
                             const SimToRealOptions& options) {
  const int repeats = options.repeats;
  StudyRider rider;
  rider.spec = spec;
  rider.group = riderGroupOf(spec);
  rider.seed = method.seed;
  rider.description = rig.describe();
  auto r = pipeline::runRiderStages(rig, method, training);
  if (!r) {
    // e.g. a rider no session moved, so no transitions: a result of the study
    rider.error = r.error();
    return rider;
  }
  rider.fine_tuned = r->fine_tuned.pattern;
  rider.transitions = r->transitions.size();
  for (const pipeline::SessionResult& s : r->sessions) {
    rider.sessions.push_back(
        {s.plan.adjustment.name, s.plan.start_crank_deg, s.mean_rpm, s.plan.pattern});
  }
  rider.timings = r->timings;
  const pipeline::Evaluation* mb = pipeline::findEvaluation(r.value(), "model_based");
  const pipeline::Evaluation* ft = pipeline::findEvaluation(r.value(), "fine_tuned");
  if (!mb || !ft) return Error{"rider " + spec + ": the method returned no evaluations"};
  if (options.start_check) {
    // the method's own start check (runRiderStages, after the 0-deg evaluations), with
    // the study's angles and ride length
    if (!r->start_check) {
      // no fine-tuned pattern to check (it never stimulates): the rider keeps the other
      rider.delivered_fine_tuned = false;
    } else {
      rider.check_start_deg = r->start_check->start_deg;
      rider.check_model_based_rpm = r->start_check->model_based_rpm;
      rider.check_fine_tuned_rpm = r->start_check->fine_tuned_rpm;
      // the study's own delivery rule on the check rides (no loss, cadence included)
      rider.delivered_fine_tuned =
          startCheckDeliversFineTuned(rider.check_model_based_rpm, rider.check_fine_tuned_rpm);
    }
  }
  rider.start_deg = evaluationStartAngles(repeats);
  // the method's own evaluations are the first start angle's
  rider.model_based_rpm = {mb->mean_rpm};
  rider.model_based_sd_rpm = {mb->sd_rpm};
  rider.fine_tuned_rpm = {ft->mean_rpm};
  rider.fine_tuned_sd_rpm = {ft->sd_rpm};
  const double reward_beta = pipeline::sessionRewardBeta(method);
  auto rewardOf = [&](const pipeline::Evaluation& e) {
    return rewardRate(e.recording, method.muscles, reward_beta);
  };
  rider.model_based_reward = {rewardOf(*mb)};
  rider.fine_tuned_reward = {rewardOf(*ft)};
  for (size_t k = 1; k < rider.start_deg.size(); ++k) {
    pipeline::PipelineOptions at = method;
    at.evaluation_start_crank_deg = rider.start_deg[k];
    auto e_mb = pipeline::evaluateOnRider(rig, at, "model_based", r->model_based);
    if (!e_mb) return Error{"rider " + spec + ": " + e_mb.error()};
    auto e_ft = pipeline::evaluateOnRider(rig, at, "fine_tuned", r->fine_tuned.pattern);
    if (!e_ft) return Error{"rider " + spec + ": " + e_ft.error()};
    rider.model_based_rpm.push_back(e_mb->mean_rpm);
    rider.model_based_sd_rpm.push_back(e_mb->sd_rpm);
    rider.fine_tuned_rpm.push_back(e_ft->mean_rpm);
    rider.fine_tuned_sd_rpm.push_back(e_ft->sd_rpm);
    rider.model_based_reward.push_back(rewardOf(e_mb.value()));
    rider.fine_tuned_reward.push_back(rewardOf(e_ft.value()));
  }
  rider.fine_tuned_comparison = compareRepeats(rider.model_based_rpm, rider.fine_tuned_rpm);
  // a rider the check kept on the model-based pattern rides exactly its evaluations
  rider.comparison = rider.delivered_fine_tuned
                         ? rider.fine_tuned_comparison
                         : compareRepeats(rider.model_based_rpm, rider.model_based_rpm);
  if (options.ceiling) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Pattern> starts = {r->model_based, r->fine_tuned.pattern};
    starts.insert(starts.end(), options.ceiling_starts.begin(), options.ceiling_starts.end());
    auto c = searchRiderCeiling(rig, method, rider.start_deg, starts, options.ceiling_search);
    if (!c) return Error{"rider " + spec + ": " + c.error()};
    rider.ceiling_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double mb_rpm = rider.comparison.model_based_rpm;
    rider.ceiling_gain_percent =
        pipeline::startsCycling(mb_rpm) ? 100.0 * (c->mean_rpm / mb_rpm - 1.0) : 0.0;
    rider.ceiling = std::move(c).value();
  }
  return rider;
}

}  // namespace

const char* toString(RiderGroup group) {
  switch (group) {
    case RiderGroup::control:
      return "control";
    case RiderGroup::selection:
      return "riders 1-10";
    case RiderGroup::held_out:
      return "held-out";
    case RiderGroup::profile:
      return "profile";
  }
  return "?";
}

RiderGroup riderGroupOf(const std::string& spec) {
  const std::string base = spec.substr(0, spec.rfind(':'));
  if (base == "model") return RiderGroup::control;
  std::uint64_t seed = 0;
  const char* end = base.data() + base.size();
  const auto parsed = std::from_chars(base.data(), end, seed);
  if (base.empty() || parsed.ec != std::errc() || parsed.ptr != end) return RiderGroup::profile;
  return seed >= 1 && seed <= 10 ? RiderGroup::selection : RiderGroup::held_out;
}

std::vector<double> evaluationStartAngles(int repeats) {
  std::vector<double> angles;
  for (int k = 0; k < repeats; ++k) angles.push_back(360.0 * k / repeats);
  return angles;
}

int maxCheckAngles(int repeats) {
  if (repeats < 1) return 0;
  const int most = std::min(kMaxCheckAnglesPerRepeat * repeats, pipeline::kMaxStartCheckAngles);
  return most - most % repeats;
}

int checkAngleCount(const SimToRealOptions& options) {
  return options.check_angles > 0 ? options.check_angles : options.repeats;
}

std::vector<GroupSummary> summarise(const std::vector<StudyRider>& riders,
                                    std::optional<std::uint64_t> seed) {
  std::vector<GroupSummary> out;
  for (const RiderGroup g :
       {RiderGroup::control, RiderGroup::selection, RiderGroup::held_out, RiderGroup::profile}) {
    GroupSummary s;
    s.group = g;
    std::vector<double> gains, spreads, ceiling_gains, delivered_with_ceiling;
    for (const StudyRider& r : riders) {
      if (r.group != g || (seed && r.seed != *seed)) continue;
      ++s.riders;
      if (!r.error.empty()) {
        ++s.without_result;
        gains.push_back(0.0);
        continue;
      }
      gains.push_back(r.comparison.gain_percent);
      spreads.push_back(r.comparison.spread_rpm);
      s.wins += r.comparison.win ? 1 : 0;
      s.losses += r.comparison.loss ? 1 : 0;
      s.not_started += r.comparison.comparable ? 0 : 1;
      s.model_based_start_failures += r.comparison.model_based_start_failures;
      s.fine_tuned_start_failures += r.comparison.fine_tuned_start_failures;
      s.riders_newly_stalled += r.comparison.new_start_failures > 0 ? 1 : 0;
      s.delivered_model_based += r.delivered_fine_tuned ? 0 : 1;
      if (r.ceiling && pipeline::startsCycling(r.comparison.model_based_rpm)) {
        ceiling_gains.push_back(r.ceiling_gain_percent);
        delivered_with_ceiling.push_back(r.comparison.gain_percent);
      }
    }
    if (s.riders == 0) continue;
    s.mean_gain_percent = mean(gains);
    s.median_gain_percent = median(gains);
    s.mean_spread_rpm = mean(spreads);
    s.ceiling_riders = static_cast<int>(ceiling_gains.size());
    s.mean_ceiling_gain_percent = mean(ceiling_gains);
    s.median_ceiling_gain_percent = median(ceiling_gains);
    s.mean_delivered_gain_with_ceiling_percent = mean(delivered_with_ceiling);
    out.push_back(s);
  }
  return out;
}

std::string ceilingStartProblem(const Pattern& start, int muscles) {
  if (std::string p = validatePattern(start, "ceiling start " + start.name); !p.empty()) return p;
  // the search moves the groups the method stimulates, nothing else
  bool same_groups = static_cast<int>(start.muscles.size()) == muscles;
  for (int g = 0; same_groups && g < muscles; ++g) {
    same_groups = start.window(static_cast<MuscleGroup>(g)) != nullptr;
  }
  if (same_groups && start.linked()) return {};
  return "ceiling start " + start.name + " must stimulate the method's " + std::to_string(muscles) +
         " muscle groups, legs linked";
}

Result<SimToRealStudy> runSimToRealStudy(const CyclingModel& model,
                                         const SimToRealOptions& options) {
  if (options.repeats < 1 || options.repeats > kMaxRepeats) {
    return Error{"sim-to-real study: repeats must be in [1, " + std::to_string(kMaxRepeats) +
                 "], got " + std::to_string(options.repeats)};
  }
  if (options.start_check && !(options.check_s >= 5.0 && options.check_s <= 60.0)) {
    return Error{"sim-to-real study: check_s must be in [5, 60] s"};
  }
  const int max_check_angles = maxCheckAngles(options.repeats);
  if (options.check_angles != 0 &&
      (options.check_angles < options.repeats || options.check_angles > max_check_angles ||
       options.check_angles % options.repeats != 0)) {
    return Error{"sim-to-real study: check_angles must be 0 or a multiple of repeats (" +
                 std::to_string(options.repeats) + ") up to " + std::to_string(max_check_angles) +
                 ", got " + std::to_string(options.check_angles)};
  }
  if (options.seeds.empty() || options.riders.empty()) {
    return Error{"sim-to-real study: needs at least one seed and one rider"};
  }
  if (!options.make_rig) return Error{"sim-to-real study: no rig factory"};
  if (const std::string p = pipeline::validatePipelineOptions(options.method); !p.empty()) {
    return Error{p};
  }
  for (const Pattern& start : options.ceiling_starts) {
    if (std::string p = ceilingStartProblem(start, options.method.muscles); !p.empty()) {
      return Error{"sim-to-real study: " + p};
    }
  }
  SimToRealStudy study;
  for (const std::uint64_t seed : options.seeds) {
    pipeline::PipelineOptions method = options.method;
    method.seed = seed;
    method.cancel = options.cancel;
    method.start_check_angles = options.start_check ? checkAngleCount(options) : 0;
    if (options.start_check) method.start_check_s = options.check_s;
    if (cancelled(options)) {
      study.cancelled = true;
      return study;
    }
    rl::TrainingOptions training = pipeline::modelBasedTrainingOptions(method);
    training.cancel = options.cancel;
    const rl::TrainingResult trained = rl::trainModelBasedPattern(model, training);
    if (trained.cancelled) {
      study.cancelled = true;
      return study;
    }
    if (trained.extracted.pattern.muscles.empty()) {
      return Error{"seed " + std::to_string(seed) + ": no model-based pattern was learned"};
    }
    StudySeed s;
    s.seed = seed;
    s.model_based = trained.extracted.pattern;
    s.model_rpm = trained.selected_score.mean_rpm;
    s.episodes = trained.episodes;
    s.kept_learner = trained.kept_learner;
    s.train_wall_s = trained.wall_s;
    study.seeds.push_back(s);
    if (options.on_seed) options.on_seed(s);
    for (const std::string& spec : options.riders) {
      if (cancelled(options)) {
        study.cancelled = true;
        return study;
      }
      auto rig = options.make_rig(spec);
      if (!rig) return Error{"rider " + spec + ": " + rig.error()};
      auto rider = rideRider(*rig.value(), method, trained, spec, options);
      if (!rider) return Error{rider.error()};
      study.riders.push_back(std::move(rider).value());
      if (options.on_rider) options.on_rider(study.riders.back());
    }
  }
  return study;
}

std::string formatSummary(const SimToRealStudy& study) {
  std::string text;
  char line[256];
  auto add = [&](const GroupSummary& g, const std::string& seed) {
    std::snprintf(line, sizeof line,
                  "%-11s seed %-4s %2d riders: fine-tuned wins %d, loses %d (gain beyond the "
                  "repeat spread, mean %.1f RPM); gain mean %+.1f %%, median %+.1f %%",
                  toString(g.group), seed.c_str(), g.riders, g.wins, g.losses, g.mean_spread_rpm,
                  g.mean_gain_percent, g.median_gain_percent);
    text += line;
    if (g.without_result > 0) text += "; " + std::to_string(g.without_result) + " without result";
    if (g.not_started > 0) text += "; " + std::to_string(g.not_started) + " not started";
    std::snprintf(line, sizeof line,
                  "; start failures model-based %d, delivered %d (%d riders newly stalled)",
                  g.model_based_start_failures, g.fine_tuned_start_failures,
                  g.riders_newly_stalled);
    text += line;
    if (g.delivered_model_based > 0) {
      text += "; start check kept " + std::to_string(g.delivered_model_based) +
              " on the model-based pattern";
    }
    if (g.ceiling_riders > 0) {
      std::snprintf(line, sizeof line,
                    "; ceiling on %d riders: gain mean %+.1f %%, median %+.1f %% (delivered "
                    "on them %+.1f %%)",
                    g.ceiling_riders, g.mean_ceiling_gain_percent, g.median_ceiling_gain_percent,
                    g.mean_delivered_gain_with_ceiling_percent);
      text += line;
    }
    text += "\n";
  };
  if (study.seeds.size() > 1) {
    for (const StudySeed& s : study.seeds) {
      for (const GroupSummary& g : summarise(study.riders, s.seed)) add(g, std::to_string(s.seed));
    }
  }
  for (const GroupSummary& g : summarise(study.riders)) add(g, "all");
  return text;
}

}  // namespace fes::study
