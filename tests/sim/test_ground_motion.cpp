// [sim][ground_motion] Ground motion on the OBT (docs/ground-motion.md): the inertial load
// -m a_g on every block in the terrain's frame, checked against Newmark's rigid sliding block and
// Coulomb friction on flat ground, at the default settings (obj2blk's material and penalty, every
// run control key at its default) and at several time steps.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <sstream>
#include <vector>

#include "io/ground_motion_reader.h"
#include "sim/simulation.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {

constexpr double kG = 9.81;

// obj2blk's defaults (docs/obj2blk.md): 2500 kg/m^3, E 5 GPa, nu 0.3, penalty 2e10 N/m, k_s = p.
Scene default_scene(double friction_deg) {
  Scene s = table1_scene(friction_deg);
  s.materials[0] = {"rock", 2500, 5e9, 0.3};
  s.contact.normal_stiffness = 2e10;
  return s;
}

// A plane of `slope_deg` falling towards +x as an OBT of 0.5 m cells, 6 m x 6 m, and a 1 m cube
// standing on it at (x0, 2.5) with its base on the plane.
struct Slope {
  Scene scene;
  Vec3 down = Vec3::UnitX(), normal = Vec3::UnitZ();
};

Slope make_slope(double slope_deg, double friction_deg, double x0) {
  Slope s;
  const double th = slope_deg * kPi / 180;
  s.down = Vec3(std::cos(th), 0, -std::sin(th));
  s.normal = Vec3(std::sin(th), 0, std::cos(th));
  s.scene = default_scene(friction_deg);
  s.scene.terrain = make_terrain(12, 12, 0.5, 0, 0, [&](double x, double) { return -std::tan(th) * x; });
  const Vec3 p0(x0, 2.5, -std::tan(th) * x0), across = s.normal.cross(s.down);
  Polyhedron p;
  for (int k = 0; k < 8; ++k)
    p.vertices.push_back(p0 + (k & 1 ? 1.0 : 0.0) * s.down + (k & 2 ? 1.0 : 0.0) * across +
                         (k & 4 ? 1.0 : 0.0) * s.normal);
  p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  s.scene.blocks.push_back({"cube", 0, p});
  return s;
}

// A one-component record "t a" (m/s^2) of a(t) sampled every `h` over [0, duration], along `dir`;
// a rectangular pulse is given by its own sample list.
GroundMotionRecord record_of(const std::vector<std::pair<double, double>>& samples, const Vec3& dir) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,a\n";
  for (const auto& [t, a] : samples) csv << t << "," << a << "\n";
  GroundMotionRequest q;
  q.has_direction = true;
  q.direction = dir;
  GroundMotionRecord r = parse_ground_motion(csv.str(), "record.csv", q);
  r.file = "record.csv";
  return r;
}

std::vector<std::pair<double, double>> sampled(const std::function<double(double)>& a, double duration, double h) {
  std::vector<std::pair<double, double>> s;
  const int n = static_cast<int>(std::lround(duration / h));
  for (int k = 0; k <= n; ++k) s.emplace_back(k * h, a(k * h));
  s.emplace_back(duration + h, 0.0);
  return s;
}

// The run: the block's centroid displacement relative to the terrain after every step.
struct Track {
  std::vector<double> t;
  std::vector<Vec3> rel;  // centroid displacement relative to the terrain
  std::vector<Vec3> abs;  // the same plus the ground's displacement
  double ground_input = 0, energy_drift = 0, friction = 0;
};

// A cube on flat ground (phi 30) under two cycles of factor g tan(phi) sin(2 pi t / 0.5 s) along x,
// sampled at 1 kHz.
struct FlatShaking {
  Slope slope = make_slope(0, 30, 2.5);
  double mu_g = kG * std::tan(30 * kPi / 180);
  std::function<double(double)> ag;
  GroundMotionRecord record;
  explicit FlatShaking(double factor) {
    const double amplitude = factor * mu_g;
    ag = [amplitude](double t) { return t < 1.0 ? amplitude * std::sin(2 * kPi * t / 0.5) : 0.0; };
    record = record_of(sampled(ag, 1.0, 1e-3), Vec3::UnitX());
  }
};

