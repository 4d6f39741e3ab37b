// The X display that Debian's VTK (GLX only) renders on, offscreen, under Xvfb. About 4% of X
// connections fail at random on the machines this runs on (BUILD-NOTES): connecting is retried.
#pragma once

namespace quicksand::render {

// Exit status of a render process that found no X display it could connect to: the parent that
// started it under xvfb-run tries again.
inline constexpr int kNoDisplayExit = 75;

// Connects to $DISPLAY, retrying a few times; returns a Display* (as void*, to keep Xlib's macros
// out of the callers) or null when every try failed.
void* open_display();

}  // namespace quicksand::render
