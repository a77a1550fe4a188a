#include "sim_to_real_command.h"

#include <QCommandLineParser>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_input.h"
#include "core/file_io.h"
#include "exit_codes.h"
#include "pattern_text.h"
#include "pipeline/pipeline.h"
#include "pipeline_cli_options.h"
#include "study/sim_to_real.h"
#include "study/statistics.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::app {
namespace {

int invalid(const std::string& message) { return reportInvalidInput("study sim-to-real", message); }

// "1,2,3" -> {1, 2, 3}; an error names the bad entry
std::string parseSeedList(const QString& text, std::vector<std::uint64_t>* seeds) {
  seeds->clear();
  for (const QString& part : text.split(',')) {
    std::uint64_t seed = 0;
    if (auto e = parseSeed(part.trimmed(), &seed); !e.empty()) return "--seeds: " + e;
    seeds->push_back(seed);
  }
  return {};
}

// "31.2/30.8/29.9"
std::string joined(const std::vector<double>& rpm) {
  std::string list;
  char v[32];
  for (size_t k = 0; k < rpm.size(); ++k) {
    std::snprintf(v, sizeof v, k == 0 ? "%.1f" : "/%.1f", rpm[k]);
    list.append(v);
  }
  return list;
}

nlohmann::ordered_json riderJson(const study::StudyRider& r) {
  nlohmann::ordered_json row = {{"rider", r.spec},
                                {"group", study::toString(r.group)},
                                {"seed", r.seed},
                                {"description", r.description}};
  if (!r.error.empty()) {
    row["error"] = r.error;
    row["gain_percent"] = 0.0;
    return row;
  }
  // the un-prefixed verdict (fine_tuned_rpm, gain, win, loss) is the delivered pattern's:
  // with --start-check the model-based one when the check kept it; the per-start lists
  // and the fine_tuned_* verdict are the fine-tuned pattern's own
  const study::RiderComparison& c = r.comparison;
  row["start_deg"] = r.start_deg;
  row["model_based_rpm_per_start"] = r.model_based_rpm;
  row["fine_tuned_rpm_per_start"] = r.fine_tuned_rpm;
  row["model_based_sd_rpm_per_start"] = r.model_based_sd_rpm;
  row["fine_tuned_sd_rpm_per_start"] = r.fine_tuned_sd_rpm;
  row["model_based_reward_per_start"] = r.model_based_reward;
  row["fine_tuned_reward_per_start"] = r.fine_tuned_reward;
  row["model_based_rpm"] = c.model_based_rpm;
  row["fine_tuned_rpm"] = c.fine_tuned_rpm;
  row["spread_rpm"] = c.spread_rpm;
  row["gain_rpm"] = c.gain_rpm;
  row["gain_percent"] = c.gain_percent;
  row["win"] = c.win;
  row["loss"] = c.loss;
  row["started"] = c.comparable;
  row["model_based_start_failures"] = c.model_based_start_failures;
  row["delivered_start_failures"] = c.fine_tuned_start_failures;
  row["new_start_failures"] = c.new_start_failures;
  row["delivered"] = r.delivered_fine_tuned ? "fine_tuned" : "model_based";
  if (!r.check_start_deg.empty()) {
    row["check_start_deg"] = r.check_start_deg;
    row["check_model_based_rpm"] = r.check_model_based_rpm;
    row["check_fine_tuned_rpm"] = r.check_fine_tuned_rpm;
  }
  const study::RiderComparison& f = r.fine_tuned_comparison;
  row["fine_tuned_gain_percent"] = f.gain_percent;
  row["fine_tuned_win"] = f.win;
  row["fine_tuned_loss"] = f.loss;
  row["fine_tuned_start_failures"] = f.fine_tuned_start_failures;
  nlohmann::ordered_json sessions = nlohmann::ordered_json::array();
  for (const auto& s : r.sessions) {
    sessions.push_back({{"adjustment", s.adjustment},
                        {"start_deg", s.start_deg},
                        {"mean_rpm", s.mean_rpm},
                        {"pattern", compactWindows(s.pattern)}});
  }
  row["sessions"] = sessions;
  row["fine_tuned"] = nlohmann::ordered_json::parse(toJson(r.fine_tuned));
  row["transitions"] = r.transitions;
  if (r.ceiling) {
    row["ceiling"] = {{"objective", study::toString(r.ceiling->objective)},
                      {"pattern", nlohmann::ordered_json::parse(toJson(r.ceiling->pattern))},
                      {"rpm_per_start", r.ceiling->rpm},
                      {"rpm", r.ceiling->mean_rpm},
                      {"reward_per_start", r.ceiling->reward},
                      {"reward", r.ceiling->mean_reward},
                      {"search_score", r.ceiling->search_score},
                      {"start_rpm", r.ceiling->start_mean_rpm},
                      {"start_reward", r.ceiling->start_mean_reward},
                      {"gain_percent", r.ceiling_gain_percent},
                      {"evaluations", r.ceiling->evaluations},
                      {"wall_s", r.ceiling_wall_s}};
  }
  row["timings_s"] = {{"sessions", r.timings.sessions_s},
                      {"finetune", r.timings.finetune_s},
                      {"evaluation", r.timings.evaluation_s}};
  return row;
}

}  // namespace

