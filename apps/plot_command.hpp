// `quicksand plot`: PNG plots of one or several run directories (apps/plot_runs.py, embedded).
#pragma once

#include <string>
#include <vector>

namespace quicksand::apps {

// Writes q_p.png, stress_strain.png, coordination.png and volumetric.png into out_dir; each run
// is DIR or DIR=LABEL. Returns the exit status (the script names the file on bad input).
int plot_command(const std::string& out_dir, const std::vector<std::string>& runs);

}  // namespace quicksand::apps
