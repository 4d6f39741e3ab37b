// The pore-water constraint of docs/physics.md section 3: every part P of the pore mesh holds water of
// bulk modulus Kw, at pressure u_P = -Kw (V_P - V0_P) / V0_P, which pushes on the grains at its
// cells' corners with F_k = u_P dV_P/dx_k.
//
// The mesh covers at most the convex hull of the grain centres (less where wall_cells = "layer"
// left the cells along the walls out). The water between the mesh and the walls (a fifth to a
// quarter of the box at a few thousand grains with every cell kept) is the optional boundary layer:
// one more part, index n_parts, of volume V_L = V_box - sum of the cell volumes. Without it that
// water drains freely and takes most of an undrained compaction (Skempton's B in docs/physics.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "engine/pore/drainage.hpp"
#include "engine/pore/pore_mesh.hpp"
#include "engine/core/vec3.hpp"

namespace quicksand::pore {

class PoreConstraint {
 public:
  // Validates the mesh against n_grains (the length of the position arrays), Kw >= 0 (Pa) and a
  // boundary layer's reference volume V0_L > 0 (m^3; none: the hull faces see u = 0); throws
  // std::invalid_argument otherwise. Until the first add_forces, every part is at its V0.
  PoreConstraint(PoreMesh mesh, double kw, std::size_t n_grains,
                 std::optional<double> layer_v0 = std::nullopt);
  // V0_L of a layer in a box of volume box_volume around the mesh at its reference positions,
  // summed as add_forces sums V_L, so that u_L is exactly 0 there.
  static double boundary_layer_volume(const PoreMesh& mesh, double box_volume);

  // Lets the water flow through `network` (drainage.hpp; Kw > 0): each part's pressure then
  // follows its stored water, `water` (m^3 per part, the layer's last; empty: every part at its
  // V0, where it holds exactly the undrained pressures), and `drained` (m^3) has left so far.
  // std::invalid_argument when the sizes or the network's parts do not fit the mesh.
  void drain(FlowNetwork network, std::vector<double> water, double drained);
  bool drains() const { return drainage_ != nullptr; }

  // Adds the pore forces (N) to forces[grain] from the current positions (m) and box volume (m^3;
  // only the boundary layer reads it). Threaded with OpenMP from `threaded_from` grains on (below,
  // waking a team every step costs more than it saves; the engine passes its simulation's
  // threshold); the result is bitwise the same for any number of threads.
  // `dt` (s): the time since the last call, over which the water flows when it drains (0: the same
  // state evaluated again, no flow).
  void add_forces(std::span<const Vec3> positions, double box_volume, std::span<Vec3> forces,
                  std::size_t threaded_from = 4096, double dt = 0.0);

  // add_forces' loops in their AVX2 form (x86-64-v3: four cells, or a face's three coordinates, a
  // register) or their x86-64 one. Both perform the same IEEE operations (the library is compiled
  // without fused multiply-add), so the choice changes the speed, never the bits. A constraint
  // starts with the best this build and CPU run; the engine sets it from its kernel level
  // (QUICKSAND_KERNEL). use_avx2(true) throws std::invalid_argument where avx2_runnable() is false.
  static bool avx2_runnable();
  void use_avx2(bool on);
  bool uses_avx2() const { return avx2_; }

  // A rank's share of the constraint (engine/parallel/domain.hpp): a copy in this state that sums
  // the volumes of `parts` only (their cells in the order this one sums them) and adds the forces on
  // the grains [own_begin, own_end) (this constraint's indices) only, from their faces in the order
  // this one adds them, so each of those is bitwise this one's. Between the two, `gather` gives it
  // every part's V_P and u_P (undrained: u_P of its own parts is set; the others' come from their
  // ranks); with drainage every share steps the whole network alike. Before its first add_forces,
  // relocate() gives it the rank's grain indices. A share's share is the share of the whole
  // constraint in the share's state (for new cuts between the ranks).
  using PartGather = std::function<void(std::span<double> volume, std::span<double> pressure)>;
  PoreConstraint share(std::vector<std::int32_t> parts, std::size_t own_begin, std::size_t own_end,
                       PartGather gather) const;
  // A share's grains, ascending in this constraint's indices: its cells' corners and its faces'.
  std::vector<std::int32_t> grains_read() const;
  // A share's grains as the rank holds them now: global_of_local[i] is the index the whole
  // constraint knows local grain i by; its own grains are the local [own.first, own.second).
  // std::invalid_argument when one it reads is not held.
  void relocate(std::span<const std::int64_t> global_of_local, std::pair<std::size_t, std::size_t> own);
  // The water a share has stored and drained (drainage only) and its last inflows, so that this
  // whole constraint's next add_forces (dt = 0) describes the ranks' state.
  void take_water(const PoreConstraint& share);

  // An upper bound on the largest omega^2 (1/s^2) of the pore stiffness K = sum_P Kw/V0_P g_P g_P^T
  // (g_P = dV_P/dx) on the grains' masses, for the stable time step; inv_mass = 0 for fixed grains.
  // With one grain free it is Kw |n|^2 / (36 V_P m) (docs/physics.md); a part's grains move together,
  // which is stiffer. On the 14000-grain packing it is 1.5-1.9x the true value (power iteration).
  // The boundary layer is one more part (the walls are not grains: they move as their control
  // says).
  double max_stiffness_over_mass(std::span<const Vec3> positions,
                                 std::span<const double> inv_mass) const;

  const PoreMesh& mesh() const { return mesh_; }
  double kw() const { return kw_; }
  std::size_t n_grains() const { return n_grains_; }
  std::size_t n_cells() const { return mesh_.cells.size(); }
  std::int32_t n_parts() const { return mesh_.n_parts; }
  std::int32_t part_of_cell(std::size_t cell) const { return mesh_.part[cell]; }
  bool has_boundary_layer() const { return layer_v0_.has_value(); }
  // The parts that hold water: the mesh's and, with it, the boundary layer (index n_parts).
  std::int32_t water_parts() const { return mesh_.n_parts + (layer_v0_ ? 1 : 0); }

