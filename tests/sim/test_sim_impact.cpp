// [sim] fast impacts: the penalty spring's stopping distance, the impact stiffness that bounds it,
// and the energy the time integration takes out of stiff springs.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "sim/simulation.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {

// A 1 m cube (Table 1: 2000 kg, p = 1e9 N/m, phi 0) dropped flat from `height` onto level terrain
// under gravity g: it lands on its four base corners at v = sqrt(2 g height). E = 1e12 Pa makes the
// block nearly rigid (its own stiffness E L = 1e12 N/m is in series with the contact springs), so
// the closed forms for a rigid mass on springs apply.
struct Drop {
  double max_penetration = 0;  // deepest closed contact over the run (m)
  double limit = 0;            // the run's max_penetration (m): a deeper step is redone
  double impact_target = 0;    // the run's impact_penetration (m)
  int forced = 0;
  double energy_error = 0;     // largest |E_total(t) - E_total(0)| (J)
  double impact_energy = 0;    // kinetic energy at touch-down (J)
};

Drop drop_cube(double dt, bool impact_stiffness, double g = 100, double height = 8) {
  Scene s = table1_scene(0);
  s.materials[0].youngs_modulus = 1e12;
  s.terrain = make_terrain(8, 8, 0.5, -2, -2, [](double, double) { return 0.0; });
  s.blocks.push_back({"cube", 0, box(Vec3(-0.5, -0.5, height), Vec3(0.5, 0.5, height + 1))});
  RunControl rc;
  rc.time_step = dt;
  rc.end_time = std::sqrt(2 * height / g) + 0.05;  // the fall, the impact and the rebound
  rc.gravity = Vec3(0, 0, -g);
  rc.impact_stiffness = impact_stiffness;
  Simulation sim(s, rc);
  Drop d;
  d.limit = sim.params().max_penetration_ratio * sim.contact_tolerance();
  d.impact_target = impact_stiffness ? 0.5 * d.limit : 0.0;
  d.impact_energy = 2000 * g * height;
  const double e0 = sim.energies().total();
  while (!sim.finished()) {
    const StepReport r = sim.step();
    d.forced += r.forced;
    d.max_penetration = std::max(d.max_penetration, r.max_penetration);
    d.energy_error = std::max(d.energy_error, std::fabs(sim.energies().total() - e0));
  }
  return d;
}

}  // namespace

TEST_CASE("a fast impact sinks v sqrt(m/k) into the paper's single penalty, whatever dt", "[sim]") {
  // Physical fact: a mass m arriving at speed v on a linear spring k stops after v sqrt(m / k).
  // Here 2000 kg at 40 m/s on four corner springs of 1e9 N/m: 40 sqrt(2000 / 4e9) = 2.83 cm, above
  // the 1.5 cm (0.3 CTL) at which a step is redone, and cutting dt cannot make it shallower.
  const double expected = 40 * std::sqrt(2000 / 4e9);
  for (double dt : {2e-4, 1e-4}) {
    const Drop d = drop_cube(dt, false);
    std::printf("impact, single k, dt=%g: deepest %.4f m (v sqrt(m/k) = %.4f m, limit %.4f m), forced %d\n", dt,
                d.max_penetration, expected, d.limit, d.forced);
    CHECK(d.max_penetration == Approx(expected).epsilon(0.1));
    CHECK(d.max_penetration > d.limit);
    CHECK(d.forced > 0);
  }
}

TEST_CASE("impact stiffness stops a fast impact within the target depth and the energy balance closes",
          "[sim]") {
  // Physical facts: (1) with k = m v^2 / target^2 per corner, four corners stop a rigid cube within
  // target / 2 (the block's own compliance takes a little of it), at any dt, so no step is redone
  // and none is forced. (2) DDA's step evaluates spring
  // forces at the end of the step and loses exactly 1/2 k (increment)^2 per spring per step; with
  // that loss counted (Energies::integration) the total energy stays constant up to round-off
  // (pure translation: no rotation error, no friction).
  for (double dt : {2e-4, 1e-4, 5e-5}) {
    const Drop d = drop_cube(dt, true);
    std::printf("impact, impact stiffness, dt=%g: deepest %.4f m (target %.4f m), forced %d, "
                "energy error %.2e of the impact energy\n",
                dt, d.max_penetration, d.impact_target, d.forced, d.energy_error / d.impact_energy);
    CHECK(d.impact_target > 0);
    CHECK(d.max_penetration < 0.55 * d.impact_target);
    CHECK(d.max_penetration > 0.25 * d.impact_target);  // it is the spring that stops the cube
    CHECK(d.forced == 0);
    CHECK(d.energy_error < 1e-5 * d.impact_energy);
  }
}

TEST_CASE("slow contacts keep the paper's penalty: a gentle landing is the same with and without "
          "impact stiffness", "[sim]") {
  // Physical fact: below v = target sqrt(p / m) (7.5 mm, 2000 kg, 1e9 N/m: 5.3 m/s; here 3.1 m/s) the single
  // penalty already stops the block within the target, so nothing changes.
  const Drop a = drop_cube(2e-4, true, 9.81, 0.5), b = drop_cube(2e-4, false, 9.81, 0.5);
  CHECK(a.max_penetration == b.max_penetration);
  CHECK(a.max_penetration < a.impact_target);
}
