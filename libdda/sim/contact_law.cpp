// The Mohr-Coulomb return mapping of one closed contact (sim/contact_law.h).
#include "sim/contact_law.h"

#include <algorithm>

namespace dda {

ContactTrial start_trial(const ContactHistory& h, const FrictionLaw& law) {
  ContactTrial t;
  t.state = h.state;
  t.stiffness = h.stiffness;
  t.normal_force = h.normal_force;
  t.cohesion_lost = h.has_slid;
  if (h.state == ContactState::Sliding) {
    // The last step ended on the cone with elongation s0: the trial starts there, so the
    // tangent across the slip is k_s (|s0| = mu N / k_s) and the load is mu N along s0.
    t.friction_force = law.tan_phi * std::max(0.0, h.normal_force);
    const double s = h.shear.norm();
    t.slide_dir = s > 0 ? Vec3(h.shear / s) : Vec3(Vec3::Zero());
    t.sideways_stiffness = s > 0 ? std::min(law.shear_stiffness, t.friction_force / s) : law.shear_stiffness;
  }
  return t;
}

Vec3 assembled_shear_force(const ContactTrial& used, const Vec3& s, const FrictionLaw& law) {
  if (used.state == ContactState::Sliding)
    return used.friction_force * used.slide_dir + used.sideways_stiffness * (s - used.slide_dir * used.slide_dir.dot(s));
  return law.shear_stiffness * s;
}

LawOutcome return_map(const ContactTrial& used, double normal_force,
                      const Vec3& trial_shear, double area, const FrictionLaw& law) {
  LawOutcome out;
  out.next = used;
  out.next.normal_force = normal_force;
  const double N = std::max(0.0, normal_force);
  const double cone = law.tan_phi * N + (used.cohesion_lost ? 0.0 : law.cohesion * area);
  const double demand = law.shear_stiffness * trial_shear.norm();
  if (law.stick || demand <= cone) {  // inside the cone: it sticks, the spring carries the whole demand
    out.next.state = ContactState::Locked;
    out.next.friction_force = 0;
    out.next.sideways_stiffness = 0;
    out.next.slide_dir.setZero();
    out.elastic_shear = trial_shear;
    out.shear_force = law.shear_stiffness * trial_shear;
  } else {  // outside: it slides along the trial direction with mu N; cohesion is gone
    const double s = trial_shear.norm();
    const double F = law.tan_phi * N;
    out.next.state = ContactState::Sliding;
    out.next.cohesion_lost = true;
    out.next.slide_dir = trial_shear / s;
    out.next.friction_force = F;
    out.next.sideways_stiffness = F / s;  // <= k_s, since k_s s > cone >= F
    out.shear_force = F * out.next.slide_dir;
    out.elastic_shear = out.shear_force / law.shear_stiffness;
  }
  const Vec3 assembled = assembled_shear_force(used, trial_shear, law);
  out.consistent = (assembled - out.shear_force).norm() <= law.tolerance * std::max(cone, law.force_floor);
  return out;
}

}  // namespace dda
