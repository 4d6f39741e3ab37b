// The measures of docs/physics.md section 4 on a Simulation: series.csv's row, run.json's "final",
// and the stress tensors, whole-sample or of a sub-volume.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "engine/core/measure.hpp"
#include "engine/io/run_record.hpp"
#include "engine/io/series.hpp"
#include "python/bindings.hpp"
#include "python/state.hpp"

namespace py = pybind11;

namespace quicksand::python {

namespace {

py::dict series_measures(const State& st) {
  const Simulation& s = st.get();
  const SeriesRow row = measure_row(s);
  py::dict d;
  for (std::size_t c = 0; c < kSeriesColumns.size(); ++c) d[kSeriesColumns[c].name] = row[c];
  d["stress"] = Eigen::Matrix3d(contact_stress(s));
  d["wall_stress"] = Eigen::Matrix3d(wall_stress(s.box));
  d["boundary_stress"] = Eigen::Matrix3d(boundary_stress(s));
  return d;
}

Vec3 vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

// Exactly one of a box (lo, hi) or a sphere (centre, radius).
Region region_of(const std::optional<std::pair<std::array<double, 3>, std::array<double, 3>>>& box,
                 const std::optional<std::pair<std::array<double, 3>, double>>& sphere) {
  if (box.has_value() == sphere.has_value())
    throw py::value_error("stress: expected one region, box=(lo, hi) or sphere=(centre, radius)");
  if (box) {
    for (int a = 0; a < 3; ++a)
      if (!(box->second[a] > box->first[a]))
        throw py::value_error("stress: box=(lo, hi): expected hi > lo on every axis");
    return Region::box(vec3(box->first), vec3(box->second));
  }
  if (!(sphere->second > 0.0)) throw py::value_error("stress: sphere=(centre, radius): expected radius > 0");
  return Region::sphere(vec3(sphere->first), sphere->second);
}

}  // namespace

void bind_measures(py::module_& m) {
  m.def("measure", &series_measures, py::arg("simulation"),
        "series.csv's columns of the state (p, q, p_eff, q_eff, u_b, cn, eps_z, ... by name) and the "
        "3x3 tensors 'stress' (Christoffersen, walls included), 'wall_stress', 'boundary_stress' (Pa)");
  m.def("final_measures", [](const State& st) {
          return py::module_::import("json").attr("loads")(final_measures(st.get()).dump());
        }, py::arg("simulation"),
        "run.json's \"final\" of the state: energies, unbalanced force, Cn, homogeneity, mobilised contacts, ...");
  m.def("stress", [](const State& st, const std::optional<std::pair<std::array<double, 3>, std::array<double, 3>>>& box,
                     const std::optional<std::pair<std::array<double, 3>, double>>& sphere) {
          return Eigen::Matrix3d(contact_stress(st.get(), region_of(box, sphere)));
        }, py::arg("simulation"), py::kw_only(), py::arg("box") = py::none(), py::arg("sphere") = py::none(),
        "The Christoffersen stress (Pa, compression positive) of the grain contacts whose contact "
        "point lies in the region, over its volume");
  m.def("invariants", [](const Eigen::Matrix3d& sigma) {
          const StressInvariants i = invariants(sigma);
          return py::make_tuple(i.p, i.q);
        }, py::arg("stress"), "(p, q) of a stress tensor (docs/physics.md Eqs. 1-2)");
}

}  // namespace quicksand::python
