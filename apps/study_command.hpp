// `quicksand study speed-accuracy ...`: one knob of a triaxial scene varied, cost against error
// (apps/study_speed_accuracy.py, embedded; docs/speed-accuracy.md).
#pragma once

#include <string>
#include <vector>

namespace quicksand::apps {

// `args` are the study's own options (after the study's name); the script gets this binary as
// --quicksand. Returns the exit status (2 on bad input, the message naming the file or option).
int study_command(const std::string& study, const std::vector<std::string>& args);

}  // namespace quicksand::apps
