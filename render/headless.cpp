#include "render/headless.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "render/x_display.hpp"

extern char** environ;

namespace quicksand::render {
namespace {

// Set in the run under xvfb-run, so that it never starts another one.
constexpr const char* kUnderXvfb = "QUICKSAND_UNDER_XVFB";

// Runs argv[1..] again under xvfb-run; the status of that run, or -1 with errno set. The search for
// a free display starts at a number of this process's own: from xvfb-run's usual 99, programs
// started together picked the same display, and one of them reached the other's server without
// its cookie.
int rerun_under_xvfb(int argc, char** argv, int attempt) {
  // This program's own path (xvfb-run is a shell script: /proc/self/exe would be its shell there).
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string first = std::to_string(100 + (static_cast<long>(getpid()) + 997L * attempt) % 30000);
  std::vector<std::string> args = {"xvfb-run", "-a", "-n", first, "-s", "-screen 0 1280x1024x24", self};
  for (int k = 1; k < argc; ++k) args.emplace_back(argv[k]);
  std::vector<char*> raw;
  for (std::string& a : args) raw.push_back(a.data());
  raw.push_back(nullptr);
  setenv(kUnderXvfb, "1", 1);
  pid_t child = 0;
  const int failed = posix_spawnp(&child, "xvfb-run", nullptr, nullptr, raw.data(), environ);
  unsetenv(kUnderXvfb);
  if (failed) {
    errno = failed;
    return -1;
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

int with_display(int argc, char** argv, const std::function<int(void* display)>& draw) {
  const char* display = std::getenv("DISPLAY");
  const bool under_xvfb = std::getenv(kUnderXvfb) != nullptr;
  if (display && *display) {
    if (void* d = open_display()) return draw(d);
    std::cerr << "quicksand: cannot connect to the X display '" << display << "' (tried 20 times)"
              << (under_xvfb ? " of xvfb-run" : ": unset DISPLAY to render under xvfb-run") << "\n";
    return under_xvfb ? kNoDisplayExit : 1;
  }
  if (under_xvfb) {
    std::cerr << "quicksand: xvfb-run started no X display (DISPLAY is unset)\n";
    return 1;
  }
  // Xvfb itself can fail to come up, and a connection to it can fail: a few whole tries.
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int status = rerun_under_xvfb(argc, argv, attempt);
    if (status < 0) {
      std::cerr << "quicksand: no X display (DISPLAY is unset) and xvfb-run cannot be started ("
                << std::strerror(errno) << "): install xvfb and xauth (apt-get install xvfb xauth) "
                << "or render under an X server\n";
      return 1;
    }
    if (status != kNoDisplayExit) return status;
  }
  std::cerr << "quicksand: no X display: xvfb-run's server refused every connection (4 tries)\n";
  return 1;
}

}  // namespace quicksand::render