// Newmark's slope of the tests: 20 deg, phi 30, yield acceleration a_y = g cos b (tan phi - tan b).
constexpr double kSlopeDeg = 20, kPhiDeg = 30;
double yield_acceleration() {
  const double b = kSlopeDeg * kPi / 180, phi = kPhiDeg * kPi / 180;
  return kG * std::cos(b) * (std::tan(phi) - std::tan(b));
}

Track run(const Scene& scene, const GroundMotionRecord& rec, double dt, double end) {
  RunControl rc;
  rc.time_step = dt;
  rc.end_time = end;
  rc.ground_motion.push_back(rec);
  Simulation sim(scene, rc);
  const Vec3 c0 = sim.blocks()[0].mass.centroid;
  const double e0 = sim.energies().total();
  Track tr;
  while (!sim.finished()) {
    sim.step();
    const Vec3 d = sim.blocks()[0].mass.centroid - c0;
    tr.t.push_back(sim.time());
    tr.rel.push_back(d);
    tr.abs.push_back(d + ground_state(rc.ground_motion, sim.time()).displacement);
  }
  const Energies e = sim.energies();
  tr.ground_input = e.ground_input;
  tr.energy_drift = e.total() - e0;
  tr.friction = e.friction;
  return tr;
}

// Newmark's rigid block sliding one way (down the slope): the relative velocity w grows at
// A(t) - a_y while it is positive or A(t) exceeds a_y, and stops at 0. Fine explicit midpoint steps.
double newmark_reference(const std::function<double(double)>& A, double ay, double end) {
  const double h = 1e-6;
  double u = 0, w = 0;
  for (double t = 0; t < end; t += h) {
    const double a = A(t + 0.5 * h);
    if (w > 0 || a > ay) {
      const double w1 = std::max(0.0, w + (a - ay) * h);
      u += 0.5 * (w + w1) * h;
      w = w1;
    }
  }
  return u;
}

// A block on flat ground, two-way Coulomb sliding under the inertial acceleration -a_g(t): the
// relative displacement over time (step h).
std::vector<double> coulomb_reference(const std::function<double(double)>& ag, double mu_g, double end, double h) {
  std::vector<double> u{0.0};
  double x = 0, w = 0;
  for (double t = 0; t < end - 0.5 * h; t += h) {
    const double a = -ag(t + 0.5 * h);
    double w1;
    if (w == 0) {
      w1 = std::fabs(a) > mu_g ? (a - std::copysign(mu_g, a)) * h : 0.0;
    } else {
      w1 = w + (a - std::copysign(mu_g, w)) * h;
      if (w1 * w < 0) w1 = 0;  // friction stops it; it sticks unless |a| > mu g
    }
    x += 0.5 * (w + w1) * h;
    w = w1;
    u.push_back(x);
  }
  return u;
}

}  // namespace

TEST_CASE("ground motion records: a piecewise-linear record integrates exactly (a pulse A over T: v = A T, u = A T^2 / 2)",
          "[sim][ground_motion]") {
  // Physical fact: v = integral of a, u = integral of v; a rectangular pulse is two jumps.
  const double A = 3, T = 0.4;
  const GroundMotionRecord r = record_of({{0, 0}, {0, A}, {T, A}, {T, 0}, {1, 0}}, Vec3(0, 2, 0));
  const std::vector<GroundMotionRecord> rs{r};
  CHECK(r.direction.isApprox(Vec3::UnitY()));  // the direction is normalised
  const GroundState mid = ground_state(rs, 0.1), end = ground_state(rs, 2.0);
  CHECK(mid.acceleration.y() == Approx(A));
  CHECK(mid.velocity.y() == Approx(A * 0.1));
  CHECK(mid.displacement.y() == Approx(0.5 * A * 0.01));
  CHECK(end.acceleration.norm() == 0);
  CHECK(end.velocity.y() == Approx(A * T));
  CHECK(end.displacement.y() == Approx(0.5 * A * T * T + A * T * (2.0 - T)));
  // the mean over a span that holds the jump is the impulse / span
  CHECK(mean_ground_acceleration(rs, 0.3, 0.5).y() == Approx(A * 0.1 / 0.2));
  CHECK(ground_peaks(rs).acceleration == Approx(A));
}

