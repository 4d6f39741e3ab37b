// Ctrl-C while the engine runs with the GIL released: Python's own handler only sets a flag that
// Python code would look at, so the engine's loop watches one of its own for the loop's length.
#pragma once

#include <atomic>
#include <csignal>

namespace quicksand::python {

class Interrupt {
 public:
  // Installs the handler on the main thread only (signals reach Python there).
  Interrupt();
  ~Interrupt();
  Interrupt(const Interrupt&) = delete;
  Interrupt& operator=(const Interrupt&) = delete;
  bool requested() const { return watched()->load(); }
  // The flag the handler sets (RunOptions::stop).
  const std::atomic<bool>* watched() const;
  // Restores Python's handler and raises KeyboardInterrupt if Ctrl-C came (call with the GIL).
  void raise_if_requested();

 private:
  bool installed_ = false;
  struct sigaction previous_ {};
};

}  // namespace quicksand::python
