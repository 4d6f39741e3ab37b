// Runs a Python script embedded in the binary (plots, studies) with Debian's interpreter.
#pragma once

#include <string>
#include <vector>

namespace quicksand::apps {

// Writes `script` to a temporary folder with the modules the scripts share (liquefaction.py),
// runs `/usr/bin/python3 FOLDER/script.py args...` (python3 on PATH where Debian's is absent) and
// returns its exit status; `command` names the caller in errors.
int run_embedded_python(const std::string& command, const char* script,
                        const std::vector<std::string>& args);

}  // namespace quicksand::apps
