// Issue 17, acceptance 2: every malformed input of the corpus (tests/bad_input/cases.json)
// through the real fescycle binary: every case by the first command that reads its kind,
// a few faults by each other reader (cases.json, "readers"). Each must give
// exit code 2 (no signal, no other code), ONE line on stderr naming the file, the field
// and what is allowed, and write nothing: the output folder and the input's folder are
// the same, byte for byte, before and after.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "project/rider_project.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// every file and folder under `root` (relative path -> content; folders -> "<dir>")
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  if (!fs::exists(root, ec)) return files;
  for (auto it = fs::recursive_directory_iterator(root, ec); it != fs::end(it); it.increment(ec)) {
    const std::string rel = fs::relative(it->path(), root).string();
    files[rel] = it->is_directory() ? std::string("<dir>") : slurp(it->path());
  }
  return files;
}

std::string differences(const std::map<std::string, std::string>& before,
                        const std::map<std::string, std::string>& after) {
  std::string text;
  for (const auto& [name, content] : after) {
    const auto was = before.find(name);
    if (was == before.end()) {
      text += " new: " + name + ";";
    } else if (was->second != content) {
      text += " changed: " + name + ";";
    }
  }
  for (const auto& [name, content] : before) {
    if (!after.contains(name)) text += " removed: " + name + ";";
  }
  return text;
}

struct ChildRun {
  pid_t pid = -1;
  std::chrono::steady_clock::time_point started;
  bool signalled = false;
  bool timed_out = false;
  int exit_code = -1;
  std::string err;
  double wall_s = 0.0;
};

// starts fescycle with `args`, its stdout and stderr into files of `io_dir`
ChildRun startFescycle(const std::vector<std::string>& args, const fs::path& io_dir) {
  const std::string out_file = (io_dir / "stdout.txt").string();
  const std::string err_file = (io_dir / "stderr.txt").string();
  ChildRun run;
  run.started = std::chrono::steady_clock::now();
  run.pid = fork();
  if (run.pid == 0) {
    if (!std::freopen(out_file.c_str(), "w", stdout) ||
        !std::freopen(err_file.c_str(), "w", stderr)) {
      _exit(126);
    }
    setenv("QT_QPA_PLATFORM", "offscreen", 1);
    unsetenv("FESCYCLE_TEST_KILL_AT");
    unsetenv("FESCYCLE_TEST_WAIT_AT");
    std::vector<std::string> argv_text{FES_BIN};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return run;
}

// true once the child ended (reaped); kills it after 20 s (a bad input accepted would
// start real work: training, sessions)
bool finished(ChildRun* run, const fs::path& io_dir) {
  int status = 0;
  pid_t done = waitpid(run->pid, &status, WNOHANG);
  if (done != run->pid) {
    if (std::chrono::steady_clock::now() - run->started < std::chrono::seconds(20)) return false;
    kill(run->pid, SIGKILL);
    waitpid(run->pid, &status, 0);
    run->timed_out = true;
  }
  run->wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - run->started).count();
  run->signalled = WIFSIGNALED(status);
  run->exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run->err = slurp(io_dir / "stderr.txt");
  return true;
}

std::string replaced(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos;
       at = text.find(key, at + value.size())) {
    text.replace(at, key.size(), value);
  }
  return text;
}

// ---- inputs made at test time (a property of the filesystem, or a database made by this
// build's own schema so that it stays current)

void execSql(const fs::path& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string message = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << sql << ": " << message;
}

void makeProject(const fs::path& path) {
  auto created = fes::project::RiderProject::create(path.string(), "bad-input corpus rider");
  ASSERT_TRUE(created) << created.error();
}

