// Eigen's sparse products would fork OpenMP threads for each product of a few thousand rows,
// which costs more than the product (86% of a step's drainage in libgomp, measured): one thread.
#define EIGEN_DONT_PARALLELIZE
#include "engine/pore/drainage.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/pore/cell_graph.hpp"
#include "engine/pore/tet_geometry.hpp"

namespace quicksand::pore {

namespace {

std::vector<Vec3> part_centroids(const PoreMesh& mesh, std::span<const Vec3> x, std::span<const char> in_network) {
  const auto n = static_cast<std::size_t>(mesh.n_parts);
  std::vector<Vec3> weighted(n);
  std::vector<double> volume(n, 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (!in_network[c]) continue;
    const Cell& v = mesh.cells[c];
    const Vec3 centre = 0.25 * (x[v[0]] + x[v[1]] + x[v[2]] + x[v[3]]);
    const double v0 = mesh.reference_volume[c];
    weighted[mesh.part[c]] += v0 * centre;
    volume[mesh.part[c]] += v0;
  }
  for (std::size_t p = 0; p < n; ++p) weighted[p] *= 1.0 / volume[p];
  return weighted;
}

// The hull face's wall: the one its outward normal points at most (its largest component).
int facing_wall(const Vec3& outward) {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(outward[a]) > std::abs(outward[axis])) axis = a;
  return 2 * axis + (outward[axis] > 0.0 ? 1 : 0);
}

// A conductance c between p and q in a Laplacian's entries.
void add_link(std::vector<Eigen::Triplet<double>>& entries, std::int32_t p, std::int32_t q, double c) {
  entries.emplace_back(p, p, c);
  entries.emplace_back(q, q, c);
  entries.emplace_back(p, q, -c);
  entries.emplace_back(q, p, -c);
}

// The faces' raw conductances per unit mobility. Between parts N . d / |d|^2, N the vector sum of
// their shared faces' areas (from p to q) and d the link between their centroids: the flux k G . N
// that a uniform gradient G along d drives across the interface, over the pressure difference
// G |d|. The summed areas' A / |d| counted every fold of a jagged interface: on the lattice column
// its middle conducted 3.5 times as well as its ends, now 1.2-1.9 times (docs/physics.md). To the
// layer A / L (L the distance from the part's centroid to the face), and to each wall (the hull
// faces facing it, L the distance from the centroid to the face along the wall's normal).
struct RawNetwork {
  std::map<std::pair<std::int32_t, std::int32_t>, double> pairs;
  std::array<std::map<std::int32_t, double>, 6> walls;
};

// The cells whose geometry the network takes: `network_cells` (all where empty), and every cell of
// a part that has none there (a remesh may leave one), so that every part is a node.
std::vector<char> cells_in_network(const PoreMesh& mesh, std::span<const char> network_cells) {
  std::vector<char> in(mesh.cells.size(), 1);
  if (network_cells.empty()) return in;
  if (network_cells.size() != mesh.cells.size())
    throw std::invalid_argument("drainage: network_cells holds " + std::to_string(network_cells.size()) +
                                " cells, the mesh " + std::to_string(mesh.cells.size()));
  std::vector<char> has(static_cast<std::size_t>(mesh.n_parts), 0);
  for (std::size_t c = 0; c < in.size(); ++c) has[mesh.part[c]] |= network_cells[c];
  for (std::size_t c = 0; c < in.size(); ++c) in[c] = network_cells[c] || !has[mesh.part[c]];
  return in;
}

RawNetwork raw_network(const PoreMesh& mesh, std::span<const Vec3> x, bool layer, std::span<const char> in_network) {
  const std::vector<Vec3> centroid = part_centroids(mesh, x, in_network);
  const std::vector<Cell> neighbours = face_neighbours(mesh.cells);
  RawNetwork raw;
  struct Interface {
    Vec3 normal;        // the faces' vector area, from the lower part to the higher
    double area = 0.0;  // their summed area
  };
  std::map<std::pair<std::int32_t, std::int32_t>, Interface> interfaces;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (!in_network[c]) continue;
    const std::int32_t p = mesh.part[c];
    const Cell& v = mesh.cells[c];
    for (int k = 0; k < 4; ++k) {
      // A face to a cell outside the network is a hull face of its geometry.
      const std::int32_t d = neighbours[c][k] != kHull && in_network[neighbours[c][k]] ? neighbours[c][k] : kHull;
      if (d != kHull && (mesh.part[d] == p || d < static_cast<std::int32_t>(c))) continue;  // inside a part, or seen
      const auto& o = kOppositeFace[k];
      const Vec3 &a = x[v[o[0]]], &b = x[v[o[1]]], &e = x[v[o[2]]];
      const Vec3 normal = cross(b - a, e - a);  // twice the area, out of the cell (tet_geometry.hpp)
      const double area = 0.5 * std::sqrt(norm2(normal));
      if (d != kHull) {
        const std::int32_t q = mesh.part[d];
        Interface& f = interfaces[{std::min(p, q), std::max(p, q)}];
        f.normal += (p < q ? 0.5 : -0.5) * normal;
        f.area += area;
        continue;
      }
      if (layer) raw.pairs[{p, mesh.n_parts}] += area / std::sqrt(norm2(centroid[p] - (1.0 / 3.0) * (a + b + e)));
      // Outside the hull-only mesh the water drains freely (its hull faces see u = 0): a drained
      // wall's water leaves through the hull faces facing it, across the part's centroid's
      // distance from the face along the wall's normal.
      const int w = facing_wall(normal);
      const Vec3 centre = (1.0 / 3.0) * (a + b + e);
      raw.walls[w][p] += area / std::abs(centroid[p][w / 2] - centre[w / 2]);
    }
  }
  for (const auto& [pq, f] : interfaces) {
    const Vec3 link = centroid[pq.second] - centroid[pq.first];
    const double l2 = norm2(link);
    // The projection on the link, floored at 5% of the faces' A / L so that every pair stays a
    // link (a pair whose faces turn away from its centroids' line would otherwise pull back).
    raw.pairs[pq] = std::max(dot(f.normal, link) / l2, 0.05 * f.area / std::sqrt(l2));
  }
  return raw;
}

