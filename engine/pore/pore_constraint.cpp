#include "engine/pore/pore_constraint.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/core/team_region.hpp"
#include "engine/pore/cell_graph.hpp"
#include "engine/pore/tet_geometry.hpp"

#if defined(QUICKSAND_DISPATCH)
#include <immintrin.h>
#endif

namespace quicksand::pore {
namespace {

void check_size(const char* what, std::size_t got, std::size_t want) {
  if (got != want) {
    throw std::invalid_argument(std::string("pore constraint: ") + what + " has " +
                                std::to_string(got) + " entries for " + std::to_string(want) +
                                " grains");
  }
}

// V0_P per part, each summed over its cells in mesh order: the order add_forces sums V_P in (its
// cells are sorted stably by part), so V_P == V0_P exactly at the reference positions.
std::vector<double> part_reference_volumes(const PoreMesh& mesh) {
  std::vector<double> v0(static_cast<std::size_t>(mesh.n_parts), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) v0[mesh.part[c]] += mesh.reference_volume[c];
  return v0;
}

// Thread t's slice of n items: contiguous, in order. Every loop of add_forces computes each item
// from the inputs alone, so how the items are shared changes no bit.
std::pair<std::ptrdiff_t, std::ptrdiff_t> slice(std::ptrdiff_t n, int t, int threads) {
  return {n * t / threads, n * (t + 1) / threads};
}

#if defined(QUICKSAND_DISPATCH)
// x, y, z of a Vec3 and 0 in the last lane, without reading past it.
[[gnu::target("arch=x86-64-v3")]] inline __m256d load(const Vec3& v) {
  return _mm256_maskload_pd(&v.x, _mm256_set_epi64x(0, -1, -1, -1));
}

// cross(b, c) of vec3.hpp, lane by lane: x = b.y c.z - b.z c.y, y = b.z c.x - b.x c.z, ...
[[gnu::target("arch=x86-64-v3")]] inline __m256d cross(__m256d b, __m256d c) {
  const __m256d b_yzx = _mm256_permute4x64_pd(b, _MM_SHUFFLE(3, 0, 2, 1));
  const __m256d b_zxy = _mm256_permute4x64_pd(b, _MM_SHUFFLE(3, 1, 0, 2));
  const __m256d c_yzx = _mm256_permute4x64_pd(c, _MM_SHUFFLE(3, 0, 2, 1));
  const __m256d c_zxy = _mm256_permute4x64_pd(c, _MM_SHUFFLE(3, 1, 0, 2));
  return _mm256_sub_pd(_mm256_mul_pd(b_yzx, c_zxy), _mm256_mul_pd(b_zxy, c_yzx));
}

// Four points as their x, y and z, one point a lane.
struct Corners {
  __m256d x, y, z;
};

[[gnu::target("arch=x86-64-v3")]] inline Corners transpose(const Vec3& p, const Vec3& q,
                                                           const Vec3& r, const Vec3& s) {
  const __m256d pq = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&p.x)),
                                          _mm_loadu_pd(&q.x), 1);  // px py qx qy
  const __m256d rs = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&r.x)),
                                          _mm_loadu_pd(&s.x), 1);  // rx ry sx sy
  const __m256d pr = _mm256_permute2f128_pd(pq, rs, 0x20);         // px py rx ry
  const __m256d qs = _mm256_permute2f128_pd(pq, rs, 0x31);         // qx qy sx sy
  return {_mm256_unpacklo_pd(pr, qs), _mm256_unpackhi_pd(pr, qs),
          _mm256_set_pd(s.z, r.z, q.z, p.z)};
}
#endif

}  // namespace

// add_forces' three loops over one thread's share. The x86-64 form is plain C++; the AVX2 form
// does the same operations on the same operands in the same order, four cells or the three
// coordinates of one face a register. The x86-64 form takes 8 cycles a cell, bound by its number
// of instructions: at 14000 grains the AVX2 form takes 0.29 ms a step against 0.42.
struct PoreConstraint::Kernel {
  using Volumes = void (*)(PoreConstraint&, const Vec3*, std::ptrdiff_t, std::ptrdiff_t);
  using FaceForces = Volumes;
  using Gather = void (*)(const PoreConstraint&, Vec3*, std::ptrdiff_t, std::ptrdiff_t);
  using Scatter = void (*)(PoreConstraint&, const Vec3*, Vec3*);
  struct Loops {
    Volumes volumes;
    FaceForces face_forces;
    Gather gather;
    Scatter scatter;
  };

