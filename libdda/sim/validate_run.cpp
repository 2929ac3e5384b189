#include "sim/validate_run.h"

#include <algorithm>
#include <cmath>
#include <sstream>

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
  // Overlap at the start: deeper than 1 % of the pair's contact tolerance (touching is fine).
  const std::vector<double> ctl = block_tolerances(scene, rc);
  const Overlap o = deepest_overlap(scene);
  if (o.block_i >= 0) {
    double pair = ctl[static_cast<size_t>(o.block_i)];
    if (o.block_j >= 0) pair = std::min(pair, ctl[static_cast<size_t>(o.block_j)]);
    if (o.depth > 0.01 * pair)
      fail(o.what + " overlap by " + num(o.depth) + " m at the start (allowed " + num(0.01 * pair) +
           " m); move them apart");
  }
}

}  // namespace dda
