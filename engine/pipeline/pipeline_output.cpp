#include "pipeline/pipeline_output.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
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

// ".DIR.partial-" : the staging folders' names beside DIR, followed by the writer's PID
std::string stagingPrefix(const fs::path& out) {
  return "." + out.filename().string() + ".partial-";
}

fs::path normalised(const std::string& out_dir) { return fs::path(out_dir).lexically_normal(); }

fs::path parentOf(const fs::path& out) {
  return out.has_parent_path() ? out.parent_path() : fs::path(".");
}

struct Manifest {
  bool found = false;
  std::int64_t run = 0;
  bool complete = false;
  std::vector<std::string> files;
};

Manifest readManifest(const fs::path& out) {
  Manifest m;
  std::ifstream in(out / kOutputManifest);
  if (!in) return m;
  std::stringstream text;
  text << in.rdbuf();
  try {
    const auto j = nlohmann::json::parse(text.str());
    if (j.value("format", "") != "fescycle.outputs/1") return m;
    m.run = j.value("run", std::int64_t{0});
    m.complete = j.value("complete", false);
    for (const auto& f : j.at("files")) m.files.push_back(f.get<std::string>());
    m.found = true;
  } catch (const std::exception&) {
    // a damaged manifest (a crash cannot make one: it is replaced atomically) counts as none
    m = {};
  }
  return m;
}

std::string manifestText(std::int64_t run, bool complete, const std::vector<std::string>& files) {
  nlohmann::ordered_json j;
  j["format"] = "fescycle.outputs/1";
  j["run"] = run;
  j["complete"] = complete;
  j["files"] = files;
  return j.dump(2) + "\n";
}

// A file FES Cycle writes into DIR (for a folder from before manifests).
bool isOwnOutputName(const std::string& rel) {
  static const std::regex own(
      "report\\.json|patterns/(model_based|fine_tuned|emg|session_[0-9]{2})\\.json|"
      "recordings/(session_[0-9]{2}|evaluation_[A-Za-z0-9_-]+)\\.csv|"
      "plots/(learning_curve|patterns|session_cadence|evaluation_cadence)\\.(svg|png)");
  return std::regex_match(rel, own);
}

// The files of DIR the earlier output set consists of: the manifest's, else every file
// with one of FES Cycle's output names.
std::vector<std::string> earlierOutputs(const fs::path& out, const Manifest& manifest) {
  std::vector<std::string> files;
  std::error_code ec;
  if (manifest.found) {
    for (const auto& rel : manifest.files) {
      if (fs::is_regular_file(out / rel, ec)) files.push_back(rel);
    }
    return files;
  }
  if (fs::is_regular_file(out / "report.json", ec)) files.emplace_back("report.json");
  for (const char* sub : {"patterns", "recordings", "plots"}) {
    for (const auto& e : fs::directory_iterator(out / sub, ec)) {
      const std::string rel = std::string(sub) + "/" + e.path().filename().string();
      if (e.is_regular_file(ec) && isOwnOutputName(rel)) files.push_back(rel);
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A staging folder's writer is gone: no such process, or not a fescycle (a reused PID).
bool writerGone(pid_t pid) {
  if (pid <= 0) return true;
  if (::kill(pid, 0) != 0 && errno == ESRCH) return true;
  std::ifstream comm("/proc/" + std::to_string(pid) + "/comm");
  std::string name;
  if (!(comm >> name)) return false;  // cannot tell: keep it
  return name.rfind("fescycle", 0) != 0;
}

}  // namespace

bool outputsComplete(const std::string& out_dir, std::int64_t run_id) {
  const fs::path out = normalised(out_dir);
  const Manifest m = readManifest(out);
  std::error_code ec;
  if (!m.found) return fs::exists(out / "report.json", ec);
  return m.complete && m.run == run_id && fs::exists(out / "report.json", ec);
}

std::vector<std::string> removeStaleStaging(const std::string& out_dir) {
  const fs::path out = normalised(out_dir);
  const std::string prefix = stagingPrefix(out);
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parentOf(out), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || !e.is_directory(ec)) continue;
    const std::string digits = name.substr(prefix.size());
    const bool pid_like =
        !digits.empty() && digits.size() <= 9 &&
        std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    if (!pid_like) continue;
    const auto pid = static_cast<pid_t>(std::stol(digits));
    if (pid == ::getpid() || !writerGone(pid)) continue;
    std::error_code remove_ec;
    fs::remove_all(e.path(), remove_ec);
    if (!remove_ec) removed.push_back(e.path().string());
  }
  return removed;
}

