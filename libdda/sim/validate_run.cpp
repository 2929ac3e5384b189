#include "sim/validate_run.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geom/polyhedron.h"
#include "sim/contacts.h"
#include "sim/overlap.h"
#include "util/error.h"

namespace dda {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// The block system of a step carries each block's inertia 2 m / dt^2 beside contact springs of
// stiffness p: once p dt^2 / m passes 1e14 the inertia is lost in round-off and the matrix is
// singular in double precision (CHOLMOD: "not positive definite"). So dt <= 1e7 sqrt(m / p) on the
// lightest block; the start check warns long before, above a quarter of the contact period.
void check_time_step_for_scene(const Scene& scene, const RunControl& rc) {
  const double p = rc.penalty > 0 ? rc.penalty : scene.contact.normal_stiffness;
  double m = 0;
  const Block* light = nullptr;
  for (const Block& b : scene.blocks) {
    const double mb = scene.materials[static_cast<size_t>(b.material)].density * mass_properties(b.shape).volume;
    if (!light || mb < m) m = mb, light = &b;
  }
  if (!light || !(p > 0) || !(m > 0)) return;
  const double scale = std::sqrt(m / p), limit = 1e7 * scale;
  if (!(rc.time_step > limit)) return;  // min_time_step <= time_step
  const std::string where = rc.source.empty() ? std::string("run control") : rc.source;
  const std::string what = "time_step " + num(rc.time_step) + " s cannot run on this scene: block " + light->name + " (" +
                           num(m) + " kg) on contact springs of " + num(p) + " N/m has sqrt(m/p) = " + num(scale) +
                           " s, and above 1e7 sqrt(m/p) its inertia is lost in round-off (a singular block system); "
                           "time_step must be <= " + num(limit) + " s (for accuracy, <= " +
                           num(0.2 * 3.14159265358979323846 * scale) + " s: a tenth of the contact period)";
  const auto line = rc.key_lines.find("time_step");
  if (line != rc.key_lines.end()) throw input_error(where, line->second, what);
  throw InputError(where + ": " + what + " (the default time_step; set a smaller one)");
}

}  // namespace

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
  for (const ContactPair& cp : scene.contact_pairs) {
    const int nm = static_cast<int>(scene.materials.size());
    if (cp.material_a < 0 || cp.material_a >= nm || cp.material_b < 0 || cp.material_b >= nm)
      fail("contact pair: material index out of range");
    const ContactProperties& q = cp.properties;
    const std::string el = "contact " + scene.materials[static_cast<size_t>(cp.material_a)].name + " " +
                           scene.materials[static_cast<size_t>(cp.material_b)].name + ": ";
    if (!(q.friction_angle_deg >= 0 && q.friction_angle_deg < 90))
      fail(el + "friction angle must be in [0, 90) degrees (got " + num(q.friction_angle_deg) + ")");
    if (!(q.cohesion >= 0)) fail(el + "cohesion must be >= 0 Pa (got " + num(q.cohesion) + ")");
    if (!(rc.penalty > 0) && !(q.normal_stiffness > 0)) fail(el + "normal stiffness must be > 0 N/m (got " + num(q.normal_stiffness) + ")");
    if (!(q.shear_stiffness >= 0)) fail(el + "shear stiffness must be >= 0 N/m (got " + num(q.shear_stiffness) + ")");
  }
  for (const ContactOverride& o : rc.contact_overrides)
    for (const std::string* m : {&o.material_a, &o.material_b}) {
      if (std::any_of(scene.materials.begin(), scene.materials.end(), [&](const Material& x) { return x.name == *m; }))
        continue;
      std::string names;
      for (const Material& x : scene.materials) names += (names.empty() ? "" : ", ") + x.name;
      throw input_error(rc.source.empty() ? std::string("run control") : rc.source, o.line,
                        "contact: the scene " + name + " has no material '" + *m + "' (its materials: " + names + ")");
    }
  for (const Block& b : scene.obstacles) {
    const std::string el = "obstacle " + b.name + ": ";
    if (b.material < 0 || b.material >= static_cast<int>(scene.materials.size()))
      fail(el + "material index " + std::to_string(b.material) + " does not exist");
    if (const auto defect = find_defect(b.shape)) fail(el + *defect);
  }
  for (const Block& b : scene.blocks) {
    const std::string el = "block " + b.name + ": ";
    if (b.material < 0 || b.material >= static_cast<int>(scene.materials.size()))
      fail(el + "material index " + std::to_string(b.material) + " does not exist");
    if (const auto defect = find_defect(b.shape)) fail(el + *defect);
  }
  check_time_step_for_scene(scene, rc);
  auto check_points = [&](const char* kind, int block) {
    if (block < 0 || block >= static_cast<int>(scene.blocks.size()))
      fail(std::string(kind) + " on block index " + std::to_string(block) + ", which does not exist");
  };
  for (const auto& p : scene.fixed_points) check_points("fixed point", p.block);
  for (const auto& p : scene.load_points) check_points("load point", p.block);
  for (const auto& p : scene.measured_points) check_points("measured point", p.block);
  // Overlap at the start: deeper than 1 % of the pair's contact tolerance (touching is fine);
  // a block in an obstacle by 1 % of the block's.
  const std::vector<double> ctl = block_tolerances(scene, rc);
  const Overlap o = deepest_overlap(scene);
  if (o.block_i >= 0) {
    double pair = ctl[static_cast<size_t>(o.block_i)];
    if (o.block_j >= 0) pair = std::min(pair, ctl[static_cast<size_t>(o.block_j)]);
    const std::string what_to_do = o.block_j == Overlap::kObstacleIndex
                                       ? "move the block out of the obstacle (or the obstacle away from it)"
                                       : "move them apart";
    if (o.depth > 0.01 * pair)
      fail(o.what + " overlap by " + num(o.depth) + " m at the start (allowed " + num(0.01 * pair) + " m); " +
           what_to_do);
  }
}

}  // namespace dda