TEST_CASE("Newmark: a block on a 20 deg slope (phi 30) under a rectangular pulse slides A T^2 (A - a_y) / (2 a_y)",
          "[sim][ground_motion]") {
  // Physical fact: Newmark's rigid sliding block. The slope-parallel ground acceleration A(t)
  // (upslope, so the inertial load pushes the block down) leaves the normal force m g cos b; the
  // block slides once A > a_y = g cos b (tan phi - tan b), at A - a_y, and then decelerates at a_y
  // to a stop. Permanent displacement of a pulse A over T: A T^2 (A - a_y) / (2 a_y).
  const Slope s = make_slope(kSlopeDeg, kPhiDeg, 1.0);
  const double ay = yield_acceleration();
  const double A = 2 * ay, T = 0.3;
  const double expected = A * T * T * (A - ay) / (2 * ay);  // 0.177 m, at rest by t = 0.6 s
  const GroundMotionRecord rec = record_of({{0, 0}, {0, A}, {T, A}, {T, 0}, {2, 0}}, -s.down);
  for (double dt : {1e-3, 5e-4, 2.5e-4}) {
    const Track tr = run(s.scene, rec, dt, 0.9);
    const double d = tr.rel.back().dot(s.down);
    INFO("dt " << dt << ": slid " << d << " m, Newmark " << expected << " m");
    CHECK(std::fabs(d - expected) < 0.02 * expected);
    CHECK(std::fabs(tr.rel.back().dot(s.normal)) < 1e-3);  // it stays on the slope
    // the run's energy closes with the ground motion's work counted (1 % of what it put in)
    CHECK(tr.ground_input > 0);
    CHECK(std::fabs(tr.energy_drift) < 0.01 * tr.ground_input);
  }
}

TEST_CASE("Newmark: a block on a 20 deg slope (phi 30) under two cycles of a sine of 2.5 a_y slides as Newmark's integration",
          "[sim][ground_motion]") {
  // Physical fact: Newmark's rigid sliding block under A(t) = A0 sin(2 pi t / 0.5 s), two cycles:
  // it slides down in each positive half-cycle while its relative velocity lasts; upslope it holds
  // (A0 < g cos b (tan phi + tan b) = 8.7 m/s^2). The reference integrates Newmark's equation.
  const Slope s = make_slope(kSlopeDeg, kPhiDeg, 1.0);
  const double ay = yield_acceleration();
  const double A0 = 2.5 * ay, Tp = 0.5;
  auto A = [&](double t) { return t < 2 * Tp ? A0 * std::sin(2 * kPi * t / Tp) : 0.0; };
  const double expected = newmark_reference(A, ay, 1.4);  // 0.117 m
  const GroundMotionRecord rec = record_of(sampled(A, 2 * Tp, 1e-3), -s.down);
  for (double dt : {1e-3, 5e-4, 2.5e-4}) {
    const Track tr = run(s.scene, rec, dt, 1.4);
    const double d = tr.rel.back().dot(s.down);
    INFO("dt " << dt << ": slid " << d << " m, Newmark " << expected << " m");
    CHECK(std::fabs(d - expected) < 0.02 * expected);
  }
}

TEST_CASE("flat ground: a block under horizontal harmonic motion below tan(phi) g sticks and moves with the ground",
          "[sim][ground_motion]") {
  // Physical fact: static friction holds a block whose inertial load m a_g stays below
  // tan(phi) m g: no slip relative to the terrain, and its absolute motion is the ground's.
  const FlatShaking f(0.6);
  const Slope& s = f.slope;
  const GroundMotionRecord& rec = f.record;
  const std::vector<GroundMotionRecord> rs{rec};
  for (double dt : {1e-3, 5e-4}) {
    const Track tr = run(s.scene, rec, dt, 1.2);
    double slip = 0;
    for (size_t k = 0; k < tr.t.size(); ++k) slip = std::max(slip, tr.rel[k].norm());
    INFO("dt " << dt << ": largest displacement relative to the terrain " << slip << " m");
    CHECK(slip < 1e-5);  // the shear springs' elastic give, m a / k_s ~ 1e-6 m
    CHECK(tr.friction < 1e-3);
    const double ug = ground_state(rs, 1.2).displacement.x();  // the ground went 0.28 m
    CHECK(ug > 0.2);
    CHECK(std::fabs(tr.abs.back().x() - ug) < 1e-5);
  }
}