Result<std::vector<std::string>> writePipelineOutputs(const PipelineResult& r, ReportContext c,
                                                      const OutputOptions& options) {
  std::error_code ec;
  const fs::path out = normalised(options.out_dir);
  const fs::path parent = parentOf(out);
  fs::create_directories(parent, ec);
  removeStaleStaging(options.out_dir);
  const fs::path staging = parent / (stagingPrefix(out) + std::to_string(::getpid()));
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
  std::string report = reportJson(r, c);
  if (options.amend_report && failure.empty()) {
    auto amended = options.amend_report(report);
    if (amended) {
      report = std::move(amended).value();
    } else {
      failure = amended.error();
    }
  }
  text("report.json", report);
  if (!failure.empty()) {
    fs::remove_all(staging, ec);
    return Error{failure};
  }
  const auto fail = [&](const std::string& message) -> Error {
    fs::remove_all(staging, ec);
    return Error{message};
  };
  // a new DIR: the whole folder at once, complete
  if (!fs::exists(out)) {
    const std::string m = manifestText(options.run_id, true, written);
    if (std::string e = writeTextFileAtomically((staging / kOutputManifest).string(), m);
        !e.empty()) {
      return fail(e);
    }
    fs::rename(staging, out, ec);
    if (ec) return fail("cannot move the output into " + out.string() + ": " + ec.message());
    return written;
  }
  // an existing DIR: the set is replaced whole. The manifest first names every file of
  // ours that may be in DIR until the end (the earlier set and this one) and says the set
  // is incomplete; report.json goes first and comes back last.
  const auto step = [&](const std::string& what) {
    if (options.step) options.step(what);
  };
  const std::vector<std::string> earlier = earlierOutputs(out, readManifest(out));
  const std::set<std::string> now(written.begin(), written.end());
  std::set<std::string> either(earlier.begin(), earlier.end());
  either.insert(written.begin(), written.end());
  const std::string manifest_path = (out / kOutputManifest).string();
  if (std::string e = writeTextFileAtomically(
          manifest_path, manifestText(options.run_id, false,
                                      std::vector<std::string>(either.begin(), either.end())));
      !e.empty()) {
    return fail(e);
  }
  step("manifest (incomplete)");
  fs::remove(out / "report.json", ec);
  if (ec) return fail("cannot remove " + (out / "report.json").string() + ": " + ec.message());
  step("remove report.json");
  for (const std::string& rel : earlier) {
    if (now.count(rel) || rel == "report.json") continue;
    fs::remove(out / rel, ec);
    if (ec) return fail("cannot remove " + (out / rel).string() + ": " + ec.message());
    step("remove " + rel);
  }
  const auto place = [&](const std::string& rel) -> std::string {
    fs::create_directories((out / rel).parent_path(), ec);
    fs::rename(staging / rel, out / rel, ec);  // atomic; replaces the earlier file
    if (ec) return "cannot move " + rel + " into " + out.string() + ": " + ec.message();
    step(rel);
    return {};
  };
  for (const std::string& rel : written) {
    if (rel == "report.json") continue;
    if (std::string e = place(rel); !e.empty()) return fail(e);
  }
  if (std::string e = place("report.json"); !e.empty()) return fail(e);
  if (std::string e =
          writeTextFileAtomically(manifest_path, manifestText(options.run_id, true, written));
      !e.empty()) {
    return fail(e);
  }
  step("manifest (complete)");
  fs::remove_all(staging, ec);
  return written;
}

}  // namespace fes::pipeline
