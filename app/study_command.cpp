#include "study_command.h"

#include <QCommandLineParser>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_input.h"
#include "core/file_io.h"
#include "exit_codes.h"
#include "learner_cli_options.h"
#include "pattern_text.h"
#include "resource_paths.h"
#include "sim_to_real_command.h"
#include "study/robustness.h"

namespace fes::app {
namespace {

int invalid(const std::string& message) { return reportInvalidInput("study", message); }

}  // namespace

int runStudyCommand(const QStringList& arguments) {
  if (arguments.size() >= 3 && arguments.at(2) == "sim-to-real")
    return runSimToRealStudy(arguments);
  QCommandLineParser parser;
  parser.setApplicationDescription("Model-based robustness study (learned vs direct search).");
  parser.addHelpOption();
  parser.addPositionalArgument("study", "the command");
  parser.addPositionalArgument("robustness", "the study");
  const QCommandLineOption setups_opt("setups", "Folder of setup files.", "DIR",
                                      QString::fromStdString(resourcesDir() + "/setups"));
  const QCommandLineOption muscles_opt("muscles", "2, 3 or both.", "M", "both");
  const QCommandLineOption seed_opt("seed", "First seed; case k uses seed + k.", "N", "1");
  const QCommandLineOption limit_opt("limit", "Use only the first N setups (sorted by name).", "N",
                                     "10");
  const QCommandLineOption beta_opt("beta", "Action penalty weight of the reward, 0-10.", "B", "1");
  const QCommandLineOption out_opt("out", "Write the table as JSON.", "FILE");
  const LearnerCliOptions learner_opts;
  parser.addOptions({setups_opt, muscles_opt, seed_opt, limit_opt, beta_opt, out_opt});
  parser.addOptions(learner_opts.all());
  if (!parser.parse(arguments)) return invalid(parser.errorText().toStdString());
  if (parser.isSet("help")) {
    std::cout << parser.helpText().toStdString();
    return kExitOk;
  }
  const QStringList positional = parser.positionalArguments();
  if (positional.size() < 2 || positional.at(1) != "robustness") {
    return invalid("unknown study; available: robustness, sim-to-real");
  }
  study::RobustnessOptions options;
  rl::TrainingOptions learners;
  if (auto e = learner_opts.apply(parser, &learners); !e.empty()) return invalid(e);
  options.learners = learners.learners;
  options.cadence_input = learners.cadence_input;
  const QString m = parser.value(muscles_opt);
  if (m == "2") {
    options.muscle_settings = {2};
  } else if (m == "3") {
    options.muscle_settings = {3};
  } else if (m != "both") {
    return invalid("--muscles = " + m.toStdString() + " is not allowed; use 2, 3 or both");
  }
  bool ok = false;
  options.seed = parser.value(seed_opt).toULongLong(&ok);
  if (!ok) return invalid("--seed = " + parser.value(seed_opt).toStdString() + " is not a number");
  if (!parseBoundedNumber(parser.value(beta_opt), 0.0, 10.0, &options.beta)) {
    return invalid("--beta = " + parser.value(beta_opt).toStdString() +
                   " is outside the allowed range [0, 10]");
  }
  const int limit = parser.value(limit_opt).toInt(&ok);
  if (!ok || limit < 1 || limit > 1000) {
    return invalid("--limit = " + parser.value(limit_opt).toStdString() +
                   " is outside the allowed range [1, 1000]");
  }
  // setups: every *.json in the folder, by name, default first
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e :
       std::filesystem::directory_iterator(parser.value(setups_opt).toStdString(), ec)) {
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  }
  if (ec) return invalid(parser.value(setups_opt).toStdString() + ": " + ec.message());
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    const bool da = a.ends_with("/default.json"), db = b.ends_with("/default.json");
    return da != db ? da : a < b;
  });
  if (static_cast<int>(files.size()) > limit) files.resize(static_cast<size_t>(limit));
  std::vector<Setup> setups;
  for (const auto& f : files) {
    const auto s = loadSetup(f);
    if (!s) return invalid(s.error());
    setups.push_back(s.value());
  }
  std::printf("%-28s %2s %-26s %6s %-26s %6s %6s %5s %4s %6s %6s\n", "case", "n", "learned", "RPM",
              "baseline", "RPM", "ratio", "8/8", "ep", "train", "search");
  options.progress = [](const study::RobustnessCase& c, int done, int total) {
    std::printf("%-28s %2d %-26s %6.1f %-26s %6.1f %6.3f %2d/%d %4d %5.1fs %5.1fs %s\n",
                c.setup_name.c_str(), c.muscles, compactWindows(c.learned).c_str(),
                c.learned_score.mean_rpm, compactWindows(c.baseline).c_str(),
                c.baseline_score.mean_rpm, c.ratio(), c.learned_score.rides_cycling,
                c.learned_score.rides, c.episodes, c.train_wall_s, c.search_wall_s,
                c.passes() ? "pass" : "FAIL");
    std::fflush(stdout);
    std::fprintf(stderr, "study: %d/%d cases\n", done, total);
  };
  const auto cases = study::runRobustnessStudy(setups, options);
  int passed = 0;
  nlohmann::ordered_json table = nlohmann::ordered_json::array();
  for (const auto& c : cases) {
    passed += c.passes() ? 1 : 0;
    table.push_back({{"setup", c.setup_name},
                     {"muscles", c.muscles},
                     {"seed", c.seed},
                     {"learned", nlohmann::ordered_json::parse(toJson(c.learned))},
                     {"learned_rpm", c.learned_score.mean_rpm},
                     {"learned_rides_cycling", c.learned_score.rides_cycling},
                     {"baseline", nlohmann::ordered_json::parse(toJson(c.baseline))},
                     {"baseline_rpm", c.baseline_score.mean_rpm},
                     {"ratio", c.ratio()},
                     {"episodes", c.episodes},
                     {"plateau_episode", c.plateau_episode},
                     {"train_wall_s", c.train_wall_s},
                     {"search_wall_s", c.search_wall_s},
                     {"passes", c.passes()}});
  }
  std::printf("%d of %zu cases pass (8/8 starts and >= 90 %% of the baseline)\n", passed,
              cases.size());
  if (parser.isSet(out_opt)) {
    nlohmann::ordered_json j;
    j["format"] = "fescycle.robustness/1";
    j["beta"] = options.beta;
    j["cases"] = table;
    j["passed"] = passed;
    const std::string error =
        writeTextFileAtomically(parser.value(out_opt).toStdString(), j.dump(2) + "\n");
    if (!error.empty()) {
      std::cerr << "fescycle study: " << error << "\n";
      return kExitFailure;
    }
  }
  return kExitOk;
}

}  // namespace fes::app
