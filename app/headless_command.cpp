#include "headless_command.h"

#include <QCommandLineParser>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "cli_input.h"
#include "dds/dds_rig_spec.h"
#include "emg/emg_pattern.h"
#include "emg/emg_recording.h"
#include "exit_codes.h"
#include "headless_rig.h"
#include "headless_stop.h"
#include "interrupt_stop.h"
#include "pattern_text.h"
#include "pipeline/pipeline.h"
#include "pipeline/pipeline_output.h"
#include "pipeline_cli_options.h"
#include "png_export.h"
#include "progress_bar.h"
#include "project/approved_base.h"
#include "project/run_settings_json.h"
#include "project/stages.h"
#include "project/test_kill_hook.h"
#include "resource_paths.h"
#include "safety/progress_relay.h"
#include "safety/real_time_thread.h"
#include "session/recording_csv.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::app {
namespace {

int invalid(const std::string& message) { return reportInvalidInput("--headless", message); }

int failure(const std::string& message) {
  std::cerr << "fescycle: " << message << "\n";
  return kExitFailure;
}

constexpr const char* kProjectFile = "fescycle.db";

struct HeadlessRun {
  project::RiderProject project;
  store::RowId run = 0;
  std::string how;  // "new run 2 ..." / "resuming run 1 ..."
};

// An error of openHeadlessRun: invalid input (exit 2, nothing written) or a failure.
struct OpenError {
  std::string message;
  bool invalid = false;
};

// "measure, model, training, session 1-3": the stages a run has completed
std::string completedText(const project::NextStage& next, int sessions) {
  using project::StageId;
  std::vector<std::string> done;
  const StageId order[] = {StageId::measure, StageId::model, StageId::training};
  for (const StageId stage : order) {
    if (next.stage > stage) done.emplace_back(project::toString(stage));
  }
  const int rode = next.stage == StageId::session  ? next.session_ordinal - 1
                   : next.stage > StageId::session ? sessions
                                                   : 0;
  if (rode > 0) done.push_back(rode == 1 ? "session 1" : "sessions 1-" + std::to_string(rode));
  if (next.stage > StageId::finetuning) done.emplace_back("finetuning");
  std::string text;
  for (const std::string& d : done) text += (text.empty() ? "" : ", ") + d;
  return text.empty() ? "none" : text;
}

std::string stageText(const project::NextStage& next) {
  std::string text = project::toString(next.stage);
  if (next.stage == project::StageId::session) {
    text.append(" ").append(std::to_string(next.session_ordinal));
  }
  return text;
}

// Opens DIR/fescycle.db (creating DIR and the project when new) and picks the run: the
// newest one when it is unfinished and began with these settings and this setup (an
// unfinished run with other settings is refused: invalid input), else a new one.
class OpenResult {
 public:
  OpenResult(HeadlessRun run) : run_(std::move(run)) {}      // NOLINT
  OpenResult(OpenError error) : error_(std::move(error)) {}  // NOLINT
  explicit operator bool() const { return run_.has_value(); }
  HeadlessRun& value() { return *run_; }
  const std::string& error() const { return error_.message; }
  const OpenError* operator->() const { return &error_; }