// The input `make` names, at `path` (`corpus_file`: the unreadable copy's content).
void makeInput(const std::string& make, const fs::path& path, const fs::path& corpus_file) {
  if (make == "directory") {
    fs::create_directories(path);
  } else if (make == "unreadable") {
    fs::copy_file(corpus_file, path);  // its permissions are taken away after the snapshot
  } else if (make == "db-truncated") {
    makeProject(path);
    const auto size = fs::file_size(path);
    fs::resize_file(path, size / 2);
  } else if (make == "db-newer-schema") {
    makeProject(path);
    execSql(path, "PRAGMA user_version = 99");
  } else if (make == "db-older-schema-number") {
    makeProject(path);
    execSql(path, "PRAGMA user_version = 1");
  } else if (make == "db-other-program") {
    execSql(path, "CREATE TABLE invoices (id INTEGER PRIMARY KEY, amount_eur REAL)");
  } else if (make == "db-wrong-types") {
    makeProject(path);
    // the runs table rebuilt with TEXT where the store reads integers and JSON
    execSql(path,
            "PRAGMA foreign_keys = OFF; DROP TABLE IF EXISTS pipeline_runs; CREATE TABLE "
            "pipeline_runs (id TEXT, created_at TEXT, label BLOB, seed TEXT, setup_id TEXT, "
            "settings_json BLOB, rider_id TEXT); INSERT INTO pipeline_runs VALUES ('one', 'x', "
            "x'00ff', 'seven', 'a', x'fffe', 'b')");
  } else if (make == "db-overwritten-page") {
    makeProject(path);
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096 * 2);
    const std::string garbage(4096, '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  } else {
    FAIL() << "unknown make '" << make << "'";
  }
}

// One run of fescycle on one bad input.
struct Job {
  std::string name, fault, where, input_name, make;
  json expect;
  fs::path input, input_dir, out_dir, io_dir;
  std::vector<std::string> args;
  std::map<std::string, std::string> input_before, out_before;
  ChildRun run;
};

// an "expect" entry: a text, or a list of texts any one of which will do
bool mentions(const std::string& line, const json& part) {
  if (part.is_string()) return line.find(part.get<std::string>()) != std::string::npos;
  for (const json& alternative : part) {
    if (line.find(alternative.get<std::string>()) != std::string::npos) return true;
  }
  return false;
}

std::vector<std::string> problemsOf(const Job& job) {
  std::vector<std::string> problems;
  const ChildRun& run = job.run;
  if (run.timed_out) problems.emplace_back("still running after 20 s (input accepted?)");
  if (run.signalled) problems.emplace_back("ended by a signal");
  if (run.exit_code != 2) problems.push_back("exit code " + std::to_string(run.exit_code));
  std::string line = run.err;
  if (!line.empty() && line.back() == '\n') line.pop_back();
  if (line.empty()) problems.emplace_back("nothing on stderr");
  if (line.find('\n') != std::string::npos) problems.emplace_back("more than one line");
  if (line.find(job.input_name) == std::string::npos) {
    problems.push_back("does not name the file " + job.input_name);
  }
  for (const json& part : job.expect) {
    if (!mentions(line, part)) problems.push_back("lacks " + part.dump());
  }
  if (const std::string d = differences(job.input_before, snapshot(job.input_dir)); !d.empty()) {
    problems.push_back("the input's folder changed:" + d);
  }
  if (const std::string d = differences(job.out_before, snapshot(job.out_dir)); !d.empty()) {
    problems.push_back("written to the output folder:" + d);
  }
  return problems;
}

