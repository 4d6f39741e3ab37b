#include "engine/pore/tet_overlap.hpp"

#include <algorithm>
#include <cmath>

#include "engine/pore/tet_geometry.hpp"

namespace quicksand::pore {
namespace {

// A tetrahedron clipped by four planes has at most 8 faces of at most 8 corners: fixed arrays, so
// the clip allocates nothing (a remesh clips every new cell against its old neighbours).
constexpr int kMaxCorners = 16;
constexpr int kMaxFaces = 8;

struct Polygon {
  std::array<Vec3, kMaxCorners> corner;
  int n = 0;
  void add(const Vec3& x) { corner[n++] = x; }
};

// Faces ordered counter-clockwise seen from outside.
struct Polyhedron {
  std::array<Polygon, kMaxFaces> face;
  int n = 0;
};

// The half-space n . x <= h, n the outward normal of a face of the clipping tetrahedron; points
// within `eps` of the plane count as on it, so the faces two cells share give no sliver.
struct Plane {
  Vec3 n;
  double h, eps;
  double side(const Vec3& x) const {
    const double d = dot(n, x) - h;
    return std::abs(d) <= eps ? 0.0 : d;
  }
};

// Corners in positive orientation (CGAL's), so that kOppositeFace's faces point outwards.
Tet oriented(Tet t) {
  if (tet_volume(t[0], t[1], t[2], t[3]) < 0.0) std::swap(t[2], t[3]);
  return t;
}

double longest_edge(const Tet& t) {
  double l2 = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) l2 = std::max(l2, norm2(t[i] - t[j]));
  return std::sqrt(l2);
}

std::array<Plane, 4> face_planes(const Tet& t, double length) {
  std::array<Plane, 4> planes;
  for (int k = 0; k < 4; ++k) {
    const auto& o = kOppositeFace[k];
    const Vec3 n = cross(t[o[1]] - t[o[0]], t[o[2]] - t[o[0]]);
    planes[k] = {n, dot(n, t[o[0]]), 1e-13 * std::sqrt(norm2(n)) * length};
  }
  return planes;
}

Polyhedron polyhedron(const Tet& t) {
  Polyhedron p;
  for (int k = 0; k < 4; ++k) {
    const auto& o = kOppositeFace[k];
    Polygon& f = p.face[p.n++];
    for (const int i : o) f.add(t[i]);
  }
  return p;
}

// Where the edge from `in` (side < 0) to `out` (side > 0) crosses the plane, always interpolated
// from the inside corner, so the two faces that share the edge get the same point to the bit.
Vec3 crossing(const Vec3& in, double d_in, const Vec3& out, double d_out) {
  return in + (out - in) * (d_in / (d_in - d_out));
}

// The cap's corners in counter-clockwise order seen along +n (from outside the kept half).
void order_around(Polygon& cap, const Vec3& n) {
  Vec3 centre{};
  for (int i = 0; i < cap.n; ++i) centre += cap.corner[i];
  centre = centre * (1.0 / cap.n);
  const Vec3 u = cap.corner[0] - centre;
  const Vec3 v = cross(n, u);
  std::array<std::pair<double, int>, kMaxCorners> angle;
  for (int i = 0; i < cap.n; ++i) {
    const Vec3 r = cap.corner[i] - centre;
    angle[i] = {std::atan2(dot(r, v), dot(r, u)), i};
  }
  std::sort(angle.begin(), angle.begin() + cap.n);
  Polygon sorted;
  for (int i = 0; i < cap.n; ++i) sorted.add(cap.corner[angle[i].second]);
  cap = sorted;
}

void add_unique(Polygon& cap, const Vec3& x) {
  for (int i = 0; i < cap.n; ++i)
    if (cap.corner[i].x == x.x && cap.corner[i].y == x.y && cap.corner[i].z == x.z) return;
  if (cap.n < kMaxCorners) cap.add(x);
}

// Sutherland-Hodgman on every face, then the cap: the polygon the plane cuts, made of the corners
// on it. Returns false when nothing is left.
bool clip(Polyhedron& p, const Plane& plane) {
  bool outside = false, inside = false;
  for (int f = 0; f < p.n; ++f)
    for (int i = 0; i < p.face[f].n; ++i) {
      const double d = plane.side(p.face[f].corner[i]);
      outside |= d > 0.0;
      inside |= d < 0.0;
    }
  if (!outside) return true;
  if (!inside) return false;
  Polyhedron kept;
  Polygon cap;
  for (int f = 0; f < p.n; ++f) {
    const Polygon& face = p.face[f];
    Polygon out;
    for (int i = 0; i < face.n; ++i) {
      const Vec3& a = face.corner[i];
      const Vec3& b = face.corner[(i + 1) % face.n];
      const double da = plane.side(a), db = plane.side(b);
      if (da <= 0.0) out.add(a);
      if (da == 0.0) add_unique(cap, a);
      if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
        const Vec3 x = da < 0.0 ? crossing(a, da, b, db) : crossing(b, db, a, da);
        out.add(x);
        add_unique(cap, x);
      }
    }
    if (out.n >= 3 && kept.n < kMaxFaces) kept.face[kept.n++] = out;
  }
  if (cap.n >= 3 && kept.n < kMaxFaces) {
    order_around(cap, plane.n);
    kept.face[kept.n++] = cap;
  }
  p = kept;
  return p.n >= 4;
}

// Divergence theorem: a sixth of sum over the faces' fans of r . (a x b), about the first corner.
double volume(const Polyhedron& p) {
  const Vec3 o = p.face[0].corner[0];
  double v = 0.0;
  for (int f = 0; f < p.n; ++f) {
    const Polygon& face = p.face[f];
    const Vec3 a = face.corner[0] - o;
    for (int i = 1; i + 1 < face.n; ++i)
      v += dot(a, cross(face.corner[i] - o, face.corner[i + 1] - o));
  }
  return std::max(0.0, v / 6.0);
}

// Whether every corner of `t` lies on the outside (or on) one of the planes: no shared volume.
bool separated(const std::array<Plane, 4>& planes, const Tet& t) {
  for (const Plane& plane : planes) {
    bool all_out = true;
    for (const Vec3& x : t) all_out = all_out && plane.side(x) >= 0.0;
    if (all_out) return true;
  }
  return false;
}

}  // namespace

double overlap_volume(const Tet& a_in, const Tet& b_in) {
  const Tet a = oriented(a_in), b = oriented(b_in);
  if (!(tet_volume(a[0], a[1], a[2], a[3]) > 0.0) || !(tet_volume(b[0], b[1], b[2], b[3]) > 0.0))
    return 0.0;
  const double length = std::max(longest_edge(a), longest_edge(b));
  const std::array<Plane, 4> planes_a = face_planes(a, length);
  if (separated(planes_a, b) || separated(face_planes(b, length), a)) return 0.0;
  Polyhedron p = polyhedron(b);
  for (const Plane& plane : planes_a)
    if (!clip(p, plane)) return 0.0;
  return volume(p);
}

}  // namespace quicksand::pore