 private:
  std::optional<HeadlessRun> run_;
  OpenError error_;
};

OpenResult openHeadlessRun(const std::string& out_dir, const Setup& setup,
                           const project::RunSettings& settings) {
  namespace fs = std::filesystem;
  const std::string path = (fs::path(out_dir) / kProjectFile).string();
  std::error_code ec;
  if (fs::exists(path, ec)) {
    auto opened = project::RiderProject::open(path);
    // a file that is not a usable project (damaged, not SQLite, another schema) is bad
    // input: refused with exit 2, and the file is left as it was
    if (!opened) return OpenError{opened.error(), true};
    project::RiderProject p = std::move(opened).value();
    auto current = p.currentRun();
    if (!current) return OpenError{current.error(), false};
    if (current.value()) {
      const store::RowId run = *current.value();
      auto next = project::nextStage(p, run);
      auto stored = p.runSettings(run);
      auto stored_setup = p.runSetup(run);
      // killed while its report files were written: the finished run's set is written
      // again (from the project), not a new run started
      if (next && stored && stored_setup && next->stage == project::StageId::done &&
          !pipeline::outputsComplete(out_dir, run) &&
          project::firstSettingDifference(stored.value(), settings).empty() &&
          toJson(stored_setup.value()) == toJson(setup)) {
        HeadlessRun chosen{std::move(p), run, ""};
        chosen.how = "run " + std::to_string(run) + " of " + path +
                     " is complete but its report files in " + out_dir +
                     " are not (interrupted while they were written): writing them again "
                     "from the project";
        return chosen;
      }
      // a run of an older fescycle (no stage records) cannot be resumed: a new run follows
      if (next && stored && stored_setup && next->stage != project::StageId::done) {
        std::string difference = project::firstSettingDifference(stored.value(), settings);
        if (difference.empty() && toJson(stored_setup.value()) != toJson(setup)) {
          difference =
              "--setup: the setup differs from the run's ('" + stored_setup.value().name + "')";
        }
        if (!difference.empty()) {
          return OpenError{path + ": run " + std::to_string(run) +
                               " is unfinished (next: " + stageText(next.value()) +
                               ") and began with other settings: " + difference +
                               ". Re-run with the same options to continue it, or choose "
                               "another --out",
                           true};
        }
        HeadlessRun chosen{std::move(p), run, ""};
        chosen.how = "resuming run " + std::to_string(run) + " of " + path +
                     "; completed stages (skipped): " +
                     completedText(next.value(), settings.options.plan.sessions) +
                     "; next: " + stageText(next.value());
        return chosen;
      }
    }
    auto run = project::measureStage(p, setup, settings);
    if (!run) return OpenError{run.error(), false};
    HeadlessRun chosen{std::move(p), run.value(), ""};
    chosen.how =
        "new run " + std::to_string(run.value()) + " in " + path + " (earlier runs are kept)";
    return chosen;
  }
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
    return OpenError{"--out = " + out_dir + " is a file; --out names a folder (created if needed)",
                     true};
  }
  fs::create_directories(out_dir, ec);
  if (ec) return OpenError{"cannot create " + out_dir + ": " + ec.message(), false};
  auto created = project::RiderProject::create(path, "virtual cyclist " + settings.rig_spec);
  if (!created) return OpenError{created.error(), false};
  project::RiderProject p = std::move(created).value();
  auto run = project::measureStage(p, setup, settings);
  if (!run) return OpenError{run.error(), false};
  HeadlessRun chosen{std::move(p), run.value(), ""};
  chosen.how = "new project " + path + ", run " + std::to_string(run.value());
  return chosen;
}

// What the stage in progress has ridden so far, sample by sample, with the stimulation
// the safety layer forwarded (the test hook's sample count; a session cut short is kept
// by its stage in the project as stopped early, app/headless_stop.h).
struct RideSoFar {
  project::NextStage stage;
  session::Recording recording;
};

