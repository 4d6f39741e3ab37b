#include "python/interrupt.hpp"

#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace quicksand::python {

namespace {
std::atomic<bool> interrupt_requested{false};
extern "C" void on_interrupt(int) { interrupt_requested.store(true); }
}  // namespace

const std::atomic<bool>* Interrupt::watched() const { return &interrupt_requested; }

Interrupt::Interrupt() {
  interrupt_requested.store(false);
  const py::module_ threading = py::module_::import("threading");
  if (!threading.attr("current_thread")().is(threading.attr("main_thread")())) return;
  struct sigaction handler {};
  handler.sa_handler = on_interrupt;
  sigemptyset(&handler.sa_mask);
  installed_ = sigaction(SIGINT, &handler, &previous_) == 0;
}

Interrupt::~Interrupt() {
  if (installed_) sigaction(SIGINT, &previous_, nullptr);
}

void Interrupt::raise_if_requested() {
  if (installed_) sigaction(SIGINT, &previous_, nullptr);
  installed_ = false;
  if (!interrupt_requested.load()) return;
  interrupt_requested.store(false);
  PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

}  // namespace quicksand::python
