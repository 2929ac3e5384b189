#pragma once
// The tolerances of the narrow phase, all derived from the contact tolerance CTL
// (contact-detection.md section 2).

namespace dda {

struct NarrowTolerances {
  double ctl = 0;
  double eps_pos = 0, eps_d = 0;
  double eps_ang = 1e-6, eps_adm = 1e-3;
  /// V-F admissibility (4.1 step 6) and the P-P planes of V-E / V-V: an edge of the vertex's
  /// block may point into the plane by up to this sine (5 degrees; docs/departures.md).
  double eps_star = 0.08715574274765817;
  /// Penetrations deeper than this (5 % of CTL; contacts under load sit ~1e-3 CTL deep) are
  /// judged by contact/depth_judgement.h.
  double deep() const { return 0.05 * ctl; }
  /// Early-outs that never change the result (features outside the overlap of the two blocks'
  /// CTL-enlarged boxes are not looked at). Off only to test that they are exact.
  bool prune = true;

  static NarrowTolerances from_ctl(double ctl) {
    NarrowTolerances t;
    t.ctl = ctl;
    t.eps_pos = 1e-3 * ctl;
    t.eps_d = 1e-6 * ctl;
    return t;
  }
};

}  // namespace dda
