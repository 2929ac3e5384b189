// The normal dashpot of contacts with restitution below 1 (sim/contact_damping.h).
#include "sim/contact_damping.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "assembly/terms.h"

namespace dda {
namespace {

// The speed a linear spring-dashpot with no tension gives back, per unit approach speed: the
// free response x'' + 2 zeta w x' + w^2 x = 0 from x = 0, x' = v, let go when the force
// k x + c x' (= -m x'') reaches 0; closed forms of the under- and overdamped cases.
double no_tension_restitution(double z) {
  if (z <= 0) return 1.0;
  if (z < 1) {
    const double s = std::sqrt(1 - z * z), th = std::atan2(2 * z * s, 2 * z * z - 1);
    return std::exp(-z * th / s) * std::fabs(std::cos(th) - z / s * std::sin(th));
  }
  if (z == 1) return std::exp(-2.0);
  const double s = std::sqrt(z * z - 1), ph = std::atanh(2 * z * s / (2 * z * z - 1));
  return std::exp(-z * ph / s) * std::fabs(std::cosh(ph) - z / s * std::sinh(ph));
}

constexpr double kMaxDampingRatio = 100;

}  // namespace

double restitution_damping_ratio(double e) {
  if (e >= 1) return 0.0;
  if (e <= no_tension_restitution(kMaxDampingRatio)) return kMaxDampingRatio;
  double lo = 0, hi = kMaxDampingRatio;  // e(zeta) falls monotonically from 1
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (no_tension_restitution(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

using Row6 = Eigen::Matrix<double, 1, 6>;

// The normal rows of the rigid-body displacement of contact c's points on i and on j (zero for
// the terrain or an obstacle).
void rigid_rows(const ContactRecord& c, const std::vector<BlockState>& blocks, Row6& gi, Row6& gj) {
  const BlockState& bi = blocks[static_cast<size_t>(c.geom.block_i)];
  gi = c.geom.normal.transpose() * displacement_matrix(c.geom.point_i, bi.mass.centroid).leftCols<6>();
  gj.setZero();
  if (movable_partner(c.geom, blocks.size())) {
    const BlockState& bj = blocks[static_cast<size_t>(c.geom.block_j)];
    gj = c.geom.normal.transpose() * displacement_matrix(c.geom.point_j, bj.mass.centroid).leftCols<6>();
  }
}

double rigid_normal_change(const ContactRecord& c, const std::vector<BlockState>& blocks, const Eigen::VectorXd& D) {
  Row6 gi, gj;
  rigid_rows(c, blocks, gi, gj);
  double r = gi.dot(D.segment<6>(12 * static_cast<long>(c.geom.block_i)));
  if (movable_partner(c.geom, blocks.size())) r -= gj.dot(D.segment<6>(12 * static_cast<long>(c.geom.block_j)));
  return r;
}

}  // namespace

void choose_contact_damping(const std::vector<ContactRecord>& contacts, std::vector<ContactTrial>& trials,
                            const std::vector<BlockState>& blocks, const StepParams& p) {
  if (std::none_of(p.laws.begin(), p.laws.end(), [](const PairLaw& l) { return l.damping_ratio > 0; })) return;
  std::map<std::pair<int, int>, int> per_pair;
  for (const ContactRecord& c : contacts)
    if (law_of(c, p).damping_ratio > 0) ++per_pair[{c.geom.block_i, c.geom.block_j}];
  for (size_t k = 0; k < contacts.size(); ++k) {
    const ContactRecord& c = contacts[k];
    const double zeta = law_of(c, p).damping_ratio;
    if (zeta <= 0) continue;
    Row6 gi, gj;
    rigid_rows(c, blocks, gi, gj);
    const BlockState& bi = blocks[static_cast<size_t>(c.geom.block_i)];
    double v = gi.dot(bi.velocity.head<6>());
    double mass = bi.density * bi.mass.volume;
    if (movable_partner(c.geom, blocks.size())) {
      const BlockState& bj = blocks[static_cast<size_t>(c.geom.block_j)];
      v -= gj.dot(bj.velocity.head<6>());
      const double mj = bj.density * bj.mass.volume;
      mass = mass * mj / (mass + mj);
    }
    const int n = per_pair[{c.geom.block_i, c.geom.block_j}];
    trials[k].damper = 2 * zeta * std::sqrt(mass / n);
    trials[k].normal_velocity = v;
  }
}

void add_contact_dashpots(BlockSystem& sys, const std::vector<BlockState>& blocks,
                          const std::vector<ContactRecord>& contacts, const std::vector<ContactTrial>& trials,
                          const StepParams& p, double dt) {
  if (!(dt > 0)) return;
  for (size_t k = 0; k < contacts.size(); ++k) {
    const ContactTrial& t = trials[k];
    if (t.state == ContactState::Open || t.damper <= 0) continue;
    const ContactRecord& c = contacts[k];
    const double cd = t.damper * std::sqrt(normal_stiffness(t, law_of(c, p))), kd = 2 * cd / dt;
    Row6 gi, gj;
    rigid_rows(c, blocks, gi, gj);
    // 1/2 kd (g_i D_i - g_j D_j - v0_n dt / 2)^2
    const int i = c.geom.block_i, j = c.geom.block_j;
    sys.diag[static_cast<size_t>(i)].topLeftCorner<6, 6>() += kd * gi.transpose() * gi;
    sys.rhs[static_cast<size_t>(i)].head<6>() += cd * t.normal_velocity * gi.transpose();
    if (!movable_partner(c.geom, blocks.size())) continue;
    sys.diag[static_cast<size_t>(j)].topLeftCorner<6, 6>() += kd * gj.transpose() * gj;
    sys.rhs[static_cast<size_t>(j)].head<6>() -= cd * t.normal_velocity * gj.transpose();
    Mat12 Kij = Mat12::Zero();
    Kij.topLeftCorner<6, 6>() = -kd * gi.transpose() * gj;
    sys.add_off_diagonal(i, j, Kij);
  }
}

double dashpot_force(const ContactRecord& c, const ContactTrial& t, double k, const std::vector<BlockState>& blocks,
                     const Eigen::VectorXd& D, const StepParams& p) {
  if (t.damper <= 0 || p.step_dt <= 0) return 0.0;
  return -t.damper * std::sqrt(k) * (2 * rigid_normal_change(c, blocks, D) / p.step_dt - t.normal_velocity);
}

double dashpot_work(const ContactRecord& c, const ContactTrial& t, double k, const std::vector<BlockState>& blocks,
                    const Eigen::VectorXd& D, const StepParams& p, double* force) {
  *force = 0;
  if (t.damper <= 0 || p.step_dt <= 0) return 0.0;
  const double dn = rigid_normal_change(c, blocks, D);
  *force = -t.damper * std::sqrt(k) * (2 * dn / p.step_dt - t.normal_velocity);
  return -*force * dn;  // the force on i is N n; its work on i's motion relative to j is N dn
}

}  // namespace dda
