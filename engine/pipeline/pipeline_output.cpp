#include "pipeline/pipeline_output.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "core/file_io.h"
#include "plot/report_plots.h"
#include "session/recording_csv.h"

namespace fes::pipeline {

namespace fs = std::filesystem;

namespace {

std::string twoDigits(int n) {
  char text[8];
  std::snprintf(text, sizeof text, "%02d", n);
  return text;
}

plot::CadenceTrace traceOf(const std::string& name, const session::Recording& r) {
  plot::CadenceTrace t;
  t.name = name;
  for (const auto& s : r.samples) {
    t.times_s.push_back(s.time_s);
    t.cadence_rpm.push_back(s.cadence_rpm);
  }
  return t;
}

}  // namespace

Result<std::vector<std::string>> writePipelineOutputs(const PipelineResult& r, ReportContext c,
                                                      const OutputOptions& options) {
  std::error_code ec;
  const fs::path out = fs::path(options.out_dir).lexically_normal();
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  const fs::path staging =
      parent / ("." + out.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(staging, ec);
  for (const char* sub : {"patterns", "recordings", "plots"}) {
    if (!fs::create_directories(staging / sub, ec) && ec) {
      return Error{"cannot create " + (staging / sub).string() + ": " + ec.message()};
    }
  }
  std::vector<std::string> written;
  std::string failure;
  auto text = [&](const std::string& rel, const std::string& content) {
    if (!failure.empty()) return;
    failure = writeTextFileAtomically((staging / rel).string(), content);
    if (failure.empty()) written.push_back(rel);
  };
  auto figure = [&](const std::string& stem, const std::string& svg) {
    text("plots/" + stem + ".svg", svg);
    c.files.emplace_back(stem + "_svg", "plots/" + stem + ".svg");
    if (options.png && failure.empty()) {
      failure = options.png(svg, (staging / "plots" / (stem + ".png")).string());
      if (failure.empty()) {
        written.push_back("plots/" + stem + ".png");
        c.files.emplace_back(stem + "_png", "plots/" + stem + ".png");
      }
    }
  };

  // patterns
  text("patterns/model_based.json", toJson(r.model_based));
  c.files.emplace_back("model_based_pattern", "patterns/model_based.json");
  if (!r.fine_tuned.pattern.muscles.empty()) {
    text("patterns/fine_tuned.json", toJson(r.fine_tuned.pattern));
    c.files.emplace_back("fine_tuned_pattern", "patterns/fine_tuned.json");
  }
  const Evaluation* emg = findEvaluation(r, "emg");
  if (emg) {
    text("patterns/emg.json", toJson(emg->pattern));
    c.files.emplace_back("emg_pattern", "patterns/emg.json");
  }
  // recordings
  c.session_recordings.clear();
  for (const SessionResult& s : r.sessions) {
    const std::string n = twoDigits(s.plan.ordinal);
    text("patterns/session_" + n + ".json", toJson(s.plan.pattern));
    text("recordings/session_" + n + ".csv", session::toCsv(s.recording));
    c.session_recordings.push_back("recordings/session_" + n + ".csv");
  }
  for (const Evaluation& e : r.evaluations) {
    text("recordings/evaluation_" + e.label + ".csv", session::toCsv(e.recording));
    c.files.emplace_back("evaluation_" + e.label + "_recording",
                         "recordings/evaluation_" + e.label + ".csv");
  }
  // plots
  plot::LearningCurveOptions lc;
  lc.plateau_episode = r.training.plateau_episode;
  lc.selected_episode = r.training.selected_episode;
  figure("learning_curve",
         plot::learningCurveSvg(r.training.episode_returns, r.training.test_episodes,
                                r.training.test_returns, lc));
  std::vector<plot::DialPattern> dials = {
      plot::dialPatternWithPolicy("model-based", r.model_based, r.training.extracted.curve)};
  if (!r.fine_tuned.pattern.muscles.empty()) {
    dials.push_back(
        plot::dialPatternWithPolicy("fine-tuned", r.fine_tuned.pattern, r.fine_tuned.curve));
  }
  if (emg) dials.push_back({"EMG-based", emg->pattern, {}});
  figure("patterns", plot::patternDialSvg(dials));
  std::vector<plot::CadenceTrace> session_traces;
  for (const SessionResult& s : r.sessions) {
    session_traces.push_back(
        traceOf(std::to_string(s.plan.ordinal) + ": " + s.plan.adjustment.name, s.recording));
  }
  plot::CadenceChartOptions sc;
  sc.title = "Cadence in the ten sessions";
  figure("session_cadence", plot::cadenceTracesSvg(session_traces, sc));
  std::vector<plot::CadenceTrace> evaluation_traces;
  for (const Evaluation& e : r.evaluations) {
    evaluation_traces.push_back(traceOf(e.label, e.recording));
  }
  plot::CadenceChartOptions ec_options;
  ec_options.title = "Cadence in the evaluations";
  ec_options.regions.push_back({0.0, 5.0, "start-up (not averaged)", ""});
  figure("evaluation_cadence", plot::cadenceTracesSvg(evaluation_traces, ec_options));
  // the project database is live beside the report (written by the stages, not here)
  if (!options.database.empty()) c.files.emplace_back("database", options.database);
  // report last: it lists the files
  text("report.json", reportJson(r, c));
  if (!failure.empty()) {
    fs::remove_all(staging, ec);
    return Error{failure};
  }
  // move into place: the whole folder when DIR is new, else file by file (each rename
  // is atomic; a re-run replaces its own files)
  if (!fs::exists(out)) {
    fs::rename(staging, out, ec);
    if (ec) {
      fs::remove_all(staging, ec);
      return Error{"cannot move the output into " + out.string() + ": " + ec.message()};
    }
    return written;
  }
  for (const std::string& rel : written) {
    fs::create_directories((out / rel).parent_path(), ec);
    fs::remove(out / rel, ec);
    fs::rename(staging / rel, out / rel, ec);
    if (ec) {
      fs::remove_all(staging, ec);
      return Error{"cannot move " + rel + " into " + out.string() + ": " + ec.message()};
    }
  }
  fs::remove_all(staging, ec);
  return written;
}

}  // namespace fes::pipeline
