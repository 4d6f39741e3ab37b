#include "engine_run.hpp"

#include <algorithm>
#include <stdexcept>

#include "engine_test_support.hpp"
#include "engine/io/series.hpp"
#include "export/snapshot_writer.hpp"

namespace quicksand::test {

Simulation stirred_packing() {
  const SingleThread serial;
  Simulation s;
  load_packing(s, paper_material(/*mu=*/0.5, /*e=*/0.5), 0.3);
  s.prepare();
  randomise_velocities(s.grains, 1e-3, 1.0, 20251213);
  s.refresh_forces();
  for (int k = 0; k < 30; ++k) s.advance();
  return s;
}

Region central_box(const Simulation& s) {
  const Bounds b = s.box.bounds();
  const Vec3 quarter = 0.25 * (b.hi - b.lo);
  return Region::box(b.lo + quarter, b.hi - quarter);
}

Region central_sphere(const Simulation& s) {
  const Bounds b = s.box.bounds();
  const double shortest = std::min({b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z});
  return Region::sphere(0.5 * (b.lo + b.hi), 0.3 * shortest);
}

std::filesystem::path write_run(const Simulation& s, const std::filesystem::path& run_dir) {
  std::filesystem::remove_all(run_dir);
  std::filesystem::create_directories(run_dir);
  vtk_export::SnapshotWriter writer(run_dir, /*append=*/false);
  writer.write(s);
  for (const auto& entry : std::filesystem::directory_iterator(run_dir / "snapshots"))
    if (entry.path().extension() == ".vtm") return entry.path();
  throw std::runtime_error(run_dir.string() + ": the snapshot writer wrote no .vtm");
}

}  // namespace quicksand::test