  // A face's force over its outward normal (twice its area normal): (u_inside - u_outside) / 6.
  static double weight(const Face& face, const double* u) {
    return (u[face.inside] - u[face.outside]) * (1.0 / 6.0);
  }

  // V of the cells [first, last).
  static void volumes(PoreConstraint& pc, const Vec3* x, std::ptrdiff_t first,
                      std::ptrdiff_t last) {
    const Cell* cells = pc.cells_.data();
    double* volume = pc.cell_volume_.data();
    for (std::ptrdiff_t i = first; i < last; ++i) {
      const Cell& v = cells[i];
      volume[i] = tet_volume(x[v[0]], x[v[1]], x[v[2]], x[v[3]]);
    }
  }

  // The forces of the faces [first, last), from the parts' pressures.
  static void face_forces(PoreConstraint& pc, const Vec3* x, std::ptrdiff_t first,
                          std::ptrdiff_t last) {
    const Face* faces = pc.faces_.data();
    const double* u = pc.u_part_.data();
    Padded* force = pc.face_force_.data();
    for (std::ptrdiff_t f = first; f < last; ++f) {
      const Face& face = faces[f];
      const Vec3 xa = x[face.a];
      force[f].v = cross(x[face.b] - xa, x[face.c] - xa) * weight(face, u);
    }
  }

  // forces[g] += the sum of grain g's face forces in their numbering order, for the grains
  // [first, last). Two faces a turn: the lists' lengths vary from grain to grain, and the loop's
  // exit, mispredicted once a grain, cost a third of this loop with one face a turn (14000
  // grains). The padding adds +0, which leaves a sum started at +0 bitwise unchanged.
  static void gather(const PoreConstraint& pc, Vec3* forces, std::ptrdiff_t first,
                     std::ptrdiff_t last) {
    const std::int32_t* begin = pc.grain_begin_.data();
    const std::int32_t* faces = pc.grain_faces_.data();
    const Padded* force = pc.face_force_.data();
    for (std::ptrdiff_t g = first; g < last; ++g) {
      Vec3 sum{};
      for (std::int32_t j = begin[g]; j < begin[g + 1]; j += 2) {
        sum += force[faces[j]].v;
        sum += force[faces[j + 1]].v;
      }
      forces[g] += sum;
    }
  }

