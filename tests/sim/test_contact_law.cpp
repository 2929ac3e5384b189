// [contact-law] The Mohr-Coulomb return mapping of one closed contact (sim/contact_law.h), on its own.
#include <catch2/catch.hpp>

#include <cmath>

#include "sim/contact_law.h"

using namespace dda;

namespace {
FrictionLaw law_30deg() {
  FrictionLaw law;
  law.shear_stiffness = 1e9;
  law.tan_phi = std::tan(30 * 3.14159265358979323846 / 180);
  law.tolerance = 1e-3;
  return law;
}
}  // namespace

TEST_CASE("return mapping: inside the cone the contact sticks and its spring carries the whole demand",
          "[contact-law]") {
  const FrictionLaw law = law_30deg();
  ContactTrial used;
  used.state = ContactState::Locked;
  const Vec3 s(2e-6, -1e-6, 0);  // k_s |s| = 2236 N < mu N = 5774 N
  const LawOutcome o = return_map(used, 1e4, s, 0, law);
  CHECK(o.next.state == ContactState::Locked);
  CHECK((o.shear_force - 1e9 * s).norm() < 1e-9);
  CHECK(o.elastic_shear == s);
  CHECK(o.consistent);  // the solve assembled the same spring
}

TEST_CASE("return mapping: outside the cone it slides along the trial direction with mu N, its spring left on the cone",
          "[contact-law]") {
  const FrictionLaw law = law_30deg();
  ContactTrial used;
  used.state = ContactState::Locked;
  const Vec3 s(3e-5, 4e-5, 0);  // k_s |s| = 5e4 N > mu N = 5774 N
  const double N = 1e4, F = law.tan_phi * N;
  const LawOutcome o = return_map(used, N, s, 0, law);
  CHECK(o.next.state == ContactState::Sliding);
  CHECK(o.next.friction_force == Approx(F));
  CHECK((o.next.slide_dir - s.normalized()).norm() < 1e-15);
  CHECK(o.shear_force.norm() == Approx(F));
  CHECK(o.elastic_shear.norm() * law.shear_stiffness == Approx(F));  // on the cone
  CHECK(o.next.sideways_stiffness == Approx(F / s.norm()));          // d(F s/|s|)/ds across s
  CHECK_FALSE(o.consistent);  // the solve assembled a locked spring of 5e4 N
  // Assembling that sliding state and solving to the same elongation is consistent.
  const LawOutcome again = return_map(o.next, N, s, 0, law);
  CHECK(again.consistent);
  // A sideways change of the elongation is resisted by the tangent, exact to first order: the
  // error of the linearised force is second order (halving the change quarters it).
  auto error = [&](double h) {
    const Vec3 ds = h * Vec3(-4, 3, 0);  // perpendicular to s
    return (assembled_shear_force(o.next, s + ds, law) - F * (s + ds).normalized()).norm();
  };
  const double e1 = error(1e-7), e2 = error(0.5e-7);
  CHECK(e1 / e2 == Approx(4).epsilon(0.01));
  CHECK(e1 < 1e-4 * F);
}

TEST_CASE("return mapping: a sliding contact whose slip reverses locks with the force it carried (no jump, no energy)",
          "[contact-law]") {
  const FrictionLaw law = law_30deg();
  const double N = 1e4, F = law.tan_phi * N;
  ContactHistory h;
  h.state = ContactState::Sliding;
  h.normal_force = N;
  h.shear = Vec3(F / law.shear_stiffness, 0, 0);  // on the cone, sliding along +x
  const ContactTrial start = start_trial(h, law);
  CHECK(start.state == ContactState::Sliding);
  CHECK(start.friction_force == Approx(F));
  CHECK(start.sideways_stiffness == Approx(law.shear_stiffness));  // at s = s0 the tangent is k_s
  // The slip reverses by 1e-7 m: the elongation shrinks, inside the cone: locked, force just below F.
  const Vec3 s = h.shear + Vec3(-1e-7, 0, 0);
  const LawOutcome o = return_map(start, N, s, 0, law);
  CHECK(o.next.state == ContactState::Locked);
  CHECK(o.shear_force.x() == Approx(F - 100).epsilon(1e-12));  // k_s 1e-7 = 100 N less
}

TEST_CASE("return mapping: cohesion holds until the contact fails once, then the strength is mu N only",
          "[contact-law]") {
  FrictionLaw law = law_30deg();
  law.cohesion = 1e5;  // Pa, on 0.1 m2: 1e4 N
  ContactTrial used;
  used.state = ContactState::Locked;
  const double N = 1e4;  // mu N = 5774 N, cone with cohesion 15774 N
  const Vec3 held(1.2e-5, 0, 0);  // 1.2e4 N
  CHECK(return_map(used, N, held, 0.1, law).next.state == ContactState::Locked);
  const Vec3 failed(2e-5, 0, 0);  // 2e4 N
  const LawOutcome o = return_map(used, N, failed, 0.1, law);
  CHECK(o.next.state == ContactState::Sliding);
  CHECK(o.next.cohesion_lost);
  CHECK(o.shear_force.norm() == Approx(law.tan_phi * N));
  // Failed once, the same 1.2e4 N demand now slides.
  CHECK(return_map(o.next, N, held, 0.1, law).next.state == ContactState::Sliding);
}

TEST_CASE("return mapping: a contact in the stick phase of the settle never slides", "[contact-law]") {
  FrictionLaw law = law_30deg();
  law.stick = true;
  ContactTrial used;
  used.state = ContactState::Locked;
  const LawOutcome o = return_map(used, 0, Vec3(1, 0, 0), 0, law);
  CHECK(o.next.state == ContactState::Locked);
  CHECK(o.consistent);
}
