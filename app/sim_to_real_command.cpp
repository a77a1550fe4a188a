#include "sim_to_real_command.h"

#include <QCommandLineParser>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_input.h"
#include "core/file_io.h"
#include "exit_codes.h"
#include "pattern_text.h"
#include "pipeline/pipeline.h"
#include "pipeline_cli_options.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::app {
namespace {

int invalid(const std::string& message) { return reportInvalidInput("study sim-to-real", message); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// "2, 4"
std::string joined(const std::vector<std::string>& riders) {
  std::string list;
  for (const std::string& r : riders) list += (list.empty() ? "" : ", ") + r;
  return list;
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
  const QCommandLineOption riders_opt("riders", "Number of seeded riders, 1-100.", "N", "10");
  const QCommandLineOption first_opt("first-rider", "Seed of the first rider.", "N", "1");
  const QCommandLineOption out_opt("out", "Write the table as JSON.", "FILE");
  const PipelineCliOptions method;
  parser.addOptions({setup_opt, muscles_opt, seed_opt, riders_opt, first_opt, out_opt});
  parser.addOptions(method.all());
  if (!parser.parse(arguments)) return invalid(parser.errorText().toStdString());
  if (parser.isSet("help")) {
    std::cout << parser.helpText().toStdString();
    return kExitOk;
  }
  pipeline::PipelineOptions options;
  if (auto e = parseMuscles(parser.value(muscles_opt), &options.muscles); !e.empty()) {
    return invalid(e);
  }
  if (auto e = parseSeed(parser.value(seed_opt), &options.seed); !e.empty()) return invalid(e);
  if (auto e = method.apply(parser, &options); !e.empty()) return invalid(e);
  int riders = 10, first = 1;
  if (!parseBoundedInteger(parser.value(riders_opt), 1, 100, &riders)) {
    return invalid("--riders = " + parser.value(riders_opt).toStdString() +
                   " is not a whole number in [1, 100]");
  }
  if (!parseBoundedInteger(parser.value(first_opt), 0, 1000000000, &first)) {
    return invalid("--first-rider = " + parser.value(first_opt).toStdString() +
                   " is not a whole number in [0, 1e9]");
  }
  const std::string setup_path = parser.value(setup_opt).toStdString();
  const auto setup = loadSetup(setup_path);
  if (!setup) return invalid(setup.error());
  const auto model = CyclingModel::build(setup.value(), ModelOptions{}, setup_path);
  if (!model) return invalid(model.error());
  const rl::TrainingOptions training = pipeline::modelBasedTrainingOptions(options);
  std::fprintf(stderr, "sim-to-real: training the model-based pattern once (seed %llu)\n",
               static_cast<unsigned long long>(options.seed));
  const rl::TrainingResult trained = rl::trainModelBasedPattern(model.value(), training);
  if (trained.extracted.pattern.muscles.empty()) {
    std::cerr << "fescycle study sim-to-real: no model-based pattern was learned\n";
    return kExitFailure;
  }
  std::printf("model-based pattern: %s (%.1f RPM on the model, %d episodes, %.1f s)\n",
              compactWindows(trained.extracted.pattern).c_str(), trained.selected_score.mean_rpm,
              trained.episodes, trained.wall_s);
  std::printf("%-6s %-10s %13s %13s %7s  %-24s %5s %5s\n", "rider", "profile", "model-based",
              "fine-tuned", "gain", "fine-tuned pattern", "trans", "s");
  nlohmann::ordered_json table = nlohmann::ordered_json::array();
  std::vector<double> gains;
  int wins = 0;
  std::vector<std::string> not_started, failed;
  for (int k = 0; k < riders; ++k) {
    const std::string spec = std::to_string(static_cast<long long>(first) + k);
    const auto limits = devices::limitsFromSettings(options.stimulation, "stimulation settings");
    if (!limits) return invalid(limits.error());
    auto rig =
        devices::VirtualRig::create(setup.value(), spec, options.stimulation, limits.value());
    if (!rig) return invalid("rider " + spec + ": " + rig.error());
    auto r = pipeline::runRiderStages(*rig.value(), options, trained);
    if (!r) {
      // e.g. a rider no session moved, so no transitions: a result of the study (no
      // fine-tuned pattern, gain 0, no win), not a reason to drop the other riders
      std::cerr << "fescycle study sim-to-real: rider " << spec << ": " << r.error() << "\n";
      std::printf("%-6s no result: %s\n", spec.c_str(), r.error().c_str());
      gains.push_back(0.0);
      failed.push_back(spec);
      table.push_back({{"rider", spec}, {"error", r.error()}, {"gain_percent", 0.0}});
      continue;
    }
    const auto& e = r->evaluations;
    const double mb = e.at(0).mean_rpm, ft = e.at(1).mean_rpm;
    // below 5 RPM is a crawl, not cycling: a rider the model-based pattern does not keep
    // above it has no gain (0), and one neither pattern keeps above it is no win or loss
    constexpr double kCyclingRpm = 5.0;
    const double gain = pipeline::fineTuningGainPercent(r.value(), kCyclingRpm).value_or(0.0);
    gains.push_back(gain);
    const bool comparable = std::max(mb, ft) >= kCyclingRpm;
    wins += comparable && ft > mb ? 1 : 0;
    if (!comparable) not_started.push_back(spec);
    std::printf("%-6s %-10s %6.1f+-%4.1f %6.1f+-%4.1f %+6.1f%%  %-24s %5zu %5.1f\n", spec.c_str(),
                rig.value()->cyclist().truth().name.c_str(), mb, e[0].sd_rpm, ft, e[1].sd_rpm, gain,
                compactWindows(r->fine_tuned.pattern).c_str(), r->transitions.size(),
                r->timings.total_s);
    std::fflush(stdout);
    table.push_back({{"rider", spec},
                     {"description", r->rig},
                     {"model_based_rpm", mb},
                     {"model_based_sd_rpm", e[0].sd_rpm},
                     {"fine_tuned_rpm", ft},
                     {"fine_tuned_sd_rpm", e[1].sd_rpm},
                     {"gain_percent", gain},
                     {"fine_tuned", nlohmann::ordered_json::parse(toJson(r->fine_tuned.pattern))},
                     {"transitions", r->transitions.size()},
                     {"timings_s",
                      {{"sessions", r->timings.sessions_s},
                       {"finetune", r->timings.finetune_s},
                       {"evaluation", r->timings.evaluation_s}}}});
  }
  double mean_gain = 0.0;
  for (double g : gains) mean_gain += g / static_cast<double>(gains.size());
  std::printf("fine-tuned wins on %d of %zu riders; gain mean %+.1f %%, median %+.1f %%\n", wins,
              gains.size(), mean_gain, median(gains));
  if (!failed.empty()) {
    std::printf("no result (counted as gain 0, no win): rider %s\n", joined(failed).c_str());
  }
  if (!not_started.empty()) {
    const std::string list = joined(not_started);
    std::printf("no win possible: neither pattern starts rider %s from the evaluation angle\n",
                list.c_str());
  }
  if (parser.isSet(out_opt)) {
    nlohmann::ordered_json j;
    j["format"] = "fescycle.sim-to-real/1";
    j["setup"] = setup->name;
    j["seed"] = options.seed;
    j["model_based"] = nlohmann::ordered_json::parse(toJson(trained.extracted.pattern));
    j["model_based_episodes"] = trained.episodes;
    j["learners"] = options.training.learners;
    j["cadence_input"] = rl::cadenceInputName(options.training.cadence_input);
    j["kept_learner"] = trained.kept_learner;
    j["riders"] = table;
    j["beta"] = options.beta;
    j["finetune_beta"] = pipeline::sessionRewardBeta(options);
    j["cql_weight"] = options.finetune.cql.weight;
    j["return_steps"] = options.finetune.return_steps;
    j["assisted_start"] = options.session.assisted_start;
    j["discard_start_up"] = options.transitions.discard_start_up;
    j["wins"] = wins;
    j["riders_not_started"] = not_started;
    j["riders_without_result"] = failed;
    j["mean_gain_percent"] = mean_gain;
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