  // One thread: each face's force added to its grains' sums as it is made, in the faces'
  // numbering order, which is the order gather sums them in; no face force and no grain's list
  // travels through memory (at 14000 grains 0.08 ms a step less than face_forces + gather).
  // The sums are left at zero for the next step.
  static void scatter(PoreConstraint& pc, const Vec3* x, Vec3* forces) {
    const double* u = pc.u_part_.data();
    Padded* sum = pc.grain_sum_.data();
    for (const Face& face : pc.faces_) {
      const Vec3 xa = x[face.a];
      const Vec3 force = cross(x[face.b] - xa, x[face.c] - xa) * weight(face, u);
      for (const std::int32_t g : {face.a, face.b, face.c}) sum[g].v += force;
    }
    for (std::size_t g = 0; g < pc.n_grains_; ++g) {
      forces[g] += sum[g].v;
      sum[g].v = Vec3{};
    }
  }

#if defined(QUICKSAND_DISPATCH)
  // tet_volume of four cells at a time, the rest as above.
  [[gnu::target("arch=x86-64-v3")]] static void volumes_avx2(PoreConstraint& pc, const Vec3* x,
                                                             std::ptrdiff_t first,
                                                             std::ptrdiff_t last) {
    const Cell* cells = pc.cells_.data();
    double* volume = pc.cell_volume_.data();
    std::ptrdiff_t i = first;
    for (; i + 4 <= last; i += 4) {
      const Cell* c = cells + i;
      Corners k[4];
      for (int n = 0; n < 4; ++n) k[n] = transpose(x[c[0][n]], x[c[1][n]], x[c[2][n]], x[c[3][n]]);
      const __m256d ax = _mm256_sub_pd(k[1].x, k[0].x), ay = _mm256_sub_pd(k[1].y, k[0].y),
                    az = _mm256_sub_pd(k[1].z, k[0].z);
      const __m256d bx = _mm256_sub_pd(k[2].x, k[0].x), by = _mm256_sub_pd(k[2].y, k[0].y),
                    bz = _mm256_sub_pd(k[2].z, k[0].z);
      const __m256d cx = _mm256_sub_pd(k[3].x, k[0].x), cy = _mm256_sub_pd(k[3].y, k[0].y),
                    cz = _mm256_sub_pd(k[3].z, k[0].z);
      const __m256d nx = _mm256_sub_pd(_mm256_mul_pd(by, cz), _mm256_mul_pd(bz, cy));
      const __m256d ny = _mm256_sub_pd(_mm256_mul_pd(bz, cx), _mm256_mul_pd(bx, cz));
      const __m256d nz = _mm256_sub_pd(_mm256_mul_pd(bx, cy), _mm256_mul_pd(by, cx));
      const __m256d dot = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ax, nx), _mm256_mul_pd(ay, ny)),
                                        _mm256_mul_pd(az, nz));
      _mm256_storeu_pd(volume + i, _mm256_mul_pd(dot, _mm256_set1_pd(1.0 / 6.0)));
    }
    volumes(pc, x, i, last);
  }

  [[gnu::target("arch=x86-64-v3")]] static void face_forces_avx2(PoreConstraint& pc, const Vec3* x,
                                                                 std::ptrdiff_t first,
                                                                 std::ptrdiff_t last) {
    const Face* faces = pc.faces_.data();
    const double* u = pc.u_part_.data();
    Padded* force = pc.face_force_.data();
    for (std::ptrdiff_t f = first; f < last; ++f) {
      const Face& face = faces[f];
      const __m256d xa = load(x[face.a]);
      const __m256d n =
          cross(_mm256_sub_pd(load(x[face.b]), xa), _mm256_sub_pd(load(x[face.c]), xa));
      _mm256_store_pd(&force[f].v.x, _mm256_mul_pd(n, _mm256_set1_pd(weight(face, u))));
    }
  }

  [[gnu::target("arch=x86-64-v3")]] static void gather_avx2(const PoreConstraint& pc, Vec3* forces,
                                                            std::ptrdiff_t first,
                                                            std::ptrdiff_t last) {
    const std::int32_t* begin = pc.grain_begin_.data();
    const std::int32_t* faces = pc.grain_faces_.data();
    const Padded* force = pc.face_force_.data();
    for (std::ptrdiff_t g = first; g < last; ++g) {
      __m256d sum = _mm256_setzero_pd();
      for (std::int32_t j = begin[g]; j < begin[g + 1]; j += 2) {
        sum = _mm256_add_pd(sum, _mm256_load_pd(&force[faces[j]].v.x));
        sum = _mm256_add_pd(sum, _mm256_load_pd(&force[faces[j + 1]].v.x));
      }
      const __m256d total = _mm256_add_pd(load(forces[g]), sum);
      _mm_storeu_pd(&forces[g].x, _mm256_castpd256_pd128(total));
      _mm_store_sd(&forces[g].z, _mm256_extractf128_pd(total, 1));
    }
  }

  [[gnu::target("arch=x86-64-v3")]] static void scatter_avx2(PoreConstraint& pc, const Vec3* x,
                                                             Vec3* forces) {
    const double* u = pc.u_part_.data();
    Padded* sum = pc.grain_sum_.data();
    for (const Face& face : pc.faces_) {
      const __m256d xa = load(x[face.a]);
      const __m256d n =
          cross(_mm256_sub_pd(load(x[face.b]), xa), _mm256_sub_pd(load(x[face.c]), xa));
      const __m256d force = _mm256_mul_pd(n, _mm256_set1_pd(weight(face, u)));
      for (const std::int32_t g : {face.a, face.b, face.c})
        _mm256_store_pd(&sum[g].v.x, _mm256_add_pd(_mm256_load_pd(&sum[g].v.x), force));
    }
    for (std::size_t g = 0; g < pc.n_grains_; ++g) {
      const __m256d total = _mm256_add_pd(load(forces[g]), _mm256_load_pd(&sum[g].v.x));
      _mm_storeu_pd(&forces[g].x, _mm256_castpd256_pd128(total));
      _mm_store_sd(&forces[g].z, _mm256_extractf128_pd(total, 1));
      _mm256_store_pd(&sum[g].v.x, _mm256_setzero_pd());
    }
  }