TEST_CASE("flat ground: a block under horizontal harmonic motion of 3 tan(phi) g slides by Coulomb's two-way amount",
          "[sim][ground_motion]") {
  // Physical fact: above tan(phi) g the ground slides under the block; relative to the terrain
  // the block moves at -a_g(t) -/+ g tan(phi) while it slips, sticks when its relative velocity
  // reaches 0 with |a_g| below g tan(phi), and slips back. The reference integrates that law.
  const FlatShaking f(3);
  const Slope& s = f.slope;
  const GroundMotionRecord& rec = f.record;
  const double mu_g = f.mu_g;
  const std::function<double(double)>& ag = f.ag;
  const double h = 1e-5, end = 1.5;
  const std::vector<double> ref = coulomb_reference(ag, mu_g, end, h);
  double peak = 0;
  for (double u : ref) peak = std::max(peak, std::fabs(u));  // 0.30 m
  for (double dt : {1e-3, 5e-4, 2.5e-4}) {
    const Track tr = run(s.scene, rec, dt, end);
    double err = 0;
    for (size_t k = 0; k < tr.t.size(); ++k) {
      const size_t i = std::min(ref.size() - 1, static_cast<size_t>(std::lround(tr.t[k] / h)));
      err = std::max(err, std::fabs(tr.rel[k].x() - ref[i]));
    }
    INFO("dt " << dt << ": largest difference from the reference " << err << " m of a peak " << peak
               << " m; final " << tr.rel.back().x() << " vs " << ref.back());
    CHECK(err < 0.02 * peak);
    CHECK(std::fabs(tr.rel.back().x() - ref.back()) < 0.02 * peak);
    CHECK(std::fabs(tr.rel.back().y()) < 1e-4);
  }
}

TEST_CASE("a block in free flight under ground motion keeps its absolute motion: relative = -ground",
          "[sim][ground_motion]") {
  // Physical fact: nothing but the ground moves a block that touches nothing (no gravity here), so
  // in the terrain's frame it moves by exactly minus the ground's displacement (the step applies
  // the record's exact impulse), and its absolute position stays put.
  Scene sc = default_scene(30);
  sc.terrain = make_terrain(8, 8, 1, 0, 0, [](double, double) { return 0.0; });
  sc.blocks.push_back({"cube", 0, box(Vec3(3, 3, 3), Vec3(4, 4, 4))});
  auto ag = [](double t) { return t < 0.5 ? 4 * std::sin(2 * kPi * t / 0.25) : 0.0; };
  const GroundMotionRecord rec = record_of(sampled(ag, 0.5, 1e-3), Vec3(1, 1, 0));
  RunControl rc;
  rc.gravity = Vec3::Zero();
  rc.end_time = 0.6;
  rc.ground_motion.push_back(rec);
  Simulation sim(sc, rc);
  const Vec3 c0 = sim.blocks()[0].mass.centroid;
  double worst = 0, ug = 0;
  while (!sim.finished()) {
    sim.step();
    const GroundState g = ground_state(rc.ground_motion, sim.time());
    const Vec3 rel = sim.blocks()[0].mass.centroid - c0;
    worst = std::max(worst, (rel + g.displacement).norm());
    ug = std::max(ug, g.displacement.norm());
    CHECK((sim.blocks()[0].velocity.head<3>() + g.velocity).norm() < 1e-9);  // the exact impulse
  }
  INFO("absolute drift " << worst << " m, ground displacement up to " << ug << " m");
  CHECK(ug > 0.05);
  CHECK(worst < 1e-3 * ug);
}
