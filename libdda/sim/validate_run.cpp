#include "sim/validate_run.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sim/contacts.h"
#include "util/error.h"

namespace dda {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

void bbox(const Polyhedron& p, Vec3& lo, Vec3& hi) {
  lo = hi = p.vertices.at(0);
  for (const Vec3& v : p.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
}

}  // namespace

double winding_number(const Polyhedron& poly, const Vec3& p) {
  double w = 0;
  for (const auto& f : poly.faces) {
    const Vec3 a = poly.vertices[f[0]] - p;
    for (size_t k = 1; k + 1 < f.size(); ++k) {
      const Vec3 b = poly.vertices[f[k]] - p, c = poly.vertices[f[k + 1]] - p;
      const double la = a.norm(), lb = b.norm(), lc = c.norm();
      const double num = a.dot(b.cross(c));
      const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
      w += 2 * std::atan2(num, den);  // solid angle (Van Oosterom and Strackee)
    }
  }
  return w / (4 * 3.14159265358979323846);
}

double distance_to_boundary(const Polyhedron& poly, const Vec3& p) {
  double best = 1e300;
  for (const auto& f : poly.faces) {
    const Vec3& a = poly.vertices[f[0]];
    for (size_t k = 1; k + 1 < f.size(); ++k)
      best = std::min(best, (closest_on_triangle(p, a, poly.vertices[f[k]], poly.vertices[f[k + 1]]) - p).norm());
  }
  return best;
}

Overlap deepest_overlap(const Scene& scene) {
  Overlap o;
  const size_t n = scene.blocks.size();
  std::vector<Vec3> lo(n), hi(n);
  for (size_t i = 0; i < n; ++i) bbox(scene.blocks[i].shape, lo[i], hi[i]);
  auto test = [&](const Polyhedron& moving, const Polyhedron& other, const std::string& what) {
    for (const Vec3& v : moving.vertices) {
      if (winding_number(other, v) < 0.5) continue;
      const double d = distance_to_boundary(other, v);
      if (d > o.depth) {
        o.depth = d;
        o.what = what;
      }
    }
  };
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if ((lo[i].array() > hi[j].array()).any() || (lo[j].array() > hi[i].array()).any()) continue;
      const std::string what = "blocks " + scene.blocks[i].name + " and " + scene.blocks[j].name;
      test(scene.blocks[i].shape, scene.blocks[j].shape, what);
      test(scene.blocks[j].shape, scene.blocks[i].shape, what);
    }
  if (scene.terrain) {
    const Polyhedron ts = scene.terrain->shape.vertices.empty() ? build_terrain_shape(*scene.terrain)
                                                                 : scene.terrain->shape;
    for (size_t i = 0; i < n; ++i) test(scene.blocks[i].shape, ts, "block " + scene.blocks[i].name + " and the terrain");
  }
  return o;
}

void validate_scene_for_run(const Scene& scene, const RunControl& rc, const std::string& name) {
  auto fail = [&](const std::string& what) { throw InputError(name + ": " + what); };
  if (scene.blocks.empty()) fail("no landslide blocks to simulate");
  for (const Material& m : scene.materials) {
    const std::string el = "material " + m.name + ": ";
    if (!(m.density > 0)) fail(el + "density must be > 0 kg/m^3 (got " + num(m.density) + ")");
    if (!(m.youngs_modulus > 0)) fail(el + "Young's modulus must be > 0 Pa (got " + num(m.youngs_modulus) + ")");
    if (!(m.poisson_ratio > -1 && m.poisson_ratio < 0.5))
      fail(el + "Poisson's ratio must be in (-1, 0.5) (got " + num(m.poisson_ratio) + ")");
  }
  const ContactProperties& c = scene.contact;
  if (!(c.friction_angle_deg >= 0 && c.friction_angle_deg < 90))
    fail("contact: friction angle must be in [0, 90) degrees (got " + num(c.friction_angle_deg) + ")");
  if (!(c.cohesion >= 0)) fail("contact: cohesion must be >= 0 Pa (got " + num(c.cohesion) + ")");
  if (!(rc.penalty > 0) && !(c.normal_stiffness > 0))
    fail("contact: normal stiffness must be > 0 N/m (got " + num(c.normal_stiffness) + "); or set 'penalty' in the run control");
  if (!(c.shear_stiffness >= 0)) fail("contact: shear stiffness must be >= 0 N/m (got " + num(c.shear_stiffness) + ")");
  for (const Block& b : scene.blocks) {
    const std::string el = "block " + b.name + ": ";
    if (b.material < 0 || b.material >= static_cast<int>(scene.materials.size()))
      fail(el + "material index " + std::to_string(b.material) + " does not exist");
    if (const auto defect = find_defect(b.shape)) fail(el + *defect);
  }
  auto check_points = [&](const char* kind, int block) {
    if (block < 0 || block >= static_cast<int>(scene.blocks.size()))
      fail(std::string(kind) + " on block index " + std::to_string(block) + ", which does not exist");
  };
  for (const auto& p : scene.fixed_points) check_points("fixed point", p.block);
  for (const auto& p : scene.load_points) check_points("load point", p.block);
  for (const auto& p : scene.measured_points) check_points("measured point", p.block);
  // Overlap at the start: deeper than 1 % of the contact tolerance (touching blocks are fine).
  const double ctl = rc.contact_tolerance > 0 ? rc.contact_tolerance
                                              : default_contact_tolerance(scene, rc.max_displacement_ratio);
  const Overlap o = deepest_overlap(scene);
  if (o.depth > 0.01 * ctl)
    fail(o.what + " overlap by " + num(o.depth) + " m at the start (allowed " + num(0.01 * ctl) +
         " m); move them apart");
}

}  // namespace dda
