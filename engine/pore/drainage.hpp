// Darcy flow of the pore water between the parts and out through drained walls (docs/physics.md
// section 3, "Drainage"). A part P stores the water W_P (m^3: the volume it fills at u = 0) and its
// pressure is u_P = Kw (W_P - V_P) / V0_P, the undrained law of pore_constraint.hpp while W_P = V0_P.
// Between two parts the water flows at C_PQ (u_P - u_Q) (m^3/s), out through a drained wall w at
// C_Pw (u_P - u_w), u_w the wall's given pressure (0: open to the air); the conductances come
// from the mobility k / mu (m^2 / (Pa s)) and the geometry the mesh was built on.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "engine/core/vec3.hpp"
#include "engine/pore/pore_mesh.hpp"

namespace quicksand::pore {

struct FlowNetwork {
  struct Pair {
    std::int32_t p, q;   // p < q; q = n_parts for the boundary layer
    double conductance;  // m^3 / (Pa s)
  };
  struct Outlet {
    std::int32_t part;
    double conductance;   // m^3 / (Pa s), sum of C_Pw over the drained walls w
    double supply = 0.0;  // m^3/s, sum of C_Pw u_w: what flows in while u_P = 0
  };
  std::vector<Pair> pairs;      // by (p, q)
  std::vector<Outlet> outlets;  // by part
  // How the raw conductances were scaled to give the mobility asked for (flow_network):
  // those between parts, and those across the hull to the walls and the layer; and the network's
  // conductivity along x, y and z before it, over the continuum's (from the build; not stored in
  // checkpoints).
  struct Scale {
    double pairs = 1.0, walls = 1.0;
  };
  Scale scale;
  std::array<double, 3> conductivity_ratio{1.0, 1.0, 1.0};
};

// The network of a mesh at the grains' positions (its reference geometry): C_PQ = s mobility
// N_PQ . d_PQ / |d_PQ|^2 for parts sharing faces (N_PQ the faces' vector area, d_PQ the link
// between the parts' centroids), and for a part's hull faces whose outward normal points most towards a drained wall
// (bit w of `drained`, walls 0 x_min ... 5 z_max, held at pressure[w] Pa) C_Pw = mobility A / d_P,
// d_P the distance from its centroid to the face along the wall's normal (outside the hull-only
// mesh the water drains freely). Where `network_cells` is given (per cell, 1: in), the geometry
// is that of those cells alone, a face to a cell outside being a hull face (a draining run's mesh:
// the flat cells along its drained walls are out, PoreWaterTerm::build; a part with no cell in
// takes all of its own). s scales the pairs so that steady flow across the sample between
// opposite walls obeys Darcy's law with the mobility asked for: along the drained walls' axes,
// averaged, or along each axis without drained walls (FlowNetwork::Scale). With
// `layer` the hull faces join the boundary layer (part n_parts) at the distance of the part's
// centroid from each face, and no wall may be drained (std::invalid_argument: the layer lies along
// every wall and would drain the whole hull).
FlowNetwork flow_network(const PoreMesh& mesh, std::span<const Vec3> positions, double mobility,
                         std::uint8_t drained, bool layer, const std::array<double, 6>& pressure = {},
                         std::span<const char> network_cells = {});

class Drainage {
 public:
  // `v0`: the reference volumes of the network's parts (the layer's last, with a layer); Kw > 0.
  Drainage(FlowNetwork network, std::vector<double> v0, double kw);
  ~Drainage();
  Drainage(const Drainage&) = delete;
  Drainage& operator=(const Drainage&) = delete;

  // One step of dt > 0 s at the parts' volumes v: the pressures u after the step's flows, by
  // backward Euler on the water (unconditionally stable: (V0/Kw + dt A) u = W - V + dt s with A
  // the network's Laplacian and outlets, s their supply), and the water w moved by them, pair by
  // pair so that the total changes only by what the outlets take. Returns that (m^3; negative
  // where more came in than left). The system is solved by conjugate gradients from the pressures
  // without flow (a few iterations where dt is short against the parts' drainage time), by a
  // Cholesky factorisation where they do not converge.
  double step(std::span<const double> v, std::span<double> w, std::span<double> u, double dt);

  const FlowNetwork& network() const { return network_; }
  // Each part's net inflow over the last step (m^3/s; the outlets' outflow included).
  std::span<const double> inflow() const { return inflow_; }
  // Another's last inflows, for a copy that did not step (a distributed run's whole state).
  void take_inflow(std::span<const double> inflow) { inflow_.assign(inflow.begin(), inflow.end()); }

 private:
  struct System;  // the step's linear system and its solvers (drainage.cpp: Eigen stays there)

  FlowNetwork network_;
  std::vector<double> v0_;
  double kw_;
  std::unique_ptr<System> system_;
  std::vector<double> inflow_;
};

}  // namespace quicksand::pore
