// `fescycle` with no arguments on a display opens the wizard: a real X server (Xvfb), a
// fresh HOME, the real binary, and the window as the X server sees it (xwininfo): its
// title "FES Cycle" and its size. A screenshot of the screen is kept for people to look at.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "support/cli_run.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A child process, killed (SIGKILL) and reaped when this goes out of scope.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::vector<std::string>& env,
        int stdout_fd = -1) {
    std::vector<char*> args, envp;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (stdout_fd >= 0) posix_spawn_file_actions_adddup2(&actions, stdout_fd, 3);
    if (posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  [[nodiscard]] pid_t pid() const { return pid_; }
  // still running?
  [[nodiscard]] bool running() const { return pid_ > 0 && ::waitpid(pid_, nullptr, WNOHANG) == 0; }

 private:
  pid_t pid_ = -1;
};

std::vector<std::string> environmentWith(const std::vector<std::string>& overrides) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const std::string key = entry.substr(0, entry.find('='));
    bool replaced =
        key == "QT_QPA_PLATFORM" || key == "WAYLAND_DISPLAY" || key.rfind("XDG_", 0) == 0;
    for (const auto& o : overrides) replaced = replaced || o.substr(0, o.find('=')) == key;
    if (!replaced) env.push_back(entry);
  }
  env.insert(env.end(), overrides.begin(), overrides.end());
  return env;
}

std::string capture(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buffer[4096];
    size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) out.append(buffer, n);
    ::pclose(p);
  }
  return out;
}

TEST(GuiWindow, NoArgumentsOnADisplayOpensTheWizardWindow) {
  const fs::path home = fes::testing::scratchPath("gui_window", "home");
  fs::remove_all(home);
  fs::create_directories(home);

  // Xvfb picks a free display itself and writes its number to fd 3
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  Child xvfb({"Xvfb", "-displayfd", "3", "-screen", "0", "1280x800x24", "-nolisten", "tcp"},
             environmentWith({}), pipe_fds[1]);
  ::close(pipe_fds[1]);
  ASSERT_GT(xvfb.pid(), 0) << "Xvfb did not start (package xvfb)";
  std::string display_number;
  char c = 0;
  while (::read(pipe_fds[0], &c, 1) == 1 && c != '\n') display_number += c;
  ::close(pipe_fds[0]);
  ASSERT_FALSE(display_number.empty()) << "Xvfb reported no display";
  const std::string display = ":" + display_number;

  const auto t0 = Clock::now();
  Child app({FES_BIN}, environmentWith(
                           {"DISPLAY=" + display, "HOME=" + home.string(), "QT_QPA_PLATFORM=xcb"}));
  ASSERT_GT(app.pid(), 0);

  // the window as the X server knows it: 0x... "FES Cycle": ("fescycle" ...)  1280x800+0+0
  const std::regex window(R"re(0x[0-9a-f]+ "FES Cycle": \([^)]*\)\s+(\d+)x(\d+)\+)re");
  std::smatch match;
  std::string tree;
  bool found = false;
  while (!found && Clock::now() - t0 < std::chrono::seconds(60) && app.running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    tree = capture("DISPLAY=" + display + " xwininfo -root -tree 2>/dev/null");
    found = std::regex_search(tree, match, window);
  }
  ASSERT_TRUE(found) << "no top-level window titled \"FES Cycle\" within 60 s; the X tree:\n"
                     << tree;
  const double shown_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const int width = std::stoi(match[1]), height = std::stoi(match[2]);
  std::printf("window \"FES Cycle\" %dx%d on %s, shown %.2f s after start\n", width, height,
              display.c_str(), shown_s);
  EXPECT_GE(width, 1024);
  EXPECT_GE(height, 640);
  // let it paint, then keep a picture of the screen for people to look at
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const fs::path shot = fes::testing::scratchPath("gui_window", "welcome.png");
  if (std::system(
          ("DISPLAY=" + display + " import -window root " + shot.string() + " >/dev/null 2>&1")
              .c_str()) == 0) {
    std::printf("screenshot: %s\n", shot.string().c_str());
  }
  EXPECT_TRUE(app.running()) << "fescycle exited while its window was up";
}

}  // namespace