#endif

  static Loops at(bool avx2) {
#if defined(QUICKSAND_DISPATCH)
    if (avx2) return {volumes_avx2, face_forces_avx2, gather_avx2, scatter_avx2};
#endif
    (void)avx2;
    return {volumes, face_forces, gather, scatter};
  }
};

PoreConstraint::PoreConstraint(PoreMesh mesh, double kw, std::size_t n_grains,
                               std::optional<double> layer_v0)
    : mesh_(std::move(mesh)), kw_(kw), n_grains_(n_grains), layer_v0_(layer_v0) {
  if (!(kw >= 0.0) || !std::isfinite(kw)) {
    throw std::invalid_argument("pore constraint: Kw must be finite and >= 0, got " +
                                std::to_string(kw));
  }
  if (layer_v0_ && !(*layer_v0_ > 0.0 && std::isfinite(*layer_v0_))) {
    throw std::invalid_argument(
        "pore constraint: the boundary layer's reference volume must be finite and > 0, got " +
        std::to_string(*layer_v0_) + " m^3 (is the box around the grain centres?)");
  }
  validate(mesh_, n_grains);
  const std::size_t n_cells = mesh_.cells.size();
  const auto n_parts = static_cast<std::size_t>(mesh_.n_parts);

  // Cells by part, each part's in mesh order: the order its volume is summed in, and the order
  // the faces are listed in, which is the order a grain sums its faces' forces in.
  std::vector<std::int32_t> order(n_cells);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::int32_t a, std::int32_t b) { return mesh_.part[a] < mesh_.part[b]; });
  cells_.resize(n_cells);
  slot_of_cell_.resize(n_cells);
  cell_volume_.resize(n_cells);
  part_begin_.assign(n_parts + 1, 0);
  for (std::size_t i = 0; i < n_cells; ++i) {
    const std::int32_t c = order[i];
    cells_[i] = mesh_.cells[c];
    slot_of_cell_[c] = static_cast<std::int32_t>(i);
    cell_volume_[i] = mesh_.reference_volume[c];
    ++part_begin_[mesh_.part[c] + 1];
  }
  std::partial_sum(part_begin_.begin(), part_begin_.end(), part_begin_.begin());
  parts_.resize(n_parts);
  std::iota(parts_.begin(), parts_.end(), 0);
  v0_part_ = part_reference_volumes(mesh_);
  v_part_ = v0_part_;
  u_part_.assign(n_parts + 1, 0.0);
  layer_v_ = layer_v0_.value_or(0.0);

  faces_ = boundary_faces(mesh_, order);
  face_force_.assign(faces_.size() + 1, Padded{});
  list_grain_faces(n_grains, 0, n_grains);
  avx2_ = avx2_runnable();
}

void PoreConstraint::list_grain_faces(std::size_t n, std::size_t first, std::size_t last) {
  const auto listed = [&](std::int32_t g) { return static_cast<std::size_t>(g) >= first && static_cast<std::size_t>(g) < last; };
  std::vector<std::int32_t> count(n, 0);
  for (const Face& f : faces_)
    for (const std::int32_t g : {f.a, f.b, f.c})
      if (listed(g)) ++count[g];
  grain_begin_.assign(n + 1, 0);
  for (std::size_t g = 0; g < n; ++g)
    grain_begin_[g + 1] = grain_begin_[g] + (count[g] + 1) / 2 * 2;  // even: add_forces takes pairs
  const auto pad = static_cast<std::int32_t>(faces_.size());
  grain_faces_.assign(static_cast<std::size_t>(grain_begin_.back()), pad);
  std::vector<std::int32_t> fill(grain_begin_.begin(), grain_begin_.end() - 1);
  for (std::size_t f = 0; f < faces_.size(); ++f)
    for (const std::int32_t g : {faces_[f].a, faces_[f].b, faces_[f].c})
      if (listed(g)) grain_faces_[fill[g]++] = static_cast<std::int32_t>(f);
  grain_sum_.assign(n, Padded{});
}

