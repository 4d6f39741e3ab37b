#include "apps/study_command.hpp"

#include <filesystem>
#include <iostream>

#include "apps/embedded_python.hpp"
#include "embedded_scripts.hpp"

namespace quicksand::apps {

int study_command(const std::string& study, const std::vector<std::string>& args) {
  if (study != "speed-accuracy") {
    std::cerr << "quicksand study: unknown study '" << study << "': expected speed-accuracy\n";
    return 2;
  }
  // The variants run with this very binary, whichever directory it was started from.
  std::vector<std::string> all{"--quicksand", std::filesystem::read_symlink("/proc/self/exe").string()};
  all.insert(all.end(), args.begin(), args.end());
  return run_embedded_python("quicksand study", kStudyScript, all);
}

}  // namespace quicksand::apps