int runSimToRealStudy(const QStringList& arguments) {
  QCommandLineParser parser;
  parser.setApplicationDescription("Sim-to-real study: fine-tuning gain over seeded riders.");
  parser.addHelpOption();
  parser.addPositionalArgument("study", "the command");
  parser.addPositionalArgument("sim-to-real", "the study");
  const QCommandLineOption setup_opt = setupOption();
  const QCommandLineOption muscles_opt = musclesOption();
  const QCommandLineOption seed_opt = seedOption();
  const QCommandLineOption seeds_opt("seeds", "Method seeds, comma-separated (overrides --seed).",
                                     "N,M,..");
  const QCommandLineOption control_opt(
      "control", "Ride the control rider \"model\" (identical to the model) first.");
  const QCommandLineOption riders_opt("riders", "Number of seeded riders, 0-100.", "N", "10");
  const QCommandLineOption first_opt("first-rider", "Seed of the first rider.", "N", "1");
  const QCommandLineOption repeats_opt(
      "repeats", "30-s evaluations per pattern, from evenly spaced start angles, 1-24.", "N", "3");
  const QCommandLineOption out_opt("out", "Write the table as JSON.", "FILE");
  const QCommandLineOption check_opt(
      "start-check",
      "Deliver the fine-tuned pattern unless it loses short check rides of both patterns "
      "from start angles between the evaluation's (then keep the model-based one).");
  const QCommandLineOption check_angles_opt(
      "check-angles",
      "With --start-check: its start angles, a multiple of --repeats up to 4x (default: "
      "--repeats).",
      "N");
  const QCommandLineOption ceiling_opt(
      "ceiling",
      "After the evaluations, search the pattern's ON/OFF angles on the rider itself (N "
      "candidates, each ridden from every evaluation start angle): how much faster the rider "
      "could ride at all. A yardstick for the fine-tuning, not a step of the method.",
      "N");
  const QCommandLineOption same_widths_opt(
      "ceiling-same-widths",
      "The ceiling search keeps every window's width and only moves windows: the best timing "
      "of the same stimulation.");
  const QCommandLineOption ceiling_reward_opt(
      "ceiling-reward",
      "The ceiling search maximises the method's own reward (cadence minus beta times the "
      "stimulation squared, with the sessions' beta) instead of cadence: where a fine-tuning "
      "faithful to the method would go.");
  const QCommandLineOption ceiling_from_opt(
      "ceiling-from",
      "With --ceiling: one more pattern the search starts from (a pattern file, e.g. the "
      "control's own ceiling), after the model-based and the fine-tuned pattern; repeatable.",
      "FILE");
  const PipelineCliOptions method;
  parser.addOptions({setup_opt, muscles_opt, seed_opt, seeds_opt, control_opt, riders_opt,
                     first_opt, repeats_opt, out_opt, check_opt, check_angles_opt, ceiling_opt,
                     same_widths_opt, ceiling_reward_opt, ceiling_from_opt});
  parser.addOptions(method.all());
  if (!parser.parse(arguments)) return invalid(parser.errorText().toStdString());
  if (parser.isSet("help")) {
    std::cout << parser.helpText().toStdString();
    return kExitOk;
  }
  study::SimToRealOptions options;
  pipeline::PipelineOptions& po = options.method;
  if (auto e = parseMuscles(parser.value(muscles_opt), &po.muscles); !e.empty()) return invalid(e);
  if (auto e = parseSeed(parser.value(seed_opt), &po.seed); !e.empty()) return invalid(e);
  options.seeds = {po.seed};
  if (parser.isSet(seeds_opt)) {
    if (auto e = parseSeedList(parser.value(seeds_opt), &options.seeds); !e.empty()) {
      return invalid(e);
    }
  }
  if (auto e = method.apply(parser, &po); !e.empty()) return invalid(e);
  int riders = 10, first = 1;
  if (!parseBoundedInteger(parser.value(riders_opt), 0, 100, &riders)) {
    return invalid("--riders = " + parser.value(riders_opt).toStdString() +
                   " is not a whole number in [0, 100]");
  }
  if (!parseBoundedInteger(parser.value(first_opt), 0, 1000000000, &first)) {
    return invalid("--first-rider = " + parser.value(first_opt).toStdString() +
                   " is not a whole number in [0, 1e9]");
  }
  if (!parseBoundedInteger(parser.value(repeats_opt), 1, study::kMaxRepeats, &options.repeats)) {
    return invalid("--repeats = " + parser.value(repeats_opt).toStdString() +
                   " is not a whole number in [1, " + std::to_string(study::kMaxRepeats) + "]");
  }
  options.start_check = parser.isSet(check_opt);
  if (parser.isSet(check_angles_opt)) {
    if (!options.start_check) return invalid("--check-angles needs --start-check");
    const int r = options.repeats, most = study::maxCheckAngles(r);
    if (!parseBoundedInteger(parser.value(check_angles_opt), r, most, &options.check_angles) ||
        options.check_angles % r != 0) {
      return invalid("--check-angles = " + parser.value(check_angles_opt).toStdString() +
                     " is not a multiple of --repeats (" + std::to_string(r) + ") in [" +
                     std::to_string(r) + ", " + std::to_string(most) + "]");
    }
  }
  if (parser.isSet(same_widths_opt) && !parser.isSet(ceiling_opt)) {
    return invalid("--ceiling-same-widths needs --ceiling N");
  }
  options.ceiling_search.same_widths = parser.isSet(same_widths_opt);
  if (parser.isSet(ceiling_reward_opt) && !parser.isSet(ceiling_opt)) {
    return invalid("--ceiling-reward needs --ceiling N");
  }
  if (parser.isSet(ceiling_reward_opt)) {
    options.ceiling_search.objective = study::CeilingObjective::reward;
  }
  if (parser.isSet(ceiling_from_opt) && !parser.isSet(ceiling_opt)) {
    return invalid("--ceiling-from needs --ceiling N");
  }
  for (const QString& file : parser.values(ceiling_from_opt)) {
    auto start = loadPattern(file.toStdString());
    if (!start) return invalid("--ceiling-from: " + start.error());
    if (auto e = study::ceilingStartProblem(start.value(), po.muscles); !e.empty()) {
      return invalid("--ceiling-from " + file.toStdString() + ": " + e);
    }
    options.ceiling_starts.push_back(std::move(start).value());
  }
  if (parser.isSet(ceiling_opt)) {
    options.ceiling = true;
    if (!parseBoundedInteger(parser.value(ceiling_opt), 10, 1000,
                             &options.ceiling_search.max_evaluations)) {
      return invalid("--ceiling = " + parser.value(ceiling_opt).toStdString() +
                     " is not a whole number of candidates in [10, 1000]");
    }
  }
  if (parser.isSet(control_opt)) options.riders.push_back("model");
  for (int k = 0; k < riders; ++k) {
    options.riders.push_back(std::to_string(static_cast<long long>(first) + k));
  }
  if (options.riders.empty()) return invalid("--riders 0 needs --control: no rider to study");
  const std::string setup_path = parser.value(setup_opt).toStdString();
  const auto setup = loadSetup(setup_path);
  if (!setup) return invalid(setup.error());
  const auto model = CyclingModel::build(setup.value(), ModelOptions{}, setup_path);
  if (!model) return invalid(model.error());
  const auto limits = devices::limitsFromSettings(po.stimulation, "stimulation settings");
  if (!limits) return invalid(limits.error());
  if (auto e = pipeline::validatePipelineOptions(po); !e.empty()) return invalid(e);

  // the device-specific wiring: each rider is a virtual cyclist on the measured setup
  options.make_rig = [&](const std::string& spec) -> Result<std::unique_ptr<session::SessionRig>> {
    auto rig = devices::VirtualRig::create(setup.value(), spec, po.stimulation, limits.value());
    if (!rig) return Error{rig.error()};
    return std::unique_ptr<session::SessionRig>(std::move(rig).value());
  };
  options.on_seed = [](const study::StudySeed& s) {
    std::printf("seed %llu: model-based pattern %s (%.1f RPM on the model, %d episodes, %.1f s)\n",
                static_cast<unsigned long long>(s.seed), compactWindows(s.model_based).c_str(),
                s.model_rpm, s.episodes, s.train_wall_s);
    std::printf("%-6s %-4s %-11s %22s %22s %6s %7s %-6s %-24s %5s %s\n", "rider", "seed", "group",
                "model-based per start", "fine-tuned per start", "spread", "gain", "win",
                "fine-tuned pattern", "trans", "check mb | ft -> delivered");
    std::fflush(stdout);
  };
  options.on_rider = [](const study::StudyRider& r) {
    if (!r.error.empty()) {
      std::cerr << "fescycle study sim-to-real: rider " << r.spec << ": " << r.error << "\n";
      std::printf("%-6s %-4llu %-11s no result: %s\n", r.spec.c_str(),
                  static_cast<unsigned long long>(r.seed), study::toString(r.group),
                  r.error.c_str());
    } else {
      const study::RiderComparison& f = r.fine_tuned_comparison;
      std::string check;
      if (!r.check_start_deg.empty()) {
        check = joined(r.check_model_based_rpm) + " | " + joined(r.check_fine_tuned_rpm) +
                (r.delivered_fine_tuned ? " -> fine-tuned" : " -> model-based");
      }
      // the fine-tuned pattern's own verdict; the delivered one's is in the summary
      std::printf("%-6s %-4llu %-11s %22s %22s %6.1f %+6.1f%% %-6s %-24s %5zu %s\n", r.spec.c_str(),
                  static_cast<unsigned long long>(r.seed), study::toString(r.group),
                  joined(r.model_based_rpm).c_str(), joined(r.fine_tuned_rpm).c_str(), f.spread_rpm,
                  f.gain_percent,
                  f.win ? "win" : (f.loss ? "loss" : (f.comparable ? "within" : "none")),
                  compactWindows(r.fine_tuned).c_str(), r.transitions, check.c_str());
      if (r.ceiling) {
        std::printf(
            "%-6s ceiling (%s) %s: %s RPM, %+.1f %% over model-based; reward %.3f (model-based "
            "%.3f) (%d candidates, %.0f s)\n",
            "", study::toString(r.ceiling->objective), compactWindows(r.ceiling->pattern).c_str(),
            joined(r.ceiling->rpm).c_str(), r.ceiling_gain_percent, r.ceiling->mean_reward,
            study::mean(r.model_based_reward), r.ceiling->evaluations, r.ceiling_wall_s);
      }
    }
    std::fflush(stdout);
  };
  std::fprintf(stderr, "sim-to-real: %zu riders on %zu seeds, %d evaluations per pattern\n",
               options.riders.size(), options.seeds.size(), options.repeats);
  const auto done = study::runSimToRealStudy(model.value(), options);
  if (!done) {
    std::cerr << "fescycle study sim-to-real: " << done.error() << "\n";
    return kExitFailure;
  }
  std::printf("%s", study::formatSummary(done.value()).c_str());
  if (parser.isSet(out_opt)) {
    nlohmann::ordered_json j;
    j["format"] = "fescycle.sim-to-real/3";
    j["setup"] = setup->name;
    j["seeds"] = options.seeds;
    j["repeats"] = options.repeats;
    j["cycling_rpm"] = study::kCyclingRpm;
    nlohmann::ordered_json seeds = nlohmann::ordered_json::array();
    for (const study::StudySeed& s : done->seeds) {
      seeds.push_back({{"seed", s.seed},
                       {"model_based", nlohmann::ordered_json::parse(toJson(s.model_based))},
                       {"model_rpm", s.model_rpm},
                       {"episodes", s.episodes},
                       {"kept_learner", s.kept_learner},
                       {"train_wall_s", s.train_wall_s}});
    }
    j["model_based"] = seeds;
    j["learners"] = po.training.learners;
    j["cadence_input"] = rl::cadenceInputName(po.training.cadence_input);
    j["beta"] = po.beta;
    j["finetune_beta"] = pipeline::sessionRewardBeta(po);
    j["cql_weight"] = po.finetune.cql.weight;
    j["return_steps"] = po.finetune.return_steps;
    j["assisted_start"] = po.session.assisted_start;
    j["discard_start_up"] = po.transitions.discard_start_up;
    j["start_check"] = options.start_check;
    if (options.start_check) {
      j["check_angles"] = study::checkAngleCount(options);
    }
    if (options.ceiling) {
      j["ceiling_candidates"] = options.ceiling_search.max_evaluations;
      j["ceiling_same_widths"] = options.ceiling_search.same_widths;
      j["ceiling_objective"] = study::toString(options.ceiling_search.objective);
    }
    nlohmann::ordered_json table = nlohmann::ordered_json::array();
    for (const study::StudyRider& r : done->riders) table.push_back(riderJson(r));
    j["riders"] = table;
    nlohmann::ordered_json summary = nlohmann::ordered_json::array();
    for (const study::GroupSummary& g : study::summarise(done->riders)) {
      summary.push_back({{"group", study::toString(g.group)},
                         {"riders", g.riders},
                         {"wins", g.wins},
                         {"losses", g.losses},
                         {"without_result", g.without_result},
                         {"not_started", g.not_started},
                         {"mean_gain_percent", g.mean_gain_percent},
                         {"median_gain_percent", g.median_gain_percent},
                         {"mean_spread_rpm", g.mean_spread_rpm},
                         {"model_based_start_failures", g.model_based_start_failures},
                         {"delivered_start_failures", g.fine_tuned_start_failures},
                         {"riders_newly_stalled", g.riders_newly_stalled},
                         {"start_check_kept_model_based", g.delivered_model_based},
                         {"ceiling_riders", g.ceiling_riders},
                         {"mean_ceiling_gain_percent", g.mean_ceiling_gain_percent},
                         {"median_ceiling_gain_percent", g.median_ceiling_gain_percent},
                         {"mean_delivered_gain_with_ceiling_percent",
                          g.mean_delivered_gain_with_ceiling_percent}});
    }
    j["summary"] = summary;
    const std::string error =
        writeTextFileAtomically(parser.value(out_opt).toStdString(), j.dump(2) + "\n");
    if (!error.empty()) {
      std::cerr << "fescycle study sim-to-real: " << error << "\n";
      return kExitFailure;
    }
  }
  return kExitOk;
}

}  // namespace fes::app
