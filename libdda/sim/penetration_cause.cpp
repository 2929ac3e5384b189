// The cause of a step forced by the penetration limit (sim/penetration_cause.h).
#include "sim/penetration_cause.h"

#include <iomanip>
#include <sstream>

namespace dda {
namespace {

std::string fmt(double v) {
  std::ostringstream o;
  o << std::setprecision(3) << v;
  return o.str();
}

}  // namespace

std::string deep_contact_cause(const Scene& scene, const std::vector<ContactRecord>& contacts,
                               const std::vector<ContactTrial>& trials, const StepParams& p) {
  size_t worst = contacts.size();
  double excess = 1;
  for (size_t k = 0; k < contacts.size(); ++k) {
    if (trials[k].state == ContactState::Open) continue;
    const double depth = trials[k].normal_force / normal_stiffness(trials[k], law_of(contacts[k], p));
    const double limit = penetration_limit(contacts[k], p);
    if (limit > 0 && depth / limit >= excess) {
      excess = depth / limit;
      worst = k;
    }
  }
  if (worst == contacts.size()) return "";
  const ContactRecord& c = contacts[worst];
  const ContactTrial& t = trials[worst];
  const size_t n = scene.blocks.size();
  auto material = [&](int m) { return scene.materials[static_cast<size_t>(m)].name; };
  const Block& bi = scene.blocks[static_cast<size_t>(c.geom.block_i)];
  std::string other, mat_j;
  if (c.geom.block_j < 0) {
    other = "the terrain";
    mat_j = scene.terrain ? material(scene.terrain->material) : material(0);
  } else {
    const Block& bj = static_cast<size_t>(c.geom.block_j) < n ? scene.blocks[static_cast<size_t>(c.geom.block_j)]
                                                              : scene.obstacles[static_cast<size_t>(c.geom.block_j) - n];
    other = (static_cast<size_t>(c.geom.block_j) < n ? "block " : "obstacle ") + bj.name;
    mat_j = material(bj.material);
  }
  const double k = normal_stiffness(t, law_of(c, p)), N = t.normal_force, limit = penetration_limit(c, p);
  return "the contact of block " + bi.name + " with " + other + " (" + material(bi.material) + "-" + mat_j +
         ") carries N = " + fmt(N) + " N on a normal spring of " + fmt(k) + " N/m, which holds it only " + fmt(N / k) +
         " m deep against the penetration limit of " + fmt(limit) +
         " m (max_penetration_ratio x CTL); a smaller time step does not change N / k: give that pair a stiffer "
         "spring, at least N / (limit / 2) = " + fmt(2 * N / limit) + " N/m (run control 'contact " +
         material(bi.material) + " " + mat_j + " normal_stiffness " + fmt(2 * N / limit) + "')";
}

}  // namespace dda