PoreConstraint PoreConstraint::share(std::vector<std::int32_t> parts, std::size_t own_begin, std::size_t own_end,
                                     PartGather gather) const {
  // The whole constraint anew from the mesh (a share holds only its own cells and faces), in this
  // one's state: a share has every part's volume and pressure, and all the water, too.
  PoreConstraint s(mesh_, kw_, share_ ? share_->whole_grains : n_grains_, layer_v0_);
  if (drainage_) {
    s.drain(drainage_->network(), water_, drained_);
    s.drainage_->take_inflow(drainage_->inflow());
  }
  s.avx2_ = avx2_;
  s.v_part_ = v_part_;
  s.u_part_ = u_part_;
  s.layer_v_ = layer_v_;
  std::vector<Cell> cells;
  std::vector<double> volumes;
  std::vector<std::int32_t> begin{0};
  std::int32_t previous = -1;
  for (const std::int32_t p : parts) {
    if (p <= previous || p >= mesh_.n_parts)
      throw std::invalid_argument("pore constraint: a share's parts must be ascending parts of the mesh");
    for (std::int32_t i = s.part_begin_[p]; i < s.part_begin_[p + 1]; ++i) {
      cells.push_back(s.cells_[i]);
      volumes.push_back(s.cell_volume_[i]);
    }
    begin.push_back(static_cast<std::int32_t>(cells.size()));
    previous = p;
  }
  const auto own = [&](std::int32_t g) { return static_cast<std::size_t>(g) >= own_begin && static_cast<std::size_t>(g) < own_end; };
  std::vector<Face> faces;
  for (const Face& f : s.faces_)
    if (own(f.a) || own(f.b) || own(f.c)) faces.push_back(f);
  s.parts_ = std::move(parts);
  s.cells_ = cells;
  s.cell_volume_ = std::move(volumes);
  s.part_begin_ = std::move(begin);
  s.slot_of_cell_.clear();
  s.faces_ = faces;
  s.face_force_.assign(faces.size() + 1, Padded{});
  s.share_ = std::make_unique<Share>(
      Share{std::move(cells), std::move(faces), s.n_grains_, std::move(gather)});
  s.list_grain_faces(0, 0, 0);  // relocate() lists them
  s.n_grains_ = 0;
  return s;
}

std::vector<std::int32_t> PoreConstraint::grains_read() const {
  if (!share_) throw std::logic_error("pore constraint: grains_read() of the whole constraint");
  std::vector<std::int32_t> grains;
  for (const Cell& c : share_->cells) grains.insert(grains.end(), c.begin(), c.end());
  for (const Face& f : share_->faces) grains.insert(grains.end(), {f.a, f.b, f.c});
  std::sort(grains.begin(), grains.end());
  grains.erase(std::unique(grains.begin(), grains.end()), grains.end());
  return grains;
}

void PoreConstraint::relocate(std::span<const std::int64_t> global_of_local, std::pair<std::size_t, std::size_t> own) {
  if (!share_) throw std::logic_error("pore constraint: relocate() of the whole constraint");
  std::vector<std::int32_t> local(share_->whole_grains, -1);
  for (std::size_t i = 0; i < global_of_local.size(); ++i) {
    const std::int64_t g = global_of_local[i];
    if (g >= 0 && static_cast<std::size_t>(g) < local.size()) local[static_cast<std::size_t>(g)] = static_cast<std::int32_t>(i);
  }
  const auto at = [&](std::int32_t g) {
    if (local[static_cast<std::size_t>(g)] < 0)
      throw std::invalid_argument("pore constraint: the rank does not hold grain " + std::to_string(g) + ", which its share reads");
    return local[static_cast<std::size_t>(g)];
  };
  for (std::size_t i = 0; i < cells_.size(); ++i)
    for (int k = 0; k < 4; ++k) cells_[i][k] = at(share_->cells[i][k]);
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    const Face& face = share_->faces[f];
    faces_[f] = {at(face.a), at(face.b), at(face.c), face.inside, face.outside};
  }
  n_grains_ = global_of_local.size();
  list_grain_faces(n_grains_, own.first, own.second);
}

void PoreConstraint::take_water(const PoreConstraint& share) {
  if (!drainage_) return;
  water_ = share.water_;
  drained_ = share.drained_;
  drainage_->take_inflow(share.drainage_->inflow());
}

bool PoreConstraint::avx2_runnable() {
#if defined(QUICKSAND_DISPATCH)
  __builtin_cpu_init();
  return __builtin_cpu_supports("x86-64-v3");
#else
  return false;
#endif
}