TEST(BadInput, EveryCaseIsRefusedWithOneLineExitTwoAndNothingWritten) {
  const fs::path corpus = fs::path(FES_BAD_INPUT_DIR);
  std::ifstream manifest_in(corpus / "cases.json");
  ASSERT_TRUE(manifest_in) << "cannot read " << (corpus / "cases.json");
  const json manifest = json::parse(manifest_in);
  ASSERT_EQ(manifest.at("format"), "fescycle.bad-input-cases/1");
  const json& readers = manifest.at("readers");
  const fs::path scratch =
      fs::temp_directory_path() / ("fescycle_bad_input_" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  const bool root = ::geteuid() == 0;

  const auto t0 = std::chrono::steady_clock::now();
  int inputs = 0, skipped = 0;
  std::map<std::string, int> per_kind, per_fault;
  std::vector<Job> jobs;
  for (const json& c : manifest.at("cases")) {
    const std::string name = c.at("name");
    const std::string kind = c.at("kind");
    const std::string fault = c.at("fault");
    const std::string make = c.value("make", "");
    if (make == "unreadable" && root) {
      std::printf(
          "[ SKIPPED  ] %s: running as root (geteuid() == 0), which reads a file "
          "whatever its permissions; an unreadable file cannot be made here\n",
          name.c_str());
      ++skipped;
      continue;
    }
    ASSERT_TRUE(readers.contains(kind)) << name << ": no readers for kind " << kind;
    const fs::path corpus_file = c.contains("file") ? corpus / c.at("file").get<std::string>() : "";
    ++inputs;
    ++per_kind[kind];
    ++per_fault[fault];
    int reader_index = 0;
    for (const json& reader : readers.at(kind)) {
      ++reader_index;
      // the first reader of a kind gets every case, the others the faults they list ("all")
      const json only = reader.value("faults", json("all"));
      if (only != "all" && std::find(only.begin(), only.end(), fault) == only.end()) continue;
      Job job;
      job.name = name;
      job.fault = fault;
      job.make = make;
      job.expect = c.at("expect");
      job.input_name = c.value("input_name", corpus_file.empty() ? std::string("input")
                                                                 : corpus_file.filename().string());
      // a fresh folder per run: the input alone in its folder, an empty output folder
      const fs::path case_dir = scratch / (name + "." + std::to_string(reader_index));
      job.input_dir = case_dir / "input";
      job.out_dir = case_dir / "out";
      job.io_dir = case_dir / "io";
      fs::create_directories(job.input_dir);
      fs::create_directories(job.out_dir);
      fs::create_directories(job.io_dir);
      job.input = job.input_dir / job.input_name;
      if (make.empty()) {
        ASSERT_TRUE(fs::is_regular_file(corpus_file)) << name << ": missing " << corpus_file;
        fs::copy_file(corpus_file, job.input);
      } else {
        makeInput(make, job.input, corpus_file);
        if (::testing::Test::HasFatalFailure()) return;
      }
      std::string command_line;
      for (const json& a : reader.at("args")) {
        job.args.push_back(
            replaced(replaced(replaced(a.get<std::string>(), "{input}", job.input.string()),
                              "{input_dir}", job.input_dir.string()),
                     "{out}", job.out_dir.string()));
        command_line += " " + job.args.back();
      }
      job.where = name + " (" + fault + "): fescycle" + command_line;
      job.input_before = snapshot(job.input_dir);
      job.out_before = snapshot(job.out_dir);
      if (make == "unreadable") fs::permissions(job.input, fs::perms::none);
      jobs.push_back(std::move(job));
    }
  }

  // three at a time: most of a refused run is the process starting (loading Qt, Fast DDS)
  constexpr std::size_t kParallel = 3;
  std::vector<std::size_t> running;
  std::size_t next = 0;
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && running.size() < kParallel) {
      jobs[next].run = startFescycle(jobs[next].args, jobs[next].io_dir);
      ASSERT_GT(jobs[next].run.pid, 0) << "fork failed";
      running.push_back(next++);
    }
    std::erase_if(running, [&](std::size_t j) { return finished(&jobs[j].run, jobs[j].io_dir); });
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }

  double slowest_s = 0.0;
  std::string slowest;
  for (Job& job : jobs) {
    if (job.make == "unreadable") {
      fs::permissions(job.input, fs::perms::owner_read | fs::perms::owner_write);
    }
    const std::vector<std::string> problems = problemsOf(job);
    for (const std::string& problem : problems) ADD_FAILURE() << job.where << ": " << problem;
    if (!problems.empty())
      std::printf("  stderr of %s:\n%s\n", job.where.c_str(), job.run.err.c_str());
    if (job.run.wall_s > slowest_s) {
      slowest_s = job.run.wall_s;
      slowest = job.where;
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "bad inputs tried: %d (%zu runs of fescycle, %zu at a time; %d skipped) in %.1f s; "
      "slowest run %.2f s (%s)\n",
      inputs, jobs.size(), kParallel, skipped, wall_s, slowest_s, slowest.c_str());
  std::printf("per kind:");
  for (const auto& [kind, n] : per_kind) std::printf(" %s %d;", kind.c_str(), n);
  std::printf("\nper fault:");
  for (const auto& [fault, n] : per_fault) std::printf(" %s %d;", fault.c_str(), n);
  std::printf("\n");
  EXPECT_GE(inputs, 60);
  if (!::testing::Test::HasFailure() && std::getenv("FES_KEEP_BAD_INPUT_RUNS") == nullptr) {
    fs::remove_all(scratch);  // FES_KEEP_BAD_INPUT_RUNS=1 keeps every run's folder
  }
}

}  // namespace
