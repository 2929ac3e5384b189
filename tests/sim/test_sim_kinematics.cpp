// [sim] kinematics without contacts: free fall and the exact rotation update.
#include <catch2/catch.hpp>

#include "sim/block_state.h"
#include "sim/simulation.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {
std::vector<double> edge_lengths(const Polyhedron& p) {
  std::vector<double> out;
  for (const auto& f : p.faces)
    for (size_t k = 0; k < f.size(); ++k)
      out.push_back((p.vertices[f[k]] - p.vertices[f[(k + 1) % f.size()]]).norm());
  return out;
}
}  // namespace

TEST_CASE("free fall for 1 s follows z = z0 - g t^2 / 2 at several dt", "[sim]") {
  // Physical fact: with constant-acceleration time integration a free body falls exactly
  // (formulation 7), so the centroid after 1 s is z0 - 9.81/2 to round-off at any dt.
  for (double dt : {1e-3, 5e-4, 2e-3}) {
    Scene s = table1_scene(10);
    // a rotated block (not aligned with the axes) so rotation-strain coupling in M is exercised
    s.blocks.push_back({"b", 0, transformed(box(Vec3(0, 0, 0), Vec3(1, 2, 0.5)),
                                            Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).matrix(),
                                            Vec3(10, -3, 50))});
    RunControl rc;
    rc.time_step = dt;
    rc.steps = static_cast<long>(std::lround(1.0 / dt));
    Simulation sim(s, rc);
    const Vec3 c0 = sim.blocks()[0].mass.centroid;
    while (!sim.finished()) sim.step();
    const Vec3 c = sim.blocks()[0].mass.centroid;
    const double drop = c0.z() - c.z();
    CAPTURE(dt, drop);
    CHECK(sim.time() == Approx(1.0).epsilon(1e-12));
    CHECK(std::fabs(drop - 9.81 / 2) / (9.81 / 2) < 1e-6);
    CHECK((c - c0).head<2>().norm() < 1e-9);
    CHECK(sim.blocks()[0].velocity(2) == Approx(-9.81).epsilon(1e-9));
    CHECK(sim.blocks()[0].mass.volume == Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("Rodrigues rotation matrix is orthonormal and matches single-axis rotations", "[sim]") {
  const Mat3 R = rotation_matrix(Vec3(0.3, -1.2, 2.0));
  CHECK((R.transpose() * R - Mat3::Identity()).norm() < 1e-14);
  CHECK(R.determinant() == Approx(1.0).epsilon(1e-14));
  const Mat3 Rz = rotation_matrix(Vec3(0, 0, 0.7));
  CHECK(Rz(0, 0) == Approx(std::cos(0.7)));
  CHECK(Rz(1, 0) == Approx(std::sin(0.7)));  // counter-clockwise about +z
  CHECK((rotation_vector(R) - Vec3(0.3, -1.2, 2.0)).norm() < 1e-12);
  CHECK(rotation_matrix(Vec3::Zero()) == Mat3::Identity());
}

TEST_CASE("a free block spun 10 turns about a skewed axis keeps volume, edge lengths and angular momentum", "[sim]") {
  // Physical fact: a rigid rotation preserves volume and lengths. The printed eq. (4) loses volume
  // about a skewed axis; the exact (Rodrigues) update must keep both within 1e-9 relative. With no
  // torque the angular momentum I w is constant; about a skew axis of a 1 x 2 x 3 box (three
  // different moments) the spin axis therefore wanders (it is not a principal axis), while I w
  // stays where it was and the kinetic energy 1/2 w.I w within 0.1 % (at 0.063 rad per step;
  // keeping w fixed instead turned I w away, and rotating about w0 alone gained 45 % energy).
  Scene s = table1_scene(10);
  s.blocks.push_back({"b", 0, box(Vec3(0, 0, 0), Vec3(1, 2, 3))});
  RunControl rc;
  rc.gravity = Vec3::Zero();
  const double omega = 2 * kPi;  // 1 turn per second
  rc.time_step = 1e-2;
  rc.steps = 1000;  // 10 s: 10 turns, 0.063 rad per step
  rc.max_displacement_ratio = 1;  // vertices move 0.12 m per step; no dt cuts wanted here
  Simulation sim(s, rc);
  // give the block an angular velocity about a skewed axis through the initial state
  auto& blocks = const_cast<std::vector<BlockState>&>(sim.blocks());
  const Vec3 axis = Vec3(1, 2, 3).normalized();
  blocks[0].velocity.segment<3>(3) = omega * axis;
  const double V0 = blocks[0].mass.volume;
  const std::vector<double> L0 = edge_lengths(blocks[0].shape);
  const Vec3 c0 = blocks[0].mass.centroid;
  auto inertia = [](const BlockState& b) { return rotational_inertia(b.density, b.mass.second_moments); };
  const Vec3 Lw0 = inertia(blocks[0]) * blocks[0].velocity.segment<3>(3);
  const double K0 = 0.5 * blocks[0].velocity.segment<3>(3).dot(Lw0);
  double worst_L = 0, worst_K = 0, kmin = 1e9, kmax = 0;
  while (!sim.finished()) {
    sim.step();
    const BlockState& b = sim.blocks()[0];
    const Vec3 w = b.velocity.segment<3>(3);
    worst_L = std::max(worst_L, (inertia(b) * w - Lw0).norm() / Lw0.norm());
    worst_K = std::max(worst_K, std::fabs(0.5 * w.dot(inertia(b) * w) / K0 - 1));
    kmin = std::min(kmin, 0.5 * w.dot(inertia(b) * w) / K0); kmax = std::max(kmax, 0.5 * w.dot(inertia(b) * w) / K0);
  }
  CAPTURE(kmin, kmax);
  const BlockState& b = sim.blocks()[0];
  CHECK(std::fabs(b.mass.volume / V0 - 1) < 1e-9);
  const std::vector<double> L = edge_lengths(b.shape);
  double worst = 0;
  for (size_t k = 0; k < L.size(); ++k) worst = std::max(worst, std::fabs(L[k] / L0[k] - 1));
  CAPTURE(worst);
  CHECK(worst < 1e-9);
  CHECK((b.mass.centroid - c0).norm() < 1e-9);
  CHECK(sim.time() == Approx(10.0).epsilon(1e-12));
  CAPTURE(worst_L, worst_K);
  CHECK(worst_L < 1e-9);
  CHECK(worst_K < 1e-3);
  // it precesses: the spin is no longer about the start axis
  CHECK(!b.velocity.segment<3>(3).isApprox(omega * axis, 1e-3));
}

TEST_CASE("a free block spun 10 full turns about a principal axis comes back to its start", "[sim]") {
  // Physical fact: about a principal axis the spin is steady, so after 10 turns (1 per second) the
  // block is where it started and spins as it did.
  Scene s = table1_scene(10);
  s.blocks.push_back({"b", 0, box(Vec3(0, 0, 0), Vec3(1, 2, 3))});
  RunControl rc;
  rc.gravity = Vec3::Zero();
  rc.time_step = 1e-2;
  rc.steps = 1000;
  rc.max_displacement_ratio = 1;
  Simulation sim(s, rc);
  auto& blocks = const_cast<std::vector<BlockState>&>(sim.blocks());
  const Vec3 omega = 2 * kPi * Vec3::UnitZ();
  blocks[0].velocity.segment<3>(3) = omega;
  while (!sim.finished()) sim.step();
  const BlockState& b = sim.blocks()[0];
  CHECK(rotation_vector(b.rotation).norm() < 1e-6);
  CHECK(b.velocity.segment<3>(3).isApprox(omega, 1e-9));
}

TEST_CASE("automatic time step keeps the displacement per step under the limit and falls exactly", "[sim]") {
  // Physical fact: free fall is exact at any dt, so a varying dt must still give z0 - g t^2 / 2;
  // the automatic rule shrinks dt as the block speeds up (displacement per step <= limit).
  Scene s = table1_scene(10);
  s.blocks.push_back({"b", 0, box(Vec3(0, 0, 0), Vec3(1, 1, 1))});
  RunControl rc;
  rc.time_step_rule = TimeStepRule::Automatic;
  rc.time_step = 0.01;
  rc.max_displacement_ratio = 0.002;  // 2 mm per step for the 1 m cube
  rc.end_time = 1.0;
  Simulation sim(s, rc);
  const double z0 = sim.blocks()[0].mass.centroid.z();
  double dt_first = 0, dt_last = 0, worst = 0;
  long cuts = 0;
  while (!sim.finished()) {
    const StepReport r = sim.step();
    if (r.step == 1) dt_first = r.dt;
    if (!sim.finished()) dt_last = r.dt;
    worst = std::max(worst, r.max_displacement);
    cuts += r.cuts;
  }
  CAPTURE(dt_first, dt_last, worst, cuts, sim.steps_done());
  CHECK(worst <= 0.002);
  CHECK(dt_last < 0.5 * dt_first);               // faster block, smaller steps
  CHECK(dt_last == Approx(0.001 / 9.81).epsilon(0.2));  // about half the limit / speed
  CHECK(sim.time() == Approx(1.0).epsilon(1e-12));
  CHECK((z0 - sim.blocks()[0].mass.centroid.z()) == Approx(9.81 / 2).epsilon(1e-9));
}