void PoreConstraint::use_avx2(bool on) {
  if (on && !avx2_runnable())
    throw std::invalid_argument("pore constraint: this build or CPU has no AVX2 (x86-64-v3) loops");
  avx2_ = on;
}

std::vector<PoreConstraint::Face> PoreConstraint::boundary_faces(
    const PoreMesh& mesh, std::span<const std::int32_t> cells) {
  const std::vector<Cell> neighbours = face_neighbours(mesh.cells);
  std::vector<Face> faces;
  for (const std::int32_t c : cells) {
    const std::int32_t p = mesh.part[c];
    for (int k = 0; k < 4; ++k) {
      const std::int32_t d = neighbours[c][k];
      if (d != kHull && (mesh.part[d] == p || d < c)) continue;  // no force, or already listed
      const auto& o = kOppositeFace[k];
      const Cell& v = mesh.cells[c];
      faces.push_back({v[o[0]], v[o[1]], v[o[2]], p, d == kHull ? mesh.n_parts : mesh.part[d]});
    }
  }
  return faces;
}

std::span<const std::int32_t> PoreConstraint::faces_of(std::size_t grain) const {
  const std::span<const std::int32_t> padded(grain_faces_.data() + grain_begin_[grain],
                                             grain_faces_.data() + grain_begin_[grain + 1]);
  const bool has_pad = !padded.empty() && padded.back() == static_cast<std::int32_t>(faces_.size());
  return padded.first(padded.size() - (has_pad ? 1 : 0));
}

double PoreConstraint::boundary_layer_volume(const PoreMesh& mesh, double box_volume) {
  const std::vector<double> v0 = part_reference_volumes(mesh);
  return box_volume - std::accumulate(v0.begin(), v0.end(), 0.0);
}

void PoreConstraint::drain(FlowNetwork network, std::vector<double> water, double drained) {
  const auto parts = static_cast<std::size_t>(water_parts());
  std::vector<double> v0(v0_part_);
  if (layer_v0_) v0.push_back(*layer_v0_);
  if (water.empty()) water = v0;
  if (water.size() != parts)
    throw std::invalid_argument("pore constraint: the stored water has " + std::to_string(water.size()) +
                                " parts, expected " + std::to_string(parts));
  for (const FlowNetwork::Pair& e : network.pairs)
    if (e.p < 0 || e.q <= e.p || static_cast<std::size_t>(e.q) >= parts || !(e.conductance > 0.0))
      throw std::invalid_argument("pore constraint: a flow pair outside the mesh's parts, or a conductance <= 0");
  for (const FlowNetwork::Outlet& o : network.outlets)
    if (o.part < 0 || static_cast<std::size_t>(o.part) >= parts || !(o.conductance > 0.0))
      throw std::invalid_argument("pore constraint: an outlet outside the mesh's parts, or a conductance <= 0");
  drainage_ = std::make_unique<Drainage>(std::move(network), std::move(v0), kw_);
  water_ = std::move(water);
  drained_ = drained;
  network_v_.assign(parts, 0.0);
  network_u_.assign(parts, 0.0);
}

void PoreConstraint::drained_pressures(double dt) {
  const std::size_t parts = water_.size();
  std::copy(v_part_.begin(), v_part_.end(), network_v_.begin());
  if (layer_v0_) network_v_[parts - 1] = layer_v_;
  if (dt > 0.0) drained_ += drainage_->step(network_v_, water_, network_u_, dt);
  // The law of the stored water, so that u, W and V agree to the bit after any step.
  for (std::size_t p = 0; p < parts; ++p)
    u_part_[p] = -kw_ * (network_v_[p] - water_[p]) / reference_volume(p);
}

double PoreConstraint::water(std::int32_t part) const {
  if (drainage_) return water_[static_cast<std::size_t>(part)];
  return reference_volume(static_cast<std::size_t>(part));
}

double PoreConstraint::stored_water() const {
  double sum = 0.0;
  for (std::int32_t p = 0; p < water_parts(); ++p) sum += water(p);
  return sum;
}

double PoreConstraint::inflow(std::int32_t part) const {
  return drainage_ ? drainage_->inflow()[static_cast<std::size_t>(part)] : 0.0;
}

