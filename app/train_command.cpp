#include "train_command.h"

#include <QCommandLineParser>
#include <QDir>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_input.h"
#include "core/file_io.h"
#include "exit_codes.h"
#include "learner_cli_options.h"
#include "progress_bar.h"
#include "resource_paths.h"
#include "rl/trainer.h"
#include "sim/evaluate.h"

namespace fes::app {
namespace {

int invalid(const std::string& message) { return reportInvalidInput("train", message); }

nlohmann::ordered_json curveJson(const rl::PolicyCurve& curve, int muscles) {
  nlohmann::ordered_json j;
  j["bins"] = curve.bins;
  j["bin_width_deg"] = 360.0 / curve.bins;
  for (int m = 0; m < muscles; ++m) {
    j[toString(static_cast<MuscleGroup>(m))] = curve.intensity[m];
  }
  j["steady_rpm"] = curve.steady_rpm;
  j["revolutions"] = curve.revolutions;
  return j;
}

}  // namespace

int runTrainCommand(const QStringList& arguments) {
  QCommandLineParser parser;
  parser.setApplicationDescription("Learn the model-based pattern with Soft Actor-Critic.");
  parser.addHelpOption();
  parser.addPositionalArgument("train", "the command");
  const QCommandLineOption setup_opt = setupOption();
  const QCommandLineOption muscles_opt = musclesOption();
  const QCommandLineOption seed_opt = seedOption();
  const QCommandLineOption beta_opt("beta", "Action penalty weight, 0-10.", "B", "1");
  const QCommandLineOption episodes_opt("max-episodes", "Episode budget, 10-2000.", "N",
                                        QString::number(rl::TrainingOptions{}.max_episodes));
  const QCommandLineOption out_opt("out", "Output folder (created if needed).", "DIR");
  const LearnerCliOptions learner_opts;
  parser.addOptions({setup_opt, muscles_opt, seed_opt, beta_opt, episodes_opt, out_opt});
  parser.addOptions(learner_opts.all());
  if (!parser.parse(arguments)) return invalid(parser.errorText().toStdString());
  if (parser.isSet("help")) {
    std::cout << parser.helpText().toStdString();
    return kExitOk;
  }
  int muscles = 2;
  std::uint64_t seed = 1;
  if (auto e = parseMuscles(parser.value(muscles_opt), &muscles); !e.empty()) return invalid(e);
  if (auto e = parseSeed(parser.value(seed_opt), &seed); !e.empty()) return invalid(e);
  bool ok = false;
  const double beta = parser.value(beta_opt).toDouble(&ok);
  if (!ok || !std::isfinite(beta) || beta < 0.0 || beta > 10.0) {
    return invalid("--beta = " + parser.value(beta_opt).toStdString() +
                   " is outside the allowed range [0, 10]");
  }
  const int max_episodes = parser.value(episodes_opt).toInt(&ok);
  if (!ok || max_episodes < 10 || max_episodes > 2000) {
    return invalid("--max-episodes = " + parser.value(episodes_opt).toStdString() +
                   " is outside the allowed range [10, 2000]");
  }
  rl::TrainingOptions options;
  if (auto e = learner_opts.apply(parser, &options); !e.empty()) return invalid(e);
  if (!parser.isSet(out_opt)) return invalid("--out DIR is required");
  const std::string setup_path = parser.value(setup_opt).toStdString();
  const auto setup = loadSetup(setup_path);
  if (!setup) return invalid(setup.error());
  const auto model = CyclingModel::build(setup.value(), ModelOptions{}, setup_path);
  if (!model) return invalid(model.error());
  const QString out_dir = parser.value(out_opt);
  if (!QDir().mkpath(out_dir)) {
    std::cerr << "fescycle train: cannot create " << out_dir.toStdString() << "\n";
    return kExitFailure;
  }

  options.muscles = muscles;
  options.beta = beta;
  options.seed = seed;
  options.max_episodes = max_episodes;
  ProgressBar bar("train");
  options.progress = [&](int episode, int budget, double ret, double best, double elapsed) {
    char detail[160];
    std::snprintf(detail, sizeof detail, "episode %d/%d  return %.1f  best test %.1f", episode,
                  budget, ret, best);
    bar.update(static_cast<double>(episode) / budget, detail,
               elapsed / episode * (budget - episode));
  };
  const rl::TrainingResult result = rl::trainModelBasedPattern(model.value(), options);
  char done[160];
  std::snprintf(done, sizeof done, "done: %d episodes, plateau at %d, %.1f s", result.episodes,
                result.plateau_episode, result.wall_s);
  bar.finish(done);
  if (result.extracted.pattern.muscles.empty()) {
    std::cerr << "fescycle train: the learned policy never stimulates above the threshold; "
                 "no pattern (try more episodes or a smaller --beta)\n";
    return kExitFailure;
  }

  Pattern pattern = result.extracted.pattern;
  pattern.name = "model-based";
  pattern.description = "Model-based pattern learned with SAC on setup '" + setup->name + "' (" +
                        std::to_string(muscles) + " muscles, beta " +
                        parser.value(beta_opt).toStdString() + ", seed " + std::to_string(seed) +
                        ")";
  // the trainer already rode the kept pattern under the full 8-start protocol
  const PatternScore& score = result.selected_score;

  nlohmann::ordered_json t;
  t["format"] = "fescycle.training/1";
  t["setup"] = setup->name;
  t["muscles"] = muscles;
  t["seed"] = seed;
  t["beta"] = beta;
  t["episodes"] = result.episodes;
  t["plateau_episode"] = result.plateau_episode;
  t["cancelled"] = result.cancelled;
  t["episode_returns"] = result.episode_returns;
  t["test_returns"] = result.test_returns;
  t["test_episodes"] = result.test_episodes;
  t["wall_s"] = result.wall_s;
  t["timings_s"] = {{"simulation", result.simulation_s}, {"updates", result.update_s}};
  const auto cpuJson = [](const rl::TrainingPhaseCpu& c) {
    return nlohmann::ordered_json{{"episodes", c.episodes_s},   {"updates", c.updates_s},
                                  {"tests", c.tests_s},         {"extraction", c.extraction_s},
                                  {"selection", c.selection_s}, {"total", c.total()}};
  };
  // thread CPU seconds per phase, summed over the learners (rl::TrainingPhaseCpu)
  t["cpu_s"] = cpuJson(result.cpu);
  // every SAC learner and which one's pattern was kept (timings above are summed over them)
  t["kept_learner"] = result.kept_learner;
  t["learners"] = nlohmann::ordered_json::array();
  for (const auto& l : result.learners) {
    t["learners"].push_back(
        {{"seed", l.seed},
         {"cadence_input", rl::cadenceInputName(l.cadence_scaled ? rl::CadenceInput::scaled
                                                                 : rl::CadenceInput::rad_s)},
         {"episodes", l.episodes},
         {"selected_episode", l.selected_episode},
         {"mean_rpm", l.selected_score.mean_rpm},
         {"rides_cycling", l.selected_score.rides_cycling},
         {"wall_s", l.wall_s},
         {"cpu_s", cpuJson(l.cpu)}});
  }
  t["policy_curve"] = curveJson(result.extracted.curve, muscles);
  t["evaluation"] = {
      {"mean_rpm", score.mean_rpm}, {"rides_cycling", score.rides_cycling}, {"rides", score.rides}};
  const std::string dir = out_dir.toStdString();
  for (const auto& [name, text] : {std::pair{std::string("pattern.json"), toJson(pattern)},
                                   std::pair{std::string("training.json"), t.dump(2) + "\n"}}) {
    const std::string error = writeTextFileAtomically(dir + "/" + name, text);
    if (!error.empty()) {
      std::cerr << "fescycle train: " << error << "\n";
      return kExitFailure;
    }
  }
  std::printf("model-based pattern:");
  for (const auto& w : pattern.muscles) {
    std::printf(" %s %.1f-%.1f deg;", toString(w.muscle), w.on_deg, w.off_deg);
  }
  std::printf("\non the model: %.1f RPM mean over %d starts, cycling from %d\n", score.mean_rpm,
              score.rides, score.rides_cycling);
  return kExitOk;
}

}  // namespace fes::app
