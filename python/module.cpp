// `import quicksand`: the engine as a Python module (docs/python.md). The package's __init__.py
// re-exports this extension, quicksand._quicksand.
#include <omp.h>

#include "python/bindings.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_quicksand, m) {
  m.doc() = "Quicksand's engine: scenes, simulations as NumPy arrays, measures, checkpoints, runs";
  quicksand::python::bind_errors(m);
  quicksand::python::bind_scene(m);
  quicksand::python::bind_simulation(m);
  quicksand::python::bind_measures(m);
  quicksand::python::bind_run(m);
  m.def("set_threads", [](int n) {
    if (n < 1) throw py::value_error("set_threads: expected a number of threads >= 1, got " + std::to_string(n));
    omp_set_num_threads(n);
  }, py::arg("n"), "OpenMP threads for the engine's loops (as `quicksand -j N`); results do not depend on it");
  m.def("threads", [] { return omp_get_max_threads(); }, "The engine's OpenMP threads");
}
