#pragma once
// Runs the fescycle binary (FES_BIN) as a user would and captures what it did: tests
// that go through the main binary (exit codes, messages, files).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fes::testing {

struct CliRun {
  int exit_code;
  std::string out, err;
};

// A per-process scratch folder for one test suite: <tmp>/<suite>_<pid>/<name>.
inline std::filesystem::path scratchPath(const std::string& suite, const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (suite + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `fescycle <args>`, its output captured through files in `scratch_dir`; `cd` into `cwd`
// first when given.
inline CliRun runFescycle(const std::string& args, const std::filesystem::path& scratch_dir,
                          const std::filesystem::path& cwd = {}) {
  std::filesystem::create_directories(scratch_dir);
  const std::string out = (scratch_dir / "stdout.txt").string();
  const std::string err = (scratch_dir / "stderr.txt").string();
  std::string cmd = std::string(FES_BIN) + " " + args + " >" + out + " 2>" + err;
  if (!cwd.empty()) cmd = "cd " + cwd.string() + " && " + cmd;
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

}  // namespace fes::testing