void PoreConstraint::add_forces(std::span<const Vec3> positions, double box_volume,
                                std::span<Vec3> forces, std::size_t threaded_from, double dt) {
  check_size("positions", positions.size(), n_grains_);
  check_size("forces", forces.size(), n_grains_);
  const Vec3* x = positions.data();
  const auto n_cells = static_cast<std::ptrdiff_t>(cells_.size());
  const auto n_parts = static_cast<std::ptrdiff_t>(parts_.size());
  const auto n_grains = static_cast<std::ptrdiff_t>(n_grains_);
  const Kernel::Loops loops = Kernel::at(avx2_);
  const bool threaded = n_grains > static_cast<std::ptrdiff_t>(threaded_from);
  // Each loop writes only its own entries, each sum runs in a fixed order: no atomics and no
  // reduction whose result depends on the number of threads. A share learns the other parts'
  // volumes between two teams (the ranks' collective runs on one thread).
  team_region(threaded, [&] {
    const int t = omp_get_thread_num(), threads = omp_get_num_threads();
    const auto [first_cell, last_cell] = slice(n_cells, t, threads);
    loops.volumes(*this, x, first_cell, last_cell);
#pragma omp barrier
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n_parts; ++i) {
      const std::int32_t p = parts_[i];
      const double volume = std::accumulate(cell_volume_.begin() + part_begin_[i],
                                            cell_volume_.begin() + part_begin_[i + 1], 0.0);
      v_part_[p] = volume;
      if (!drainage_) u_part_[p] = -kw_ * (volume - v0_part_[p]) / v0_part_[p];
    }
    if (!share_) add_face_forces(x, box_volume, forces.data(), dt);
  });
  if (!share_) return;
  share_->gather(std::span(v_part_), std::span(u_part_).first(v_part_.size()));
  team_region(threaded, [&] { add_face_forces(x, box_volume, forces.data(), dt); });
}

void PoreConstraint::add_face_forces(const Vec3* x, double box_volume, Vec3* forces, double dt) {
  const int t = omp_get_thread_num(), threads = omp_get_num_threads();
  // The layer's volume sums the parts' in part order, as boundary_layer_volume sums the V0_P.
  if (layer_v0_ || drainage_) {
#pragma omp single
    {
      if (layer_v0_) {
        layer_v_ = box_volume - std::accumulate(v_part_.begin(), v_part_.end(), 0.0);
        if (!drainage_) u_part_[mesh_.n_parts] = -kw_ * (layer_v_ - *layer_v0_) / *layer_v0_;
      }
      if (drainage_) drained_pressures(dt);
    }
  }
  const Kernel::Loops loops = Kernel::at(avx2_);
  if (threads == 1) {
    loops.scatter(*this, x, forces);
  } else {
    const auto [first_face, last_face] = slice(static_cast<std::ptrdiff_t>(faces_.size()), t, threads);
    loops.face_forces(*this, x, first_face, last_face);
#pragma omp barrier
    const auto [first_grain, last_grain] = slice(static_cast<std::ptrdiff_t>(n_grains_), t, threads);
    loops.gather(*this, forces, first_grain, last_grain);
  }
}

