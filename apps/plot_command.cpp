#include "plot_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "plot_script.hpp"

int plot_command(const std::string& out_dir, const std::vector<std::string>& runs) {
  namespace fs = std::filesystem;
  const fs::path script = fs::temp_directory_path() / ("quicksand-plot-" + std::to_string(getpid()) + ".py");
  {
    std::ofstream out(script);
    out << kPlotScript;
    if (!out) {
      std::cerr << "quicksand plot: cannot write " << script << "\n";
      return 1;
    }
  }
  // Debian's interpreter has Debian's matplotlib; another python3 on PATH may not.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args{python, script.string(), out_dir};
  args.insert(args.end(), runs.begin(), runs.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    execvp(argv[0], argv.data());
    std::cerr << "quicksand plot: cannot run " << python << " (needs python3-matplotlib)\n";
    _exit(127);
  }
  int status = 1;
  waitpid(child, &status, 0);
  fs::remove(script);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}
