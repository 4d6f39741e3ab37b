#include "engine/pore/triangulation.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace quicksand::pore {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::int32_t, Kernel>;
using CellBase = CGAL::Delaunay_triangulation_cell_base_3<Kernel>;
// Sequential_tag (the default): the parallel version's result depends on thread timing.
using Delaunay =
    CGAL::Delaunay_triangulation_3<Kernel,
                                   CGAL::Triangulation_data_structure_3<VertexBase, CellBase>>;

}  // namespace

std::vector<Cell> delaunay_cells(std::span<const Vec3> centres) {
  std::vector<std::pair<Kernel::Point_3, std::int32_t>> points;
  points.reserve(centres.size());
  for (std::size_t i = 0; i < centres.size(); ++i) {
    points.emplace_back(Kernel::Point_3(centres[i].x, centres[i].y, centres[i].z),
                        static_cast<std::int32_t>(i));
  }
  // Range insertion spatially sorts with a fixed-seed shuffle: the same input gives the same cells.
  const Delaunay dt(points.begin(), points.end());
  if (dt.dimension() < 3) {
    throw std::invalid_argument("pore mesh: the " + std::to_string(centres.size()) +
                                " grain centres span only " + std::to_string(dt.dimension()) +
                                " dimension(s) (all coplanar or collinear); no cells to build");
  }
  if (dt.number_of_vertices() != centres.size()) {
    throw std::runtime_error("pore mesh: CGAL merged coincident centres");
  }
  std::vector<Cell> cells;
  cells.reserve(dt.number_of_finite_cells());
  for (const auto c : dt.finite_cell_handles()) {
    // CGAL keeps every finite cell positively oriented: (v0, v1, v2, v3) has V > 0 exactly.
    cells.push_back(
        {c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()});
  }
  return cells;
}

}  // namespace quicksand::pore