// Steady flow across the sample along `axis` (u = 1 at its low wall, 0 at its high one) through
// the parts alone, their pairs' conductances times `pair_scale`, against Darcy's law for the
// hull's extent: the network's conductivity over the continuum's, per unit mobility.
double axis_conductivity(const RawNetwork& raw, std::int32_t n_parts, int axis, double length, double area,
                         double pair_scale) {
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n_parts);
  for (const auto& [pq, c] : raw.pairs)
    if (pq.second != n_parts) add_link(entries, pq.first, pq.second, pair_scale * c);
  for (const auto& [p, c] : raw.walls[2 * axis]) {
    entries.emplace_back(p, p, c);
    rhs[p] += c;
  }
  for (const auto& [p, c] : raw.walls[2 * axis + 1]) entries.emplace_back(p, p, c);
  Eigen::SparseMatrix<double> m(n_parts, n_parts);
  m.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(m);
  if (solver.info() != Eigen::Success) throw std::invalid_argument("drainage: the parts are not connected across the sample");
  const Eigen::VectorXd u = solver.solve(rhs);
  double flux = 0.0;
  for (const auto& [p, c] : raw.walls[2 * axis + 1]) flux += c * u[p];
  return flux * length / area;
}

// The scales of the conductances at which steady flow along `axis` is Darcy's. Only the pairs'
// are scaled: their interfaces follow the parts' jagged boundaries, and the projected network
// conducts 0.33-0.74 of the continuum at Nc 3-33 on a dense packing, while the links to the
// walls and the layer cross the flat hull along its normal and are the continuum's already
// (scaling them too put a third of a permeameter's pressure drop at its ends). The network
// resists as a pair part and a wall part in series, 1 / ratio = a / s + b: solved for s from two
// evaluations and refined until the ratio is 1 to 1e-12. Where the walls' links alone resist more
// than the whole sample should (a sample a part or two across), every link is scaled alike.
FlowNetwork::Scale calibrate(const RawNetwork& raw, std::int32_t n_parts, int axis, double length, double area) {
  auto ratio = [&](double s) { return axis_conductivity(raw, n_parts, axis, length, area, s); };
  double s0 = 1.0, r0 = ratio(s0);
  const FlowNetwork::Scale alike{1.0 / r0, 1.0 / r0};
  double s1 = 1.0 / r0, r1 = ratio(s1);
  for (int k = 0; k < 20 && std::abs(r1 - 1.0) > 1e-12; ++k) {
    const double a = (1.0 / r0 - 1.0 / r1) / (1.0 / s0 - 1.0 / s1), b = 1.0 / r1 - a / s1;
    if (!(b < 1.0) || !(a > 0.0)) return alike;
    s0 = s1, r0 = r1;
    s1 = a / (1.0 - b);
    r1 = ratio(s1);
  }
  return std::abs(r1 - 1.0) < 1e-9 ? FlowNetwork::Scale{s1, 1.0} : alike;
}

}  // namespace

