// Where a run's pore cells have turned inside out (V <= 0), from its checkpoint (issue 6, large
// strain; docs/stability.md): how many are hull cells (a face on the hull of the centres), how flat
// they were when the mesh was built (V0 over the mean V0), and how far they lie from the nearest
// wall (in mean grain radii), against the same figures for all cells.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "engine/io/checkpoint.hpp"
#include "engine/pore/cell_graph.hpp"
#include "engine/pore/tet_geometry.hpp"

namespace {

using namespace quicksand;

struct Tally {
  std::size_t cells = 0, hull = 0, flat = 0, near_wall = 0;
  void print(const char* what) const {
    std::printf("%-10s %6zu cells: %5.1f%% on the hull, %5.1f%% with V0 < 0.1 mean, %5.1f%% within "
                "2 R of a wall\n",
                what, cells, 100.0 * hull / cells, 100.0 * flat / cells, 100.0 * near_wall / cells);
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Where the inverted pore cells of a checkpoint are"};
  std::string path;
  app.add_option("checkpoint", path, "a run's checkpoint.h5 with pore water")->required();
  CLI11_PARSE(app, argc, argv);
  const SavedState saved = read_checkpoint(path);
  if (!saved.pore_water) {
    std::fprintf(stderr, "%s: no pore water\n", path.c_str());
    return 2;
  }
  const pore::PoreMesh& mesh = saved.pore_water->mesh;
  const auto& x = saved.grains.position;
  const std::vector<pore::Cell> neighbours = pore::face_neighbours(mesh.cells);
  const double mean_v0 =
      std::accumulate(mesh.reference_volume.begin(), mesh.reference_volume.end(), 0.0) /
      static_cast<double>(mesh.cells.size());
  const double mean_r =
      std::accumulate(saved.grains.radius.begin(), saved.grains.radius.end(), 0.0) /
      static_cast<double>(saved.grains.size());
  Tally all, inverted;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const pore::Cell& v = mesh.cells[c];
    const Vec3 centroid = 0.25 * (x[v[0]] + x[v[1]] + x[v[2]] + x[v[3]]);
    double wall = 1e300;
    for (int w = 0; w < Box::kWalls; ++w)
      wall = std::min(wall, std::abs(centroid[Box::axis(w)] - saved.box.walls[w].position));
    const bool hull = std::count(neighbours[c].begin(), neighbours[c].end(), pore::kHull) > 0;
    for (Tally* t : {&all, &inverted}) {
      if (t == &inverted && pore::tet_volume(x[v[0]], x[v[1]], x[v[2]], x[v[3]]) > 0.0) continue;
      ++t->cells;
      t->hull += hull;
      t->flat += mesh.reference_volume[c] < 0.1 * mean_v0;
      t->near_wall += wall < 2.0 * mean_r;
    }
  }
  std::printf("%s: step %lld\n", path.c_str(), static_cast<long long>(saved.step));
  all.print("all");
  if (inverted.cells) inverted.print("inverted");
  return 0;
}
