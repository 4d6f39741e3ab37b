// The engine's bad-input errors as Python exceptions with the same messages (file, key, what was
// expected). Everything else keeps pybind11's mapping (std::invalid_argument: ValueError, other
// std::runtime_error: RuntimeError).
#include "engine/io/checkpoint.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"
#include "python/bindings.hpp"

namespace py = pybind11;

namespace quicksand::python {

void bind_errors(py::module_& m) {
  py::register_exception<SceneError>(m, "SceneError", PyExc_ValueError);
  py::register_exception<CheckpointError>(m, "CheckpointError", PyExc_ValueError);
  py::register_exception<RunDirectoryError>(m, "RunDirectoryError", PyExc_OSError);
}

}  // namespace quicksand::python
