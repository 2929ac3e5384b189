// The step's folded contact assembly (one 3x3 stiffness per contact) builds the same global
// system as the reference built term by term from assembly/terms.h.
#include <catch2/catch.hpp>

#include "sim/block_state.h"
#include "sim/step.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {
Eigen::MatrixXd dense(const BlockSystem& s) {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(12 * s.nblocks, 12 * s.nblocks);
  for (int i = 0; i < s.nblocks; ++i) K.block<12, 12>(12 * i, 12 * i) += s.diag[static_cast<size_t>(i)];
  for (const auto& o : s.off) {
    K.block<12, 12>(12 * o.i, 12 * o.j) += o.K;
    K.block<12, 12>(12 * o.j, 12 * o.i) += o.K.transpose();
  }
  return K;
}
Eigen::VectorXd dense_rhs(const BlockSystem& s) {
  Eigen::VectorXd F(12 * s.nblocks);
  for (int i = 0; i < s.nblocks; ++i) F.segment<12>(12 * i) = s.rhs[static_cast<size_t>(i)];
  return F;
}
}  // namespace

TEST_CASE("folded contact assembly equals the term-by-term reference (locked, sliding, open; "
          "block-block in both orders and terrain)", "[sim][assembly]") {
  Scene s = table1_scene(20);
  const Mat3 R = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  s.blocks.push_back({"a", 0, transformed(box(Vec3(0, 0, 0), Vec3(1, 1, 1)), R, Vec3(0.1, 0.2, 0.3))});
  s.blocks.push_back({"b", 0, box(Vec3(0.2, -0.3, 1.0), Vec3(1.4, 0.9, 1.7))});
  s.blocks.push_back({"c", 0, box(Vec3(2, 2, 0), Vec3(2.5, 2.5, 0.5))});
  std::vector<BlockState> blocks = initial_block_states(s);
  blocks[1].velocity << 0.1, -0.2, 0.3, 0.01, 0.02, -0.03, 1e-4, 0, 0, 0, 2e-4, 0;

  auto rec = [](int i, int j, ContactState st, Vec3 pi, Vec3 pj, Vec3 n, double d0) {
    ContactRecord c;
    c.geom.block_i = i;
    c.geom.block_j = j;
    c.geom.point_i = pi;
    c.geom.point_j = pj;
    c.geom.normal = n.normalized();
    c.geom.d0 = d0;
    c.history.state = st;
    c.history.shear = Vec3(1e-5, -2e-5, 3e-6);
    c.history.normal_force = 1234.5;
    return c;
  };
  std::vector<ContactRecord> contacts = {
      rec(0, 1, ContactState::Locked, Vec3(0.5, 0.5, 1.0), Vec3(0.5, 0.5, 1.0), Vec3(0.1, 0, -1), -1e-4),
      rec(0, 1, ContactState::Sliding, Vec3(0.8, 0.3, 1.0), Vec3(0.8, 0.3, 1.0), Vec3(0, 0.1, -1), 2e-5),
      rec(1, 2, ContactState::Locked, Vec3(1.4, 0.9, 1.2), Vec3(2.0, 2.0, 0.4), Vec3(-1, -1, 0.2), 3e-4),
      rec(0, kTerrain, ContactState::Locked, Vec3(0.1, 0.2, 0.3), Vec3(0.1, 0.2, 0.29), Vec3(0, 0.2, 1), -3e-3),
      rec(2, kTerrain, ContactState::Sliding, Vec3(2, 2, 0), Vec3(2, 2, 0), Vec3(0, 0, 1), -1e-3),
      rec(1, kTerrain, ContactState::Open, Vec3(0.2, -0.3, 1.0), Vec3(0.2, -0.3, 0.0), Vec3(0, 0, 1), 1.0),
  };
  contacts[1].history.stiffness = 3.7e10;  // an impact spring (choose_contact_stiffness) on a block pair
  contacts[3].history.stiffness = 5e11;    // and on the terrain
  StepParams p;
  p.penalty = 1e9;
  p.shear_stiffness = 4e8;
  p.tan_phi = std::tan(20 * kPi / 180);
  std::vector<ContactTrial> trials = start_trials(contacts, p);
  // A sliding contact in a later iteration: direction and tangent of the return mapping.
  trials[4].slide_dir = Vec3(0.6, 0.8, 0).normalized();
  trials[4].sideways_stiffness = 1.5e8;
  std::vector<TrackedPoint> fixed = {{2, Vec3(2.1, 2.1, 0.1), Vec3(2.1, 2.1, 0.1), Vec3::Zero()}};
  std::vector<TrackedPoint> loads = {{1, Vec3(1, 0, 1.5), Vec3(1, 0, 1.5), Vec3(10, 20, -30)}};
  for (double dt : {5e-4, 1e-2}) {
    BlockSystem fast, ref;
    assemble(fast, blocks, contacts, trials, fixed, loads, p, dt);
    assemble_reference(ref, blocks, contacts, trials, fixed, loads, p, dt);
    const Eigen::MatrixXd Kf = dense(fast), Kr = dense(ref);
    CHECK((Kf - Kr).norm() <= 1e-12 * Kr.norm());
    CHECK((dense_rhs(fast) - dense_rhs(ref)).norm() <= 1e-12 * dense_rhs(ref).norm());
    CHECK(fast.off.size() == 2);  // (0,1) folded into one block, plus (1,2)
  }
}
