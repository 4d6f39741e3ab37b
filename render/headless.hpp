// Rendering without a screen: Debian's VTK renders through GLX only, so a process with no X display
// runs itself again under xvfb-run (a private Xvfb server for the one command).
#pragma once

#include <functional>

namespace quicksand::render {

// Calls draw(display) with an open X display (a Display*) and returns its exit status. Without
// $DISPLAY it runs this program again with the same arguments under
// `xvfb-run -a -s "-screen 0 1280x1024x24"` and returns that run's status, retrying a run that
// could not connect to its server. Where neither works it says so on stderr and returns 1: it
// never lets VTK abort on a missing display.
int with_display(int argc, char** argv, const std::function<int(void* display)>& draw);

}  // namespace quicksand::render