FlowNetwork flow_network(const PoreMesh& mesh, std::span<const Vec3> x, double mobility, std::uint8_t drained,
                         bool layer, const std::array<double, 6>& pressure, std::span<const char> network_cells) {
  if (!(mobility > 0.0) || !std::isfinite(mobility))
    throw std::invalid_argument("drainage: the mobility k/mu must be finite and > 0, got " + std::to_string(mobility));
  if (layer && drained)
    throw std::invalid_argument("drainage: a drained wall needs the hull-only mesh (boundary_layer = false): the "
                                "boundary layer lies along every wall and would drain the whole hull through it");
  for (int w = 0; w < 6; ++w)
    if (!std::isfinite(pressure[w]))
      throw std::invalid_argument("drainage: a drained wall's pressure must be finite, got " + std::to_string(pressure[w]));
  const RawNetwork raw = raw_network(mesh, x, layer, cells_in_network(mesh, network_cells));
  // The hull's extent: the grain centres' bounds.
  Vec3 lo = x[0], hi = x[0];
  for (const Vec3& p : x)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  FlowNetwork network;
  std::array<double, 3> length{}, area{};
  for (int a = 0; a < 3; ++a) {
    length[a] = hi[a] - lo[a];
    area[a] = (hi[(a + 1) % 3] - lo[(a + 1) % 3]) * (hi[(a + 2) % 3] - lo[(a + 2) % 3]);
    network.conductivity_ratio[a] = axis_conductivity(raw, mesh.n_parts, a, length[a], area[a], 1.0);
  }
  // Calibrated along the axes of the drained walls, averaged, else (no drained wall: the layer's
  // network, or a sealed sample's) along each axis (the whole hull's conductivity differs between
  // the axes by 13-24%). Not along an undrained axis of a draining mesh: the faces that the
  // drained walls' cells, outside the network, leave facing its walls pass its flow at no cost.
  std::vector<int> axes;
  for (int a = 0; a < 3; ++a)
    if (!drained || (drained & (3u << (2 * a)))) axes.push_back(a);
  network.scale = {0.0, 0.0};
  for (const int a : axes) {
    const FlowNetwork::Scale s = calibrate(raw, mesh.n_parts, a, length[a], area[a]);
    network.scale.pairs += s.pairs / static_cast<double>(axes.size());
    network.scale.walls += s.walls / static_cast<double>(axes.size());
  }
  const FlowNetwork::Scale& scale = network.scale;
  for (const auto& [pq, c] : raw.pairs)
    network.pairs.push_back({pq.first, pq.second, mobility * (pq.second == mesh.n_parts ? scale.walls : scale.pairs) * c});
  std::map<std::int32_t, FlowNetwork::Outlet> outlets;
  for (int w = 0; w < 6; ++w)
    if (drained & (1u << w))
      for (const auto& [p, c] : raw.walls[w]) {
        FlowNetwork::Outlet& o = outlets.try_emplace(p, FlowNetwork::Outlet{p, 0.0, 0.0}).first->second;
        o.conductance += mobility * scale.walls * c;
        o.supply += mobility * scale.walls * c * pressure[w];
      }
  for (const auto& [p, o] : outlets) network.outlets.push_back(o);
  return network;
}

