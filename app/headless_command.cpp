#include "headless_command.h"

#include <QCommandLineParser>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>

#include "cli_input.h"
#include "emg/emg_pattern.h"
#include "emg/emg_recording.h"
#include "exit_codes.h"
#include "pattern_text.h"
#include "pipeline/pipeline.h"
#include "pipeline/pipeline_output.h"
#include "pipeline_cli_options.h"
#include "png_export.h"
#include "progress_bar.h"
#include "resource_paths.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::app {
namespace {

int invalid(const std::string& message) { return reportInvalidInput("--headless", message); }

}  // namespace

int runHeadlessCommand(const QStringList& arguments) {
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "The whole method without a display: model, SAC, ten sessions on the rider, CQL "
      "fine-tuning, 30-s evaluations; report, patterns, recordings, plots and database in DIR.");
  const QCommandLineOption headless_opt("headless", "Run without a display.");
  const QCommandLineOption setup_opt = setupOption();
  const QCommandLineOption muscles_opt = musclesOption();
  const QCommandLineOption seed_opt = seedOption();
  const QCommandLineOption cyclist_opt(
      "cyclist", "Virtual cyclist: a profile (typical, weak, spastic, fatigable, model) or a seed.",
      "PROFILE|SEED", "typical");
  const QCommandLineOption out_opt("out", "Output folder.", "DIR", "fescycle-report");
  const QCommandLineOption evaluation_opt("evaluation-seconds",
                                          "Length of each evaluation, 5-600 s.", "S", "30");
  const QCommandLineOption svg_only_opt("no-png", "Write the plots as SVG only.");
  const QCommandLineOption emg_opt("emg",
                                   "EMG recording (fescycle emg format): its pattern is "
                                   "evaluated beside the others.",
                                   "FILE.csv");
  const PipelineCliOptions method;
  parser.addOptions({headless_opt, setup_opt, muscles_opt, seed_opt, cyclist_opt, out_opt,
                     evaluation_opt, svg_only_opt, emg_opt});
  parser.addOptions(method.all());
  if (!parser.parse(arguments)) return invalid(parser.errorText().toStdString());

  pipeline::PipelineOptions options;
  if (auto e = parseMuscles(parser.value(muscles_opt), &options.muscles); !e.empty()) {
    return invalid(e);
  }
  if (auto e = parseSeed(parser.value(seed_opt), &options.seed); !e.empty()) return invalid(e);
  if (auto e = method.apply(parser, &options); !e.empty()) return invalid(e);
  if (!parseBoundedNumber(parser.value(evaluation_opt), 5.0, 600.0, &options.evaluation_s)) {
    return invalid("--evaluation-seconds = " + parser.value(evaluation_opt).toStdString() +
                   " is outside the allowed range [5, 600] s");
  }
  const std::string setup_path = parser.value(setup_opt).toStdString();
  const auto setup = loadSetup(setup_path);
  if (!setup) return invalid(setup.error());
  const auto model_t0 = std::chrono::steady_clock::now();
  const auto model = CyclingModel::build(setup.value(), ModelOptions{}, setup_path);
  if (!model) return invalid(model.error());
  const double model_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - model_t0).count();
  if (parser.isSet(emg_opt)) {
    const auto recording = emg::loadEmgRecording(parser.value(emg_opt).toStdString());
    if (!recording) return invalid(recording.error());
    const auto emg_result = emg::emgPattern(recording.value());
    if (!emg_result) return invalid(emg_result.error());
    options.emg_pattern = emg_result->pattern;
    options.emg_pattern->name = "EMG-based";
  }
  const std::string cyclist = parser.value(cyclist_opt).toStdString();
  auto rig = devices::VirtualRig::create(setup.value(), cyclist, options.stimulation);
  if (!rig) return invalid("--cyclist: " + rig.error());

  std::cerr << "fescycle: setup '" << setup->name << "', " << options.muscles << " muscles, seed "
            << options.seed << ", rider: " << rig.value()->describe() << "\n";
  std::map<pipeline::Stage, std::unique_ptr<ProgressBar>> bars;
  pipeline::Stage current = pipeline::Stage::model;
  auto stage_start = std::chrono::steady_clock::now();
  options.progress = [&](pipeline::Stage stage, double fraction, const std::string& message) {
    if (stage == pipeline::Stage::done) return;
    if (stage != current) {
      if (bars.count(current)) bars[current]->finish("done");
      current = stage;
      stage_start = std::chrono::steady_clock::now();
      bars[stage] = std::make_unique<ProgressBar>(pipeline::toString(stage));
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_start).count();
    bars[stage]->update(fraction, message,
                        fraction > 0.02 ? elapsed / fraction * (1.0 - fraction) : -1.0);
  };
  auto result = pipeline::runPipeline(model.value(), *rig.value(), options);
  if (bars.count(current)) bars[current]->finish("done");
  if (!result) {
    std::cerr << "fescycle: " << result.error() << "\n";
    return kExitFailure;
  }
  if (result->cancelled) {
    std::cerr << "fescycle: cancelled; nothing written\n";
    return kExitFailure;
  }

  pipeline::ReportContext context;
  context.version = FES_VERSION;
  context.setup_source = setup_path;
  context.setup = setup.value();
  context.rider_spec = cyclist;
  context.options = options;
  context.model_build_s = model_s;
  pipeline::OutputOptions output;
  output.out_dir = parser.value(out_opt).toStdString();
  if (!parser.isSet(svg_only_opt)) {
    output.png = [](const std::string& svg, const std::string& path) {
      return writePng(svg, path, 1000);
    };
  }
  const auto written = pipeline::writePipelineOutputs(result.value(), context, output);
  if (!written) {
    std::cerr << "fescycle: " << written.error() << " (nothing written)\n";
    return kExitFailure;
  }
  const pipeline::PipelineResult& r = result.value();
  std::printf("model-based pattern: %s\n", windowsText(r.model_based).c_str());
  std::printf("fine-tuned pattern:  %s\n", windowsText(r.fine_tuned.pattern).c_str());
  for (const auto& e : r.evaluations) {
    std::printf("evaluation %-12s %5.1f +- %4.1f RPM over %.0f s\n", e.label.c_str(), e.mean_rpm,
                e.sd_rpm, options.evaluation_s);
  }
  if (const auto gain = pipeline::fineTuningGainPercent(r)) {
    std::printf("fine-tuning gain: %+.1f %%\n", *gain);
  }
  if (const pipeline::Evaluation* best = pipeline::recommended(r)) {
    std::printf("rode fastest: %s (the therapist approves the pattern to use)\n",
                best->label.c_str());
  }
  std::printf(
      "%zu sessions, %zu transitions; timings: train %.1f s, sessions %.1f s, "
      "fine-tune %.1f s, evaluation %.1f s, total %.1f s\n",
      r.sessions.size(), r.transitions.size(), r.timings.train_s, r.timings.sessions_s,
      r.timings.finetune_s, r.timings.evaluation_s, r.timings.total_s + model_s);
  std::printf("report: %s/report.json (%zu files)\n", output.out_dir.c_str(), written->size());
  return kExitOk;
}

}  // namespace fes::app