// A TEST HOOK, not part of the method: FESCYCLE_TEST_WAIT_AT=session:<k>:<sample> makes the
// session thread, at that sample (1-based) of session k, say so on stderr and wait (up to
// 60 s) while stimulating for the cancellation a signal brings, so a test can send SIGINT /
// SIGTERM from outside at a known point of a session (the fast virtual rig rides a session
// in a fraction of a second). Unset or unparseable: no hook.
struct TestWaitHook {
  int session = 0, sample = 0;
  TestWaitHook() {
    const char* value = std::getenv("FESCYCLE_TEST_WAIT_AT");
    if (value == nullptr || std::sscanf(value, "session:%d:%d", &session, &sample) != 2 ||
        session <= 0 || sample <= 0) {
      session = sample = 0;
    }
  }
  void wait(const project::NextStage& stage, std::size_t samples,
            const std::atomic<bool>* cancel) const {
    if (stage.stage != project::StageId::session || stage.session_ordinal != session ||
        samples != static_cast<std::size_t>(sample)) {
      return;
    }
    std::fprintf(stderr, "\nfescycle: FESCYCLE_TEST_WAIT_AT: waiting at session %d sample %d\n",
                 session, sample);
    std::fflush(stderr);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!cancel->load() && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
};

// Runs every remaining stage of the run, each with a progress bar; returns the model
// build time (for the report). Stops after the stage in progress when *cancel is set.
// A session the safety layer stopped (a stop the rig cleared) is kept as stopped early by
// its stage and ridden again; stopped max_session_stops times in a row, the run ends here
// with *stopped_too_often set (the error says which session, how often and why).
Result<double> runStages(project::RiderProject& p, store::RowId run, HeadlessRig& rig,
                         const std::atomic<bool>* cancel, devices::SafetyLayer& layer,
                         const session::StimulationSettings& stimulation, RideSoFar* so_far,
                         const std::function<std::string()>& stop_cause, int max_session_stops,
                         bool* stopped_too_often) {
  project::TestKillHook kill_hook;
  const TestWaitHook wait_hook;
  bool said_real_time = false;
  int stops_in_a_row = 0;  // of the session in progress, in this command
  for (;;) {
    if (cancel->load()) return Error{"interrupted"};
    auto next = project::nextStage(p, run);
    if (!next) return Error{next.error()};
    if (next->stage == project::StageId::done) break;
    const std::string name = stageText(next.value());
    ProgressBar bar(name);
    const auto t0 = std::chrono::steady_clock::now();
    project::StageContext context;
    context.cancel = cancel;
    context.stop_cause = stop_cause;  // a session cut short by a signal is kept, with it
    so_far->stage = next.value();
    so_far->recording = {};
    so_far->recording.session = name;
    // on the session thread, right after each update's send: what the layer forwarded
    context.ride = [so_far, &layer, &stimulation, &wait_hook, cancel](
                       double time_s, double cadence_rpm, double crank_angle_deg) {
      session::RecordingSample s;
      s.time_s = time_s;
      s.cadence_rpm = cadence_rpm;
      s.crank_angle_deg = crank_angle_deg;
      const session::StimulationCommand& sent = layer.lastSent();
      for (int g = 0; g < kMuscleGroupCount; ++g) {
        s.stimulation_right[static_cast<size_t>(g)] = session::intensityOf(stimulation, sent, g);
        s.stimulation_left[static_cast<size_t>(g)] =
            session::intensityOf(stimulation, sent, kMuscleGroupCount + g);
      }
      so_far->recording.samples.push_back(s);
      wait_hook.wait(so_far->stage, so_far->recording.samples.size(), cancel);
    };
    // drawn by a normal-priority thread: no I/O on a session loop (safety/progress_relay.h)
    auto relay = std::make_unique<devices::ProgressRelay<devices::ProgressUpdate>>(
        [&bar](const devices::ProgressUpdate& u) { bar.update(u.fraction, u.detail, u.eta_s); });
    context.progress = [&relay, t0](double fraction, const std::string& message) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      relay->postInPlace([&](devices::ProgressUpdate& u) {
        u.fraction = fraction;
        u.detail.assign(message);
        u.eta_s = fraction > 0.02 ? elapsed / fraction * (1.0 - fraction) : -1.0;
      });
    };
    kill_hook.arm(&context, next.value());
    kill_hook.armCommit(p.store(), next.value());
    // a stage that rides real devices runs SCHED_FIFO (when permitted): a session loop
    // waiting for a core would trip the 100-ms lapse rule, a false safety stop
    std::optional<devices::RealTimeThreadScope> real_time;
    if (rig.realTime() &&
        (next->stage == project::StageId::session || next->stage == project::StageId::evaluation)) {
      real_time.emplace(devices::kSessionLoopPriority);
      if (!real_time->active() && !said_real_time) {
        std::cerr << "fescycle: sessions run with " << real_time->description()
                  << " (SCHED_FIFO needs root or CAP_SYS_NICE): a busy machine can delay "
                     "the session loop into a false safety stop\n";
      }
      said_real_time = true;
    }
    const auto outcome = project::runNextStage(p, run, rig, context);
    real_time.reset();
    relay.reset();                     // its last draw before the stage's closing line
    p.store().setCommitHook(nullptr);  // the hook's kill point was this stage's commit
    if (cancel->load()) {
      bar.finish("interrupted");
      return Error{"interrupted"};
    }
    if (!outcome) {
      bar.finish("failed");
      return Error{outcome.error()};
    }
    bar.finish(outcome->summary);
    if (!outcome->stopped) {
      stops_in_a_row = 0;
      continue;
    }
    const int k = outcome->completed.session_ordinal;
    if (++stops_in_a_row >= max_session_stops) {
      *stopped_too_often = true;
      return Error{"session " + std::to_string(k) + " was stopped by the safety layer " +
                   std::to_string(stops_in_a_row) +
                   " times in a row (the last: " + outcome->stop_reason +
                   "); each ride is kept in the project as stopped early, none is one of the "
                   "run's sessions. The method ends here: check the rider and the rig, then "
                   "the same command rides session " +
                   std::to_string(k) + " again"};
    }
    std::cerr << "fescycle: session " << k << " stopped by the safety layer ("
              << outcome->stop_reason << "), stop " << stops_in_a_row << " of at most "
              << max_session_stops << " in a row; riding it again after its rest\n";
  }
  auto completions = p.store().stageCompletions(run);
  if (!completions) return Error{completions.error()};
  double model_s = 0.0;
  for (const auto& c : completions.value()) {
    if (c.record.stage == "model") model_s = c.record.wall_s;
  }
  return model_s;
}

