#pragma once
// The Mohr-Coulomb law of one closed contact as a return mapping (docs/departures.md, "Friction"),
// and the per-try state of a contact in the open-close loop.
//
// Formulation 4.5 applies friction as a fixed load mu N_prev along the previous iteration's slip
// direction, and the loop stops when no *state* changes: the direction and the size of the
// friction lag one iteration, which makes a block creep where friction should hold and stop short
// when it slides to rest (shared design/accuracy-root-causes.md, causes 1 and 3). Here instead:
// - the shear spring is never released: while sliding its elastic elongation sits on the cone,
//   |k_s s| = mu N, so a contact that stops slipping locks with the force it carried;
// - after each solve the trial shear force k_s (s0 + slip) is compared with the cone mu N + c A
//   built from this solve's N; inside it the contact is locked, outside it slides along the
//   trial direction with force mu N (the same test in both states);
// - a sliding contact is assembled with its consistent tangent: the load mu N t plus a sideways
//   stiffness (mu N / |s_trial|) (P_t - t t^T), which makes the friction direction implicit;
// - the loop iterates until every closed contact's force in the solve agrees with the law's force
//   at that solution (not only until no state changes).
#include "contact/contact.h"

namespace dda {

/// The state of one contact during one try at a step (rebuilt from its history at every try).
struct ContactTrial {
  ContactState state = ContactState::Open;
  double stiffness = 0;            // normal spring of this try (N/m); 0 = the run's penalty p
  double normal_force = 0;         // N of the last iterate (compression positive, N)
  Vec3 slide_dir = Vec3::Zero();   // sliding: unit direction of the trial shear elongation
  double friction_force = 0;       // sliding: |force| = mu N of the last iterate (N)
  double sideways_stiffness = 0;   // sliding: the consistent tangent across slide_dir (N/m)
  bool cohesion_lost = false;      // slid before, or failed in this try: strength mu N only
  /// Normal dashpot (sim/step.h choose_contact_damping): c = damper sqrt(k) (N s/m); 0 = none.
  double damper = 0;
  double normal_velocity = 0;      // n . (v_i - v_j) at the contact at the start of the step (m/s)
};

/// The joint properties the law needs (resolved per run, sim/step.h StepParams).
struct FrictionLaw {
  double shear_stiffness = 1e9;  // k_s, N/m
  double tan_phi = 0;
  double cohesion = 0;           // Pa, times the contact's tributary area; lost once slid
  /// A solve is consistent when, at every closed contact, the force it assembled and the law's
  /// force at its solution differ by at most this fraction of the cone (mu N + c A).
  double tolerance = 1e-3;
  double force_floor = 0;        // N: an absolute floor of that comparison (cones near zero)
  bool stick = false;            // every closed contact sticks (no cone): the settle's first phase
};

/// The try's starting state of a contact from the history it ended the last step with.
ContactTrial start_trial(const ContactHistory& h, const FrictionLaw& law);

/// The law's answer for a closed contact after a solve.
struct LawOutcome {
  ContactTrial next;              // the state to assemble next (state, N, direction, tangent)
  Vec3 shear_force = Vec3::Zero();  // the law's tangential force on i's side (N), k_s s_new
  Vec3 elastic_shear = Vec3::Zero();  // s_new: the shear spring's elongation after the return
  bool consistent = true;         // the solve's force agreed with the law's (within tolerance)
};

/// Return mapping. `used` is what the solve assembled; `normal_force` is N = -k d of the solve;
/// `trial_shear` = P_t (s0 + T_i D_i - T_j D_j), the shear elongation if the contact stuck;
/// `area` is the tributary area for cohesion.
LawOutcome return_map(const ContactTrial& used, double normal_force,
                      const Vec3& trial_shear, double area, const FrictionLaw& law);

/// The tangential force (on i's side, N) the assembled state `used` exerts when the shear
/// elongation is `trial_shear` (locked: the spring; sliding: the linearised cone).
Vec3 assembled_shear_force(const ContactTrial& used, const Vec3& trial_shear, const FrictionLaw& law);

}  // namespace dda
