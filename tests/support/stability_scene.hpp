// The scene of the stability limit's checks (issue 6): the dense 5 kPa packing of tests/data in its
// fixed walls, at rest, the paper's material (Table I, rolling resistance on), dry or with pore
// water, at dt = fraction x dt_crit with run.stability_study = true (so dt may exceed dt_crit). One
// series row at the start and the end. Shared by tests/engine/stability_test.cpp and the sweep of
// bench/stability_sweep.cpp, which bisects the same scene for the real blow-up point.
#pragma once

#include <cstdint>
#include <sstream>
#include <string>

namespace quicksand::test {

struct StabilityCase {
  const char* name;
  double kw;              // Pa; < 0: dry
  double cells_per_part;  // Nc
  bool wall_cells_in_layer = false;  // [pore_water] wall_cells = "layer"
};

// Dry, and Kw = 10 and 100 MPa with the paper's two Nc; the wall cells in the boundary layer at
// Nc = 10, 33 and 100 (their step is the dry one's).
inline constexpr StabilityCase kStabilityCases[] = {{"dry", -1.0, 0.0},
                                                    {"kw10MPa_nc33", 10e6, 33.0},
                                                    {"kw100MPa_nc33", 100e6, 33.0},
                                                    {"kw10MPa_nc3", 10e6, 3.0},
                                                    {"kw100MPa_nc3", 100e6, 3.0},
                                                    {"kw10MPa_nc10_wall_layer", 10e6, 10.0, true},
                                                    {"kw10MPa_nc33_wall_layer", 10e6, 33.0, true},
                                                    {"kw10MPa_nc100_wall_layer", 10e6, 100.0, true}};

inline std::string stability_scene(const std::string& packing, const StabilityCase& c,
                                   double fraction, std::int64_t steps) {
  std::ostringstream s;
  s.precision(17);
  s << "[grains]\nfile = \"" << packing << "\"\n"
    << "[material]\nrolling_stiffness = 0.12\n"
    << "[run]\nsteps = " << steps << "\ndt_safety = " << fraction << "\nstability_study = true\n"
    << "[output]\ninterval = " << steps << "\n";
  if (c.kw >= 0.0)
    s << "[pore_water]\nkw = " << c.kw << "\ncells_per_part = " << c.cells_per_part << "\nwall_cells = \""
      << (c.wall_cells_in_layer ? "layer" : "parts") << "\"\n";
  return s.str();
}

}  // namespace quicksand::test
