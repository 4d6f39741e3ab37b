#include "render/x_display.hpp"

#include <X11/Xlib.h>

#include <chrono>
#include <thread>

namespace quicksand::render {

void* open_display() {
  // Failures here are transient (EAGAIN); 20 tries at 4% each leave ~1e-28.
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (Display* d = XOpenDisplay(nullptr)) return d;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return nullptr;
}

}  // namespace quicksand::render
