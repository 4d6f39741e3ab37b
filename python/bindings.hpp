// The Python module's parts, each adding its classes and functions to the module.
#pragma once

#include <pybind11/pybind11.h>

namespace quicksand::python {

void bind_errors(pybind11::module_& m);
void bind_scene(pybind11::module_& m);
void bind_simulation(pybind11::module_& m);
void bind_measures(pybind11::module_& m);
void bind_run(pybind11::module_& m);

}  // namespace quicksand::python
