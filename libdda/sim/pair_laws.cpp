// Contact properties per pair of materials for a run (sim/pair_laws.h).
#include "sim/pair_laws.h"

#include <cmath>

#include "sim/contact_damping.h"

namespace dda {

PairLaw resolve_law(const ContactProperties& c, const RunControl& rc) {
  PairLaw p;
  p.penalty = rc.penalty > 0 ? rc.penalty : c.normal_stiffness;
  if (rc.shear_stiffness_ratio > 0)
    p.shear_stiffness = rc.shear_stiffness_ratio * p.penalty;
  else if (c.shear_stiffness > 0 && !(rc.penalty > 0))
    p.shear_stiffness = c.shear_stiffness;
  else if (c.shear_stiffness > 0)  // keep the scene's ratio under a penalty override
    p.shear_stiffness = c.shear_stiffness / c.normal_stiffness * p.penalty;
  else
    p.shear_stiffness = p.penalty;
  const double kPi = 3.14159265358979323846;
  p.tan_phi = std::tan(c.friction_angle_deg * kPi / 180.0);
  p.cohesion = c.cohesion;
  p.damping_ratio = restitution_damping_ratio(c.restitution);
  return p;
}

void resolve_pair_laws(const Scene& scene, const RunControl& rc, StepParams& p) {
  if (scene.contact_pairs.empty() && rc.contact_overrides.empty() && scene.contact.restitution >= 1) return;
  const int nm = static_cast<int>(scene.materials.size());
  auto material = [&](const std::string& name) {
    for (int m = 0; m < nm; ++m)
      if (scene.materials[static_cast<size_t>(m)].name == name) return m;
    return -1;
  };
  p.materials = nm;
  p.pair_law.assign(static_cast<size_t>(nm * nm), 0);
  for (int a = 0; a < nm; ++a)
    for (int b = a; b < nm; ++b) {
      ContactProperties c = scene.contact;
      for (const ContactPair& cp : scene.contact_pairs)
        if ((cp.material_a == a && cp.material_b == b) || (cp.material_a == b && cp.material_b == a)) c = cp.properties;
      PairLaw law = resolve_law(c, rc);
      for (const ContactOverride& o : rc.contact_overrides) {
        const int oa = material(o.material_a), ob = material(o.material_b);
        if (!((oa == a && ob == b) || (oa == b && ob == a))) continue;
        // The run control's values for the pair are final (above penalty / shear_stiffness_ratio);
        // a new normal stiffness keeps the pair's k_s / p unless k_s is given too.
        const double kPi = 3.14159265358979323846;
        if (o.friction_angle_deg) law.tan_phi = std::tan(*o.friction_angle_deg * kPi / 180.0);
        if (o.cohesion) law.cohesion = *o.cohesion;
        if (o.normal_stiffness) {
          law.shear_stiffness *= *o.normal_stiffness / law.penalty;
          law.penalty = *o.normal_stiffness;
        }
        if (o.shear_stiffness) law.shear_stiffness = *o.shear_stiffness > 0 ? *o.shear_stiffness : law.penalty;
        if (o.restitution) law.damping_ratio = restitution_damping_ratio(*o.restitution);
      }
      p.pair_law[static_cast<size_t>(a * nm + b)] = p.pair_law[static_cast<size_t>(b * nm + a)] =
          static_cast<int>(p.laws.size());
      p.laws.push_back(law);
    }
  for (const Block& b : scene.blocks) p.body_material.push_back(b.material);
  for (const Block& b : scene.obstacles) p.body_material.push_back(b.material);
  p.terrain_material = scene.terrain ? scene.terrain->material : 0;
}

}  // namespace dda
