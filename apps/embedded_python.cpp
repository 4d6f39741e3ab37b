#include "embedded_python.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <utility>

#include "embedded_scripts.hpp"

namespace quicksand::apps {

int run_embedded_python(const std::string& command, const char* script,
                        const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::string stem = command;
  for (char& c : stem) c = (c == ' ') ? '-' : c;
  const fs::path folder = fs::temp_directory_path() / (stem + "-" + std::to_string(getpid()));
  const fs::path file = folder / "script.py";
  std::error_code ec;
  fs::create_directories(folder, ec);
  // Python puts the script's folder first on its path, so the script imports the modules there.
  std::vector<std::pair<fs::path, const char*>> files{{file, script}};
  for (const auto& [name, text] : kPythonModules) files.emplace_back(folder / name, text);
  for (const auto& [path, text] : files) {
    std::ofstream out(path);
    out << text;
    if (!out) {
      std::cerr << command << ": cannot write " << path << "\n";
      fs::remove_all(folder, ec);
      return 1;
    }
  }
  // Debian's interpreter has Debian's matplotlib; another python3 on PATH may not.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> all{python, file.string()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    execvp(argv[0], argv.data());
    std::cerr << command << ": cannot run " << python << " (needs python3-matplotlib)\n";
    _exit(127);
  }
  int status = 1;
  waitpid(child, &status, 0);
  fs::remove_all(folder, ec);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace quicksand::apps