// report.json of a run whose sessions varied an approved pattern gets "approved_base": the
// pattern, the approval (who, when, checksum). Absent for a run without one. Applied to the
// report's text before it is written (with the rest of the set, never rewritten in place).
Result<std::string> noteApprovedBase(const project::RiderProject& p, store::RowId run,
                                     const std::string& report_json) {
  auto settings = p.runSettings(run);
  if (!settings) return Error{settings.error()};
  if (!settings->base_pattern_id) return report_json;
  nlohmann::ordered_json report;
  try {
    report = nlohmann::ordered_json::parse(report_json);
  } catch (const std::exception& e) {
    return Error{std::string("report.json: ") + e.what()};
  }
  nlohmann::ordered_json base;
  base["pattern_id"] = *settings->base_pattern_id;
  auto pattern = p.store().loadPattern(*settings->base_pattern_id);
  if (!pattern) return Error{pattern.error()};
  base["pattern_name"] = pattern->record.pattern.name;
  base["used_for_sessions"] = true;
  if (settings->base_approval_id) {
    auto approvals = p.store().approvals();
    if (!approvals) return Error{approvals.error()};
    for (const auto& a : approvals.value()) {
      if (a.id != *settings->base_approval_id) continue;
      base["approval_id"] = a.id;
      base["therapist"] = a.record.therapist;
      base["approved_at"] = a.record.approved_at;
      base["note"] = a.record.note;
      base["checksum_fnv1a64"] = a.record.checksum;
    }
  }
  report["approved_base"] = base;
  return report.dump(2) + "\n";
}

}  // namespace

