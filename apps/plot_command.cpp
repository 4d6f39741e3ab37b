#include "apps/plot_command.hpp"

#include "apps/embedded_python.hpp"
#include "embedded_scripts.hpp"

namespace quicksand::apps {

int plot_command(const std::string& out_dir, const std::vector<std::string>& runs) {
  std::vector<std::string> args{out_dir};
  args.insert(args.end(), runs.begin(), runs.end());
  return run_embedded_python("quicksand plot", kPlotScript, args);
}

}  // namespace quicksand::apps