double PoreConstraint::max_stiffness_over_mass(std::span<const Vec3> positions,
                                               std::span<const double> inv_mass) const {
  check_size("positions", positions.size(), n_grains_);
  check_size("inverse masses", inv_mass.size(), n_grains_);
  // With h_P = M^(-1/2) g_P and a_P = Kw / V0_P, the mass-scaled stiffness sum_P a_P h_P h_P^T has
  // the nonzero eigenvalues of the part Gram matrix G_PQ = sqrt(a_P a_Q) h_P . h_Q, which
  // Gershgorin bounds by its largest absolute row sum. Parts couple only through shared grains. The
  // geometric term u_P d2V_P/dx2 is left out: |u_P| << Kw. The boundary layer is row n_parts, its
  // gradient at a hull grain minus the hull faces' (V_L = V_box - sum V_P).
  const auto n_parts = static_cast<std::size_t>(mesh_.n_parts) + (layer_v0_ ? 1 : 0);
  // h_P,k for every part P whose boundary passes through grain k, from k's faces.
  std::vector<std::int32_t> grain_begin(n_grains_ + 1, 0), entry_grain;
  std::vector<std::pair<std::int32_t, Vec3>> entries;  // (P, h_P,k), grouped by grain k
  for (std::size_t g = 0; g < n_grains_; ++g) {
    const std::size_t first = entries.size();
    auto add = [&](std::int32_t part, const Vec3& gradient) {
      if (static_cast<std::size_t>(part) == n_parts) return;  // the hull, without a layer
      const auto it = std::find_if(entries.begin() + first, entries.end(),
                                   [&](const auto& e) { return e.first == part; });
      if (it == entries.end()) {
        entries.emplace_back(part, gradient);
      } else {
        it->second += gradient;
      }
    };
    if (inv_mass[g] > 0.0) {
      for (const std::int32_t face : faces_of(g)) {
        const Face& f = faces_[face];
        const Vec3 xa = positions[f.a];
        const Vec3 n = cross(positions[f.b] - xa, positions[f.c] - xa) * (1.0 / 6.0);
        add(f.inside, n);
        add(f.outside, -n);
      }
    }
    for (std::size_t e = first; e < entries.size(); ++e)
      entries[e].second *= std::sqrt(inv_mass[g]);
    entry_grain.resize(entries.size(), static_cast<std::int32_t>(g));
    grain_begin[g + 1] = static_cast<std::int32_t>(entries.size());
  }
  std::vector<std::int32_t> part_begin(n_parts + 1, 0), part_entries(entries.size());
  for (const auto& e : entries) ++part_begin[e.first + 1];
  std::partial_sum(part_begin.begin(), part_begin.end(), part_begin.begin());
  std::vector<std::int32_t> fill(part_begin.begin(), part_begin.end() - 1);
  for (std::size_t e = 0; e < entries.size(); ++e)
    part_entries[fill[entries[e].first]++] = static_cast<std::int32_t>(e);

  std::vector<double> gram(n_parts, 0.0);  // row P of G / sqrt(a_P a_Q), for the touched Q
  std::vector<char> touched(n_parts, 0);
  std::vector<std::int32_t> row_parts;
  double bound = 0.0;
  for (std::size_t p = 0; p < n_parts; ++p) {
    row_parts.clear();
    for (std::int32_t i = part_begin[p]; i < part_begin[p + 1]; ++i) {
      const std::int32_t e = part_entries[i];
      const std::int32_t g = entry_grain[e];
      for (std::int32_t j = grain_begin[g]; j < grain_begin[g + 1]; ++j) {
        const std::int32_t q = entries[j].first;
        if (!touched[q]) {
          touched[q] = 1;
          row_parts.push_back(q);
        }
        gram[q] += dot(entries[e].second, entries[j].second);
      }
    }
    double row = 0.0;
    for (const std::int32_t q : row_parts) {
      row += kw_ / std::sqrt(reference_volume(p) * reference_volume(q)) * std::abs(gram[q]);
      gram[q] = 0.0;
      touched[q] = 0;
    }
    bound = std::max(bound, row);
  }
  return bound;
}

std::size_t PoreConstraint::inverted_cells() const {
  return static_cast<std::size_t>(
      std::count_if(cell_volume_.begin(), cell_volume_.end(), [](double v) { return v <= 0.0; }));
}

double PoreConstraint::energy() const {
  // Without drainage the water is V0: these are exactly the undrained law's terms.
  auto stored = [&](double v, std::size_t p) {
    const double w = water(static_cast<std::int32_t>(p));
    return kw_ * (v - w) * (v - w) / (2.0 * reference_volume(p));
  };
  double e = 0.0;
  for (std::size_t p = 0; p < v0_part_.size(); ++p) e += stored(v_part_[p], p);
  return layer_v0_ ? e + stored(layer_v_, v0_part_.size()) : e;
}

double PoreConstraint::relative_volume_change() const {
  const double v = std::accumulate(v_part_.begin(), v_part_.end(), 0.0);
  const double v0 = std::accumulate(v0_part_.begin(), v0_part_.end(), 0.0);
  return v / v0 - 1.0;
}

double PoreConstraint::pressure_volume_sum() const {
  return cells_pressure_volume_sum() + layer_pressure() * layer_v_;
}

double PoreConstraint::cells_pressure_volume_sum() const {
  double uv = 0.0;
  for (std::size_t p = 0; p < v_part_.size(); ++p) uv += u_part_[p] * v_part_[p];
  return uv;
}

}  // namespace quicksand::pore