// (V0/Kw + dt A): assembled once per dt, solved by conjugate gradients from the last pressures and,
// where they do not converge, by its Cholesky factorisation.
struct Drainage::System {
  double dt = 0.0;
  Eigen::SparseMatrix<double> matrix;
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> iterative;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> direct;
  bool factorised = false;

  System(const FlowNetwork& network, const std::vector<double>& v0, double kw, double step) : dt(step) {
    const auto n = static_cast<Eigen::Index>(v0.size());
    std::vector<Eigen::Triplet<double>> entries;
    for (Eigen::Index p = 0; p < n; ++p) entries.emplace_back(p, p, v0[p] / kw);
    for (const FlowNetwork::Pair& e : network.pairs) add_link(entries, e.p, e.q, dt * e.conductance);
    for (const FlowNetwork::Outlet& o : network.outlets) entries.emplace_back(o.part, o.part, dt * o.conductance);
    matrix.resize(n, n);
    matrix.setFromTriplets(entries.begin(), entries.end());
    iterative.compute(matrix);
    // Residual below 1e-10 of the right-hand side: the pressures to 1e-10 of themselves (the water
    // is conserved exactly whatever they are), in a few iterations where dt is short against the
    // parts' drainage time; beyond 50 the factorisation is cheaper.
    iterative.setTolerance(1e-10);
    iterative.setMaxIterations(50);
  }

  // From the pressures without flow, Kw (W - V) / V0: a function of the state alone, so that a
  // restart iterates as the uninterrupted run did.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs, const Eigen::VectorXd& guess) {
    Eigen::VectorXd u = iterative.solveWithGuess(rhs, guess);
    if (iterative.info() != Eigen::Success) {
      if (!factorised) {
        direct.compute(matrix);
        if (direct.info() != Eigen::Success)
          throw std::runtime_error("drainage: the water's system could not be factorised (a part of zero volume?)");
        factorised = true;
      }
      u = direct.solve(rhs);
    }
    return u;
  }
};

Drainage::Drainage(FlowNetwork network, std::vector<double> v0, double kw)
    : network_(std::move(network)), v0_(std::move(v0)), kw_(kw), inflow_(v0_.size(), 0.0) {
  if (!(kw > 0.0) || !std::isfinite(kw))
    throw std::invalid_argument("drainage: Kw must be finite and > 0 (without it the water has no pressure to flow by)");
}

Drainage::~Drainage() = default;

double Drainage::step(std::span<const double> v, std::span<double> w, std::span<double> u, double dt) {
  if (!system_ || system_->dt != dt) system_ = std::make_unique<System>(network_, v0_, kw_, dt);
  const auto n = static_cast<Eigen::Index>(v0_.size());
  Eigen::VectorXd rhs(n), guess(n);
  for (Eigen::Index p = 0; p < n; ++p) {
    rhs[p] = w[p] - v[p];
    guess[p] = kw_ * rhs[p] / v0_[p];
  }
  for (const FlowNetwork::Outlet& o : network_.outlets)
    if (o.supply != 0.0) rhs[o.part] += dt * o.supply;
  const Eigen::VectorXd solved = system_->solve(rhs, guess);
  for (Eigen::Index p = 0; p < n; ++p) u[p] = solved[p];
  std::fill(inflow_.begin(), inflow_.end(), 0.0);
  for (const FlowNetwork::Pair& e : network_.pairs) {
    const double moved = dt * e.conductance * (u[e.p] - u[e.q]);
    w[e.p] -= moved;
    w[e.q] += moved;
    inflow_[e.p] -= moved / dt;
    inflow_[e.q] += moved / dt;
  }
  double out = 0.0;
  for (const FlowNetwork::Outlet& o : network_.outlets) {
    const double moved = dt * o.conductance * u[o.part] - dt * o.supply;
    w[o.part] -= moved;
    inflow_[o.part] -= moved / dt;
    out += moved;
  }
  return out;
}

}  // namespace quicksand::pore
