// Terzaghi's one-dimensional consolidation of a DEM column in an oedometer, the procedure of the
// drainage test (`Drainage.ConsolidationOfALatticeColumnAgainstTerzaghi`) and of
// bench/dem_consolidation.cpp, which runs it on any packing: the side and bottom walls fixed and
// sealed, the top a servo wall that raises the load at once, drained; U = 1 - u(t) / u_sealed(t)
// (the same load on a sealed column) against T_v = c_v t / H^2, c_v = (K / gamma_w) / (1 / Kw +
// 1 / M), M from the same load on the dry column, H the centres' height (outside the hull-only mesh
// the water drains freely).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/checkpoint.hpp"
#include "engine/io/series.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/vec3.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"

namespace quicksand::test {

// The packing between fixed walls, the top one a servo wall at top_stress when given.
inline std::string oedometer(const std::filesystem::path& packing, std::optional<double> top_stress, std::int64_t steps,
                             const std::string& water) {
  std::ostringstream s;
  s << "[grains]\nfile = \"" << packing.string() << "\"\n[walls]\nall = { control = \"fixed\" }\n";
  if (top_stress) s << "z_max = { control = \"servo\", stress = " << *top_stress << " }\n";
  s << "[run]\nsteps = " << steps << "\ndamping = 2.0e4\n[output]\ninterval = 250\n" << water;
  return s.str();
}

// Runs a scene's text into `out` (removed first), from `restart` when given; its series.
inline std::vector<SeriesRow> run_series(const std::string& text, const std::filesystem::path& out,
                                         std::optional<std::filesystem::path> restart) {
  std::filesystem::remove_all(out);
  RunOptions o;
  o.out_dir = out;
  o.restart = restart;
  std::ostringstream log;
  if (run_scene(parse_scene(text, out.string() + ".toml"), o, log).outcome != RunOutcome::completed)
    throw std::runtime_error(out.string() + ": the run did not complete:\n" + log.str());
  return read_series_csv(out / "series.csv");
}

struct Consolidation {
  double modulus = 0.0;  // M, Pa: the dry column's load over its strain
  double cv = 0.0;       // m^2/s
  double height = 0.0;   // H, m
  std::vector<SeriesRow> sealed, drained;

  // U at the time factor tv, interpolated between the series' rows; -1 past the run's end.
  double degree_at(double tv) const {
    constexpr int kTime = 1, kUb = 9;
    const double t_scale = cv / (height * height), t0 = drained.front()[kTime];
    for (std::size_t k = 1; k < drained.size(); ++k) {
      const double a = t_scale * (drained[k - 1][kTime] - t0), b = t_scale * (drained[k][kTime] - t0);
      if (b < tv) continue;
      const double ua = 1.0 - drained[k - 1][kUb] / sealed[k - 1][kUb], ub = 1.0 - drained[k][kUb] / sealed[k][kUb];
      return ua + (ub - ua) * (tv - a) / (b - a);
    }
    return -1.0;
  }
};

// The packing settles for 2000 steps between fixed walls (prefix-hold), then the load rises by
// `load` Pa on the dry column (prefix-dry, 8000 steps), the sealed one and the drained one
// (prefix-sealed, prefix-drained, `steps` each; Kw = 10 MPa, no boundary layer).
inline Consolidation consolidate(const std::filesystem::path& packing, const std::string& prefix, int cells_per_part,
                                 double conductivity, std::int64_t steps, double load = 10e3) {
  const auto dir = [&](const char* stage) { return std::filesystem::path(prefix + "-" + stage); };
  run_series(oedometer(packing, std::nullopt, 2000, ""), dir("hold"), {});
  const double kw = 10e6;
  const std::string water = "[pore_water]\nkw = " + std::to_string(kw) +
                            "\ncells_per_part = " + std::to_string(cells_per_part) + "\nboundary_layer = false\n";
  std::ostringstream drains;
  drains.precision(17);
  drains << "hydraulic_conductivity = " << conductivity << "\ndrained = [\"z_max\"]\n";
  const std::filesystem::path held_file = dir("hold") / "checkpoint.h5";
  const SavedState held = read_checkpoint(held_file.string());
  const double top = held.box.walls[5].force / held.box.area(5) + load;
  const auto dry = run_series(oedometer(packing, top, 8000, ""), dir("dry"), held_file);
  Consolidation c;
  c.sealed = run_series(oedometer(packing, top, steps, water), dir("sealed"), held_file);
  c.drained = run_series(oedometer(packing, top, steps, water + drains.str()), dir("drained"), held_file);
  if (c.sealed.size() != c.drained.size())
    throw std::runtime_error(prefix + ": the sealed and the drained series have " + std::to_string(c.sealed.size()) +
                             " and " + std::to_string(c.drained.size()) + " rows; expected as many");
  constexpr int kSigmaTop = 22, kLz = 25;
  const double h0 = dry.front()[kLz];
  c.modulus = (dry.back()[kSigmaTop] - dry.front()[kSigmaTop]) / ((h0 - dry.back()[kLz]) / h0);
  const auto [lo, hi] = std::minmax_element(held.grains.position.begin(), held.grains.position.end(),
                                            [](const Vec3& a, const Vec3& b) { return a.z < b.z; });
  c.height = hi->z - lo->z;
  c.cv = (conductivity / kWaterUnitWeight) / (1.0 / kw + 1.0 / c.modulus);
  return c;
}

}  // namespace quicksand::test