int runHeadlessCommand(const QStringList& arguments) {
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "The whole method without a display: model, SAC, ten sessions on the rider, CQL "
      "fine-tuning, 30-s evaluations, as stages over the rider project DIR/fescycle.db (a "
      "re-run continues an unfinished run where it stopped); then report, patterns, "
      "recordings and plots in DIR, regenerated from the project.");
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
  const QCommandLineOption start_check_opt(
      "start-check-angles",
      "The start check after the evaluations: both patterns ride 10 s from this many crank "
      "angles (3: 60, 180 and 300 deg), and a fine-tuned pattern that does not start the rider "
      "where the model-based one does is not "
      "recommended. 0-32; 0 = no check (on a real rig each ride takes a 5-min rest).",
      "N", "3");
  const QCommandLineOption svg_only_opt("no-png", "Write the plots as SVG only.");
  const QCommandLineOption emg_opt("emg",
                                   "EMG recording (fescycle emg format): its pattern is "
                                   "evaluated beside the others.",
                                   "FILE.csv");
  const QCommandLineOption devices_opt(
      "devices",
      "The rig: virtual (the in-process virtual cyclist) or dds (the bike and stimulator on "
      "the DDS device bus, e.g. fescycle-bike-sim; --cyclist is then the bike's).",
      "virtual|dds", "virtual");
  const QCommandLineOption domain_opt("domain", "DDS domain id, 0-232 (--devices dds).", "N", "0");
  const QCommandLineOption dds_profile_opt(
      "dds-profile", "Fast DDS XML profile (--devices dds; default resources/dds/loopback.xml).",
      "FILE");
  const PipelineCliOptions method;
  parser.addOptions({headless_opt, setup_opt, muscles_opt, seed_opt, cyclist_opt, out_opt,
                     evaluation_opt, start_check_opt, svg_only_opt, emg_opt, devices_opt,
                     domain_opt, dds_profile_opt});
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
  if (!parseBoundedInteger(parser.value(start_check_opt), 0, pipeline::kMaxStartCheckAngles,
                           &options.start_check_angles)) {
    return invalid("--start-check-angles = " + parser.value(start_check_opt).toStdString() +
                   " is outside the allowed range [0, " +
                   std::to_string(pipeline::kMaxStartCheckAngles) + "]");
  }
  const std::string setup_path = parser.value(setup_opt).toStdString();
  const auto setup = loadSetup(setup_path);
  if (!setup) return invalid(setup.error());
  if (const auto model = CyclingModel::build(setup.value(), ModelOptions{}, setup_path); !model) {
    return invalid(model.error());
  }
  if (parser.isSet(emg_opt)) {
    const auto recording = emg::loadEmgRecording(parser.value(emg_opt).toStdString());
    if (!recording) return invalid(recording.error());
    const auto emg_result = emg::emgPattern(recording.value());
    if (!emg_result) return invalid(emg_result.error());
    options.emg_pattern = emg_result->pattern;
    options.emg_pattern->name = "EMG-based";
  }
  if (const std::string problem = pipeline::validatePipelineOptions(options); !problem.empty()) {
    return invalid(problem);
  }
  const std::string cyclist = parser.value(cyclist_opt).toStdString();
  // the layer enforces the rider's configured stimulation, not the device's range
  const auto limits = devices::limitsFromSettings(options.stimulation, "stimulation settings");
  if (!limits) return invalid(limits.error());
  const std::string devices_kind = parser.value(devices_opt).toStdString();
  if (devices_kind != "virtual" && devices_kind != "dds") {
    return invalid("--devices = '" + devices_kind + "' is not one of virtual, dds");
  }
  devices::DdsOptions dds_options;
  if (devices_kind == "dds") {
    const auto text = [&](const QCommandLineOption& o) -> std::optional<std::string> {
      if (!parser.isSet(o)) return std::nullopt;
      return parser.value(o).toStdString();
    };
    if (auto e = devices::parseDdsOptions(text(domain_opt), text(dds_profile_opt), resourcesDir(),
                                          &dds_options);
        !e.empty()) {
      return invalid(e);
    }
  }
  auto rig = devices_kind == "dds"
                 ? HeadlessRig::dds(dds_options, limits.value())
                 : HeadlessRig::virtualCyclist(setup.value(), cyclist, options.stimulation,
                                               limits.value());
  if (!rig) {
    const std::string& e = rig.error();
    return e.rfind("--", 0) == 0 ? invalid(e) : failure(e);
  }
  project::RunSettings settings;
  settings.options = options;
  // a run on the bus is not continued on the virtual cyclist, nor the other way round; the
  // bus's domain (and a profile given) is stored, so the wizard can continue it there
  settings.rig_spec = devices_kind == "dds"
                          ? devices::ddsRigSpec(dds_options.domain, parser.isSet(dds_profile_opt)
                                                                        ? dds_options.profile_path
                                                                        : std::string())
                          : cyclist;
  settings.label = "headless";

  // the rider project: DIR/fescycle.db, continued where an earlier command stopped
  const std::string out_dir = parser.value(out_opt).toStdString();
  // the staging folders (.DIR.partial-PID) of a fescycle killed while writing its report
  for (const std::string& stale : pipeline::removeStaleStaging(out_dir)) {
    std::cerr << "fescycle: removed " << stale << " (left by a fescycle that was killed)\n";
  }
  auto chosen = openHeadlessRun(out_dir, setup.value(), settings);
  if (!chosen) return chosen->invalid ? invalid(chosen.error()) : failure(chosen.error());
  HeadlessRun& session = chosen.value();
  std::cerr << "fescycle: setup '" << setup->name << "', " << options.muscles << " muscles, seed "
            << options.seed << ", rider: " << rig.value()->describe() << "\n";
  std::cerr << "fescycle: " << session.how << "\n";
  // schema 3: a run started while a pattern is approved varies that pattern in its sessions
  auto base_text = project::runBaseText(session.project, session.run);
  if (!base_text) return failure(base_text.error());
  if (!base_text->empty()) {
    std::cerr << "fescycle: " << base_text.value() << "\n";
  } else if (auto unused = project::approvedBase(session.project, settings);
             unused && !unused->pattern_id && !unused->message.empty()) {
    std::cerr << "fescycle: " << unused->message << "\n";
  }

  // Ctrl-C / SIGTERM: all channels stop FIRST (the layer's emergency path, on the watcher
  // thread, without waiting for the session loop), then the stage in progress is cancelled
  devices::SafetyLayer& layer = rig.value()->safety();
  std::atomic<bool> cancel{false};
  RideSoFar so_far;
  InterruptStop interrupt([&layer, &cancel](int signal) {
    layer.emergencyStop("interrupted by " + signalName(signal));
    cancel.store(true);
  });
  if (!interrupt.error().empty()) return failure(interrupt.error());
  bool stopped_too_often = false;
  const auto ran = runStages(
      session.project, session.run, *rig.value(), &cancel, layer, options.stimulation, &so_far,
      [&interrupt] { return signalName(interrupt.signal()); }, options.max_session_stops,
      &stopped_too_often);
  if (interrupt.signal() != 0) {
    auto next = project::nextStage(session.project, session.run);
    if (!next) return failure(next.error());
    return reportInterruption(interrupt, layer, session.project, session.run, next.value());
  }
  if (!ran && stopped_too_often) {
    std::cerr << "fescycle: " << ran.error() << "\n";
    return kExitSafetyStop;
  }
  if (!ran && layer.latched()) {
    // a safety stop the rig cannot clear (the bus's devices lost): kept, said, exit 3
    auto next = project::nextStage(session.project, session.run);
    if (!next) return failure(next.error());
    return reportSafetyStop(*rig.value(), session.project, session.run, next.value(), ran.error());
  }
  if (!ran) return failure(ran.error());

  // the report files, regenerated from the project
  auto result = project::loadRunResult(session.project, session.run);
  if (!result) return failure(result.error());
  auto run_setup = session.project.runSetup(session.run);
  if (!run_setup) return failure(run_setup.error());
  pipeline::ReportContext context;
  context.version = FES_VERSION;
  context.setup_source = setup_path;
  context.setup = run_setup.value();
  context.rider_spec = settings.rig_spec;
  context.options = settings.options;
  context.options.progress = nullptr;
  context.model_build_s = ran.value();
  pipeline::OutputOptions output;
  output.out_dir = out_dir;
  output.database = kProjectFile;
  output.run_id = session.run;
  output.amend_report = [&session](const std::string& report_json) {
    return noteApprovedBase(session.project, session.run, report_json);
  };
  project::TestKillHook output_kill_hook;
  output.step = output_kill_hook.outputStep();
  if (!parser.isSet(svg_only_opt)) {
    output.png = [](const std::string& svg, const std::string& path) {
      return writePng(svg, path, 1000);
    };
  }
  const auto written = pipeline::writePipelineOutputs(result.value(), context, output);
  if (!written) {
    std::cerr << "fescycle: " << written.error() << " (no report file written; the project "
              << "database keeps every completed stage)\n";
    return kExitFailure;
  }
  if (!base_text->empty()) std::printf("approved pattern: %s\n", base_text->c_str());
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
  if (r.start_check) std::printf("%s\n", pipeline::describeStartCheck(*r.start_check).c_str());
  if (const pipeline::Evaluation* best = pipeline::recommended(r)) {
    std::printf("recommended: %s (rode fastest%s; the therapist approves the pattern to use)\n",
                best->label.c_str(),
                r.start_check ? " of the patterns the start check allows" : "");
  }
  std::printf(
      "%zu sessions, %zu transitions; timings: train %.1f s, sessions %.1f s, "
      "fine-tune %.1f s, evaluation %.1f s, total %.1f s\n",
      r.sessions.size(), r.transitions.size(), r.timings.train_s, r.timings.sessions_s,
      r.timings.finetune_s, r.timings.evaluation_s, r.timings.total_s + ran.value());
  std::printf("report: %s/report.json (%zu files); project: %s/%s (run %lld)\n", out_dir.c_str(),
              written->size(), out_dir.c_str(), kProjectFile, static_cast<long long>(session.run));
  return kExitOk;
}

}  // namespace fes::app
