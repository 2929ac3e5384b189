#pragma once
// A block's shape: a closed polyhedron whose faces are vertex-index loops,
// counter-clockwise seen from outside (outward normals by the right-hand rule).
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

namespace dda {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct Polyhedron {
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
};

/// Volume, centroid, and second moments about the centroid S = int (x-c)(x-c)^T dV
/// (a volume integral, not the inertia tensor; that is tr(S) I - S).
struct MassProperties {
  double volume = 0;
  Vec3 centroid = Vec3::Zero();
  Mat3 second_moments = Mat3::Zero();
};

/// Simplex integration over the faces (formulation section 2); exact for convex and concave
/// closed polyhedra with planar, possibly non-convex faces. Signed: an inverted block has V < 0.
MassProperties mass_properties(const Polyhedron& p);

/// Newell normal of face f (unit, outward for a correctly oriented face; zero if degenerate).
Vec3 face_normal(const Polyhedron& p, int f);

/// face_normal's arithmetic on a loop of m points given by at(k) (k in [0, m)): the same bits as
/// face_normal on a polyhedron whose face holds these points in this order (the OBT's faces are
/// computed from its grid without building the polyhedron, contact/terrain_grid.h).
template <class At>
Vec3 loop_normal(size_t m, const At& at) {
  Vec3 n = Vec3::Zero();
  const Vec3 o = at(0);
  for (size_t k = 0; k < m; ++k) {  // Newell's method, about the first vertex
    const Vec3 a = at(k) - o, b = at((k + 1) % m) - o;
    n += a.cross(b);
  }
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3(Vec3::Zero());
}

/// The first defect that makes `p` unusable as a DDA block, or nullopt if it is a valid closed,
/// manifold, outward-oriented, non-self-intersecting polyhedron of positive volume.
/// Messages are short phrases such as "open: edge 3-7 belongs to 1 face".
std::optional<std::string> find_defect(const Polyhedron& p);

}  // namespace dda