  // State of the last add_forces.
  double part_pressure(std::int32_t part) const { return u_part_[part]; }  // u_P, Pa
  double part_volume(std::int32_t part) const { return v_part_[part]; }    // V_P, m^3
  double part_reference_volume(std::int32_t part) const { return v0_part_[part]; }
  // A whole constraint's (a share has only its parts' cells).
  double cell_volume(std::size_t cell) const { return cell_volume_[slot_of_cell_[cell]]; }
  // The boundary layer's u_L (Pa), V_L and V0_L (m^3); u_L = 0 without a layer.
  double layer_pressure() const { return u_part_.back(); }
  double layer_volume() const { return layer_v_; }
  double layer_reference_volume() const { return layer_v0_.value_or(0.0); }
  std::size_t inverted_cells() const;  // cells with V <= 0
  // The water stored, W_P (m^3; V0_P without drainage; the layer's at n_parts), the water that has
  // left through drained walls (m^3), and a part's net inflow over the last step (m^3/s).
  double water(std::int32_t part) const;
  double stored_water() const;  // sum of water(p) over the water_parts()
  double drained_water() const { return drained_; }
  double inflow(std::int32_t part) const;
  const FlowNetwork* flow_network() const { return drainage_ ? &drainage_->network() : nullptr; }
  // sum_P Kw (V_P - W_P)^2 / (2 V0_P), J, the boundary layer included.
  double energy() const;
  // sum V / sum V0 - 1 of the cells, expansion positive (the volumetric strain is its negative).
  double relative_volume_change() const;
  // sum over cells of u V, plus u_L V_L: the whole water's, Pa m^3.
  double pressure_volume_sum() const;

 private:
  double cells_pressure_volume_sum() const;  // sum over cells of u V
  // With drainage: the step's flows (dt > 0) and every pressure from its stored water.
  void drained_pressures(double dt);
  double reference_volume(std::size_t p) const { return p < v0_part_.size() ? v0_part_[p] : *layer_v0_; }
  std::span<const std::int32_t> faces_of(std::size_t grain) const;  // ascending, no padding
  // grain_begin_ and grain_faces_ for n grains, the faces of [first, last) listed (the others none).
  void list_grain_faces(std::size_t n, std::size_t first, std::size_t last);
  // add_forces after the volumes: the layer's and drained pressures (one thread), the face forces.
  // Called by every thread of a team.
  void add_face_forces(const Vec3* x, double box_volume, Vec3* forces, double dt);

  struct Kernel;  // add_forces' loops at each instruction-set level (pore_constraint.cpp)

  // A face between two parts, or on the hull: the only faces that carry force, since a part's
  // dV_P/dx_k is a sixth of the summed area normals (twice the area) of its boundary faces at k.
  struct Face {
    std::int32_t a, b, c;  // grains, ordered so (x_b - x_a) x (x_c - x_a) points out of `inside`
    std::int32_t inside, outside;  // parts; outside = n_parts on the hull (the layer, or u = 0)
  };
  // The faces that carry force, listed as the cells' faces in the order `cells` (mesh indices)
  // gives, each once.
  static std::vector<Face> boundary_faces(const PoreMesh& mesh,
                                          std::span<const std::int32_t> cells);

  PoreMesh mesh_;
  double kw_;
  std::size_t n_grains_;
  // The parts whose volumes it sums (every part, but in a share), their cells sorted by part (then
  // mesh index), so each part's volume is one contiguous sum: parts_[i]'s cells are
  // cells_[part_begin_[i], part_begin_[i + 1]).
  std::vector<std::int32_t> parts_;
  std::vector<Cell> cells_;
  std::vector<std::int32_t> slot_of_cell_;  // mesh cell -> position in cells_ (a whole constraint's)
  std::vector<std::int32_t> part_begin_;
  std::vector<double> cell_volume_;
  std::vector<double> v0_part_, v_part_, u_part_;  // u_part_ has a trailing u_L (0: no layer)
  std::optional<double> layer_v0_;
  double layer_v_ = 0.0;
  std::unique_ptr<Drainage> drainage_;  // null: undrained parts, the paper's model
  std::vector<double> water_;           // W_P, the layer's last (drainage only)
  std::vector<double> network_v_, network_u_;  // the volumes and pressures a step solves for
  double drained_ = 0.0;
  std::vector<Face> faces_;
  // A Vec3 in 32 bytes, so that the AVX2 loops move it as one register (`spare` is their fourth
  // lane, summed and never used).
  struct alignas(32) Padded {
    Vec3 v;
    double spare = 0.0;
  };
  // A team's loops: (u_inside - u_outside) / 6 times each face's outward normal, and one entry
  // more, at index faces_.size(): the zero that pads every grain's list in grain_faces_ to an even
  // length.
  std::vector<Padded> face_force_;
  std::vector<std::int32_t> grain_begin_, grain_faces_;  // CSR: grain -> its faces, ascending
  // One thread's loop: each grain's sum of its faces' forces, zero between steps.
  std::vector<Padded> grain_sum_;
  bool avx2_ = false;
  // A share's cells and faces in the whole constraint's grain indices (relocate() maps them to the
  // rank's), how many grains that has, and how it learns the other parts' volumes and pressures.
  struct Share {
    std::vector<Cell> cells;
    std::vector<Face> faces;
    std::size_t whole_grains;
    PartGather gather;
  };
  std::unique_ptr<Share> share_;  // null: the whole constraint
};

}  // namespace quicksand::pore
