#include "pipeline/pipeline_output.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "core/file_io.h"
#include "pipeline/run_settings.h"
#include "plot/report_plots.h"
#include "session/recording_csv.h"
#include "store/store.h"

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

store::SessionRecord sessionRecord(store::RowId run_id, int ordinal, store::RowId pattern_id,
                                   store::RowId rider_id, store::SessionKind kind, double planned_s,
                                   double start_crank_deg, const ReportContext& c, double mean_rpm,
                                   double sd_rpm) {
  store::SessionRecord rec;
  rec.pipeline_run_id = run_id;
  rec.ordinal = ordinal;
  rec.pattern_id = pattern_id;
  rec.rider_id = rider_id;
  rec.kind = kind;
  rec.planned_s = planned_s;
  rec.start_crank_deg = start_crank_deg;
  rec.assisted = c.options.session.assisted_start;
  rec.mean_rpm = mean_rpm;
  rec.sd_rpm = sd_rpm;
  return rec;
}

// The project database of this run: every pattern, both trainings with their agents,
// every session with samples and transitions, and the evaluations.
Result<bool> writeDatabase(const PipelineResult& r, const ReportContext& c,
                           const std::string& path) {
  auto opened = store::Store::open(path);
  if (!opened) return Error{opened.error()};
  store::Store db = std::move(opened).value();
#define FES_TRY(var, expr)                     \
  auto var##_r = (expr);                       \
  if (!var##_r) return Error{var##_r.error()}; \
  const auto var = var##_r.value()
  FES_TRY(setup_id, db.insertSetup(c.setup));
  FES_TRY(model_id, db.insertModel({setup_id, "{}",
                                    "18 Hill-type muscles, " + std::to_string(c.options.muscles) +
                                        " stimulated groups per leg"}));
  FES_TRY(rider_id, db.insertRider({r.rig, std::nullopt, c.rider_spec}));
  store::PipelineRunRecord run;
  run.label = "headless";
  run.seed = static_cast<std::int64_t>(c.options.seed);
  run.setup_id = setup_id;
  run.settings_json = runSettingsJson(c.options);
  FES_TRY(run_id, db.insertPipelineRun(run));
  FES_TRY(model_based_id,
          db.insertPattern({r.model_based, store::PatternOrigin::model_based, std::nullopt}));
  store::TrainingRunRecord sac;
  sac.kind = store::TrainingKind::sac;
  sac.pipeline_run_id = run_id;
  sac.setup_id = setup_id;
  sac.model_id = model_id;
  sac.produced_pattern_id = model_based_id;
  sac.agent.assign(r.training.agent.begin(), r.training.agent.end());
  sac.wall_s = r.training.wall_s;
  sac.settings_json = sacSettingsJson(c.options);
  FES_TRY(sac_id, db.insertTrainingRun(sac));
  (void)sac_id;
  for (const SessionResult& s : r.sessions) {
    store::RowId pattern_id = model_based_id;
    if (s.plan.ordinal > 1) {
      FES_TRY(variant_id, db.insertPattern({s.plan.pattern, store::PatternOrigin::session_variant,
                                            model_based_id}));
      pattern_id = variant_id;
    }
    const store::SessionRecord rec =
        sessionRecord(run_id, s.plan.ordinal, pattern_id, rider_id, store::SessionKind::adjustment,
                      s.plan.seconds, s.plan.start_crank_deg, c, s.mean_rpm, s.sd_rpm);
    FES_TRY(session_id, db.insertSession(rec, s.recording));
    // the very transitions the fine-tuning used, this session's slice of them
    const auto first = r.transitions.begin() + static_cast<std::ptrdiff_t>(s.first_transition);
    const std::vector<rl::LegTransition> transitions(first, first + s.transitions);
    FES_TRY(rows, db.insertTransitions(session_id, transitions, 3 + c.options.muscles,
                                       c.options.muscles));
    (void)rows;
  }
  store::RowId fine_tuned_id = 0;
  if (!r.fine_tuned.pattern.muscles.empty()) {
    FES_TRY(id, db.insertPattern(
                    {r.fine_tuned.pattern, store::PatternOrigin::fine_tuned, model_based_id}));
    fine_tuned_id = id;
  }
  store::TrainingRunRecord cql;
  cql.kind = store::TrainingKind::cql;
  cql.pipeline_run_id = run_id;
  cql.setup_id = setup_id;
  cql.model_id = model_id;
  cql.from_pattern_id = model_based_id;
  if (fine_tuned_id > 0) cql.produced_pattern_id = fine_tuned_id;
  cql.agent.assign(r.finetune.agent.begin(), r.finetune.agent.end());
  cql.wall_s = r.finetune.wall_s;
  cql.settings_json = cqlSettingsJson(c.options);
  FES_TRY(cql_id, db.insertTrainingRun(cql));
  (void)cql_id;
  int ordinal = 0;
  for (const Evaluation& e : r.evaluations) {
    store::RowId pattern_id = model_based_id;
    if (e.label == "fine_tuned") pattern_id = fine_tuned_id;
    if (e.label == "emg") {
      FES_TRY(id, db.insertPattern({e.pattern, store::PatternOrigin::emg, std::nullopt}));
      pattern_id = id;
    }
    if (pattern_id == 0) continue;
    const store::SessionRecord rec = sessionRecord(
        run_id, ++ordinal, pattern_id, rider_id, store::SessionKind::evaluation,
        c.options.evaluation_s, c.options.evaluation_start_crank_deg, c, e.mean_rpm, e.sd_rpm);
    FES_TRY(session_id, db.insertSession(rec, e.recording));
    store::EvaluationRecord ev;
    ev.pipeline_run_id = run_id;
    ev.pattern_id = pattern_id;
    ev.rider_id = rider_id;
    ev.session_id = session_id;
    ev.duration_s = c.options.evaluation_s;
    ev.mean_rpm = e.mean_rpm;
    ev.sd_rpm = e.sd_rpm;
    FES_TRY(evaluation_id, db.insertEvaluation(ev));
    (void)evaluation_id;
  }
#undef FES_TRY
  return true;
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
  // database
  if (failure.empty()) {
    auto db = writeDatabase(r, c, (staging / "fescycle.db").string());
    if (!db)
      failure = "database: " + db.error();
    else
      written.push_back("fescycle.db");
    c.files.emplace_back("database", "fescycle.db");
  }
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
