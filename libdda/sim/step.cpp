// The stages of one DDA time step (formulation sections 3-5).
#include "sim/step.h"

#include <algorithm>
#include <cmath>

namespace dda {
namespace {

Vec12 block_D(const Eigen::VectorXd& D, int i) { return D.segment<12>(12 * i); }

struct ContactMatrices {
  Mat3x12 Ti, Tj;  // Tj is zero for the terrain
};

ContactMatrices contact_matrices(const ContactRecord& c, const std::vector<BlockState>& blocks) {
  ContactMatrices m;
  m.Ti = displacement_matrix(c.geom.point_i, blocks[static_cast<size_t>(c.geom.block_i)].mass.centroid);
  if (c.geom.block_j >= 0)
    m.Tj = displacement_matrix(c.geom.point_j, blocks[static_cast<size_t>(c.geom.block_j)].mass.centroid);
  else
    m.Tj.setZero();
  return m;
}

Mat3 tangent_projector(const Vec3& n) { return Mat3::Identity() - n * n.transpose(); }

}  // namespace

namespace {

// Block terms (formulation 3.1-3.6), point loads and fixed points: shared by both assemblies.
void assemble_block_terms(BlockSystem& sys, const std::vector<BlockState>& blocks,
                          const std::vector<TrackedPoint>& fixed, const std::vector<TrackedPoint>& loads,
                          const StepParams& p, double dt) {
  const int n = static_cast<int>(blocks.size());
  sys.reset(n);
  for (int i = 0; i < n; ++i) {
    const BlockState& b = blocks[static_cast<size_t>(i)];
    Mat12& K = sys.diag[static_cast<size_t>(i)];
    Vec12& F = sys.rhs[static_cast<size_t>(i)];
    add_elastic(K, b.mass.volume, b.elasticity);
    add_initial_stress(F, b.mass.volume, b.stress);
    add_body_force(F, b.mass.volume, b.density * p.gravity);
    add_inertia(K, F, mass_matrix(b.density, b.mass.volume, b.mass.second_moments), b.velocity, dt);
  }
  for (const TrackedPoint& lp : loads) {
    const BlockState& b = blocks[static_cast<size_t>(lp.block)];
    add_point_load(sys.rhs[static_cast<size_t>(lp.block)], displacement_matrix(lp.current, b.mass.centroid),
                   lp.force);
  }
  for (const TrackedPoint& fp : fixed) {
    const BlockState& b = blocks[static_cast<size_t>(fp.block)];
    add_fixed_point(sys.diag[static_cast<size_t>(fp.block)], sys.rhs[static_cast<size_t>(fp.block)],
                    displacement_matrix(fp.current, b.mass.centroid), p.fixed_point_penalty,
                    fp.original - fp.current);
  }
}

}  // namespace

void assemble(BlockSystem& sys, const std::vector<BlockState>& blocks,
              const std::vector<ContactRecord>& contacts, const std::vector<TrackedPoint>& fixed,
              const std::vector<TrackedPoint>& loads, const StepParams& p, double dt) {
  assemble_block_terms(sys, blocks, fixed, loads, p, dt);
  for (const ContactRecord& c : contacts) {  // contact terms, formulation 4.2-4.6
    if (c.state == ContactState::Open) continue;
    const int i = c.geom.block_i, j = c.geom.block_j;
    const Vec3& n = c.geom.normal;
    const Mat3 nn = n * n.transpose();
    // Stiffness C and load f of the springs: F_i -= T_i^T f, F_j += T_j^T f.
    const double kn = normal_stiffness(c, p);
    Mat3 C = kn * nn;
    Vec3 f = kn * c.geom.d0 * n;
    if (c.state == ContactState::Locked) {
      const Mat3 Pt = Mat3::Identity() - nn;
      C += p.shear_stiffness * Pt;
      f += p.shear_stiffness * (Pt * c.shear_history);
    } else {  // sliding: the friction pair is a load (4.5)
      f += std::max(0.0, c.normal_force) * p.tan_phi * c.slide_dir;
    }
    const Mat3x12 Ti = displacement_matrix(c.geom.point_i, blocks[static_cast<size_t>(i)].mass.centroid);
    const Eigen::Matrix<double, 12, 3> TiC = Ti.transpose() * C;
    sys.diag[static_cast<size_t>(i)] += TiC.lazyProduct(Ti);  // coefficient-based: small fixed sizes
    sys.rhs[static_cast<size_t>(i)].noalias() -= Ti.transpose() * f;
    if (j < 0) continue;  // the fixed terrain: D_j = 0 eliminated (4.6)
    const Mat3x12 Tj = displacement_matrix(c.geom.point_j, blocks[static_cast<size_t>(j)].mass.centroid);
    sys.diag[static_cast<size_t>(j)] += (Tj.transpose() * C).lazyProduct(Tj);
    sys.rhs[static_cast<size_t>(j)].noalias() += Tj.transpose() * f;
    sys.add_off_diagonal(i, j, -TiC.lazyProduct(Tj));
  }
}

void assemble_reference(BlockSystem& sys, const std::vector<BlockState>& blocks,
                        const std::vector<ContactRecord>& contacts, const std::vector<TrackedPoint>& fixed,
                        const std::vector<TrackedPoint>& loads, const StepParams& p, double dt) {
  assemble_block_terms(sys, blocks, fixed, loads, p, dt);
  for (const ContactRecord& c : contacts) {
    if (c.state == ContactState::Open) continue;
    const ContactMatrices m = contact_matrices(c, blocks);
    const Vec3& nrm = c.geom.normal;
    PairTerms t;
    add_normal_spring(t, nrm.transpose() * m.Ti, nrm.transpose() * m.Tj, normal_stiffness(c, p), c.geom.d0);
    if (c.state == ContactState::Locked)
      add_shear_spring(t, m.Ti, m.Tj, nrm, p.shear_stiffness, c.shear_history);
    else
      add_friction(t, m.Ti, m.Tj, c.slide_dir, std::max(0.0, c.normal_force) * p.tan_phi);
    sys.add_pair(c.geom.block_i, c.geom.block_j, t);
  }
}

ContactEval evaluate_contact(const ContactRecord& c, const std::vector<BlockState>& blocks,
                             const Eigen::VectorXd& D, const StepParams& p) {
  const ContactMatrices m = contact_matrices(c, blocks);
  ContactEval ev;
  ev.relative = m.Ti * block_D(D, c.geom.block_i);
  if (c.geom.block_j >= 0) ev.relative -= m.Tj * block_D(D, c.geom.block_j);
  const Vec3& n = c.geom.normal;
  ev.d = c.geom.d0 + n.dot(ev.relative);  // d = d0 + e D_i - g D_j (4.1)
  const Mat3 Pt = tangent_projector(n);
  ev.slip = Pt * ev.relative;
  ev.shear = Pt * (c.shear_history + ev.relative);
  ev.normal_force = -normal_stiffness(c, p) * ev.d;
  return ev;
}

namespace {

// The impact stiffness of one contact (step.h, choose_contact_stiffness); 0 = p.
double impact_stiffness(const ContactRecord& c, const std::vector<BlockState>& blocks, const StepParams& p) {
  const ContactMatrices m = contact_matrices(c, blocks);
  const BlockState& bi = blocks[static_cast<size_t>(c.geom.block_i)];
  // Rigid-body velocity of the contact points (translation and rotation rows): the block's
  // momentum is in its rigid motion, while strain rates oscillate about the centroid.
  Vec3 v = m.Ti.leftCols<6>() * bi.velocity.head<6>();  // i's contact point relative to j's
  double mass = bi.density * bi.mass.volume;
  if (c.geom.block_j >= 0) {
    const BlockState& bj = blocks[static_cast<size_t>(c.geom.block_j)];
    v -= m.Tj.leftCols<6>() * bj.velocity.head<6>();
    const double mj = bj.density * bj.mass.volume;
    mass = mass * mj / (mass + mj);
  }
  const double approach = std::max(0.0, -c.geom.normal.dot(v));  // n points from j towards i
  const double k = mass * (approach / p.impact_penetration) * (approach / p.impact_penetration);
  return k > p.penalty ? std::min(k, p.max_stiffness_ratio * p.penalty) : 0.0;
}

}  // namespace

void choose_contact_stiffness(std::vector<ContactRecord>& contacts, const std::vector<BlockState>& blocks,
                              const StepParams& p) {
  if (!(p.impact_penetration > 0)) return;
  // Contacts that start the step closed; those that close during it are handled on closing
  // (update_contact_states), which most open contacts never do.
  for (ContactRecord& c : contacts)
    if (c.prev_state == ContactState::Open && c.state != ContactState::Open) c.stiffness = impact_stiffness(c, blocks, p);
}

StateUpdate update_contact_states(std::vector<ContactRecord>& contacts,
                                  const std::vector<BlockState>& blocks, const Eigen::VectorXd& D,
                                  const StepParams& p, std::vector<std::uint8_t>* slip_flips) {
  StateUpdate out;
  if (slip_flips) slip_flips->resize(contacts.size(), 0);
  // No point of a block moves further than its farthest vertex (the step map is affine), so an
  // open contact with d0 > reach_i + reach_j cannot close in this solve: skip its kinematics.
  thread_local std::vector<double> reach;
  vertex_reach(blocks, D, reach);
  for (double r : reach) out.max_displacement = std::max(out.max_displacement, r);
  for (size_t k = 0; k < contacts.size(); ++k) {
    ContactRecord& c = contacts[k];
    if (c.state == ContactState::Open) {
      const double r = reach[c.geom.block_i] + (c.geom.block_j >= 0 ? reach[c.geom.block_j] : 0.0);
      if (c.geom.d0 - r > p.open_tolerance + p.close_tolerance) continue;
    }
    const ContactEval ev = evaluate_contact(c, blocks, D, p);
    const ContactState before = c.state;
    // A contact that already switched between locked and sliding kMaxSlipFlips times in this try
    // sits at the stick-slip limit; either state carries the same force, so keep it. It may still
    // open (tension), and an open contact still closes when it penetrates.
    const bool pinned = slip_flips && (*slip_flips)[k] >= kMaxSlipFlips && c.state != ContactState::Open;
    if (c.state == ContactState::Open) {
      if (ev.d < -p.close_tolerance) {  // it penetrates: close, locked with a fresh shear spring
        c.state = ContactState::Locked;
        c.shear_history.setZero();
        if (c.prev_state == ContactState::Open && p.impact_penetration > 0) c.stiffness = impact_stiffness(c, blocks, p);
        c.normal_force = -normal_stiffness(c, p) * ev.d;
      }
    } else if (ev.d > p.open_tolerance) {  // the spring would pull: open
      c.state = ContactState::Open;
      c.normal_force = 0;
    } else if (pinned) {
      c.normal_force = ev.normal_force;
    } else if (c.state == ContactState::Locked) {
      const double demand = p.shear_stiffness * ev.shear.norm();
      const double strength = ev.normal_force * p.tan_phi + (c.has_slid ? 0.0 : p.cohesion * c.geom.area);
      c.normal_force = ev.normal_force;
      if (demand > strength) {
        // Direction rule (4.5): from the locked trial's shear displacement, not the vertex increment.
        c.state = ContactState::Sliding;
        c.slide_dir = ev.shear.norm() > 0 ? Vec3(ev.shear.normalized()) : Vec3(Vec3::Zero());
      }
    } else {  // sliding: follow the slip of this iteration; a reversal locks the contact again
      const double friction = std::max(0.0, c.normal_force) * p.tan_phi;  // as assembled
      c.normal_force = ev.normal_force;
      const double slip = ev.slip.norm();
      if (slip > 0) {
        const Vec3 t = ev.slip / slip;
        if (c.slide_dir.squaredNorm() > 0 && t.dot(c.slide_dir) < 0) {
          // Locks again. The new shear spring starts preloaded with the friction force the
          // contact was carrying, so the force on the blocks is continuous (practical).
          c.state = ContactState::Locked;
          c.shear_history = (friction / p.shear_stiffness) * c.slide_dir;
        } else {
          c.slide_dir = t;
        }
      }
    }
    if (c.state != before) {
      ++out.changes;
      if (slip_flips && before != ContactState::Open && c.state != ContactState::Open) ++(*slip_flips)[k];
    }
    if (c.state != ContactState::Open) out.max_penetration = std::max(out.max_penetration, -ev.d);
  }
  return out;
}

void vertex_reach(const std::vector<BlockState>& blocks, const Eigen::VectorXd& D, std::vector<double>& reach) {
  reach.assign(blocks.size(), 0.0);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const StepMap m = step_map(blocks[b].mass.centroid, block_D(D, static_cast<int>(b)));
    for (const Vec3& v : blocks[b].shape.vertices) reach[b] = std::max(reach[b], (m.apply(v) - v).norm());
  }
}

double max_vertex_displacement(const std::vector<BlockState>& blocks, const Eigen::VectorXd& D) {
  std::vector<double> reach;
  vertex_reach(blocks, D, reach);
  return reach.empty() ? 0.0 : *std::max_element(reach.begin(), reach.end());
}

double update_contact_history(std::vector<ContactRecord>& contacts,
                              const std::vector<BlockState>& blocks, const Eigen::VectorXd& D,
                              const StepParams& p, double* spring_energy, double* integration_loss) {
  double friction_work = 0, springs = 0, loss = 0;
  for (ContactRecord& c : contacts) {
    if (c.state == ContactState::Open) {  // no spring: nothing to evaluate
      // A spring closed at the start that is left out of the step's solve (it opened) releases
      // its stored energy without doing work: the all-or-nothing contact of the open-close loop.
      if (c.prev_state != ContactState::Open) {
        const double pen = std::max(-c.geom.d0, 0.0);
        loss += 0.5 * normal_stiffness(c, p) * pen * pen + 0.5 * p.shear_stiffness * c.shear_history.squaredNorm();
      }
      c.shear_history.setZero();
      c.normal_force = 0;
      c.prev_state = c.state;
      continue;
    }
    const ContactEval ev = evaluate_contact(c, blocks, D, p);
    // A spring that was open at the start stored nothing across its gap d0 > 0.
    const double dn = ev.d - c.geom.d0, gap = c.prev_state == ContactState::Open ? std::max(c.geom.d0, 0.0) : 0.0;
    loss += 0.5 * normal_stiffness(c, p) * (dn * dn - gap * gap);
    switch (c.state) {
      case ContactState::Locked:
        loss += 0.5 * p.shear_stiffness * ev.slip.squaredNorm();
        c.shear_history = ev.shear;  // s0 <- P_t (s0 + T_i D_i - T_j D_j)
        c.normal_force = ev.normal_force;
        springs += 0.5 * normal_stiffness(c, p) * ev.d * ev.d + 0.5 * p.shear_stiffness * ev.shear.squaredNorm();
        break;
      case ContactState::Sliding:
        friction_work += std::max(0.0, c.normal_force) * p.tan_phi * ev.slip.norm();
        // A shear spring that was locked at the start lets go: its stored energy goes to friction.
        friction_work += 0.5 * p.shear_stiffness * c.shear_history.squaredNorm();
        c.shear_history.setZero();
        c.has_slid = true;
        c.normal_force = ev.normal_force;
        springs += 0.5 * normal_stiffness(c, p) * ev.d * ev.d;
        break;
      case ContactState::Open:  // handled above
        break;
    }
    c.prev_state = c.state;
  }
  if (spring_energy) *spring_energy += springs;
  if (integration_loss) *integration_loss += loss;
  return friction_work;
}

void update_blocks(std::vector<BlockState>& blocks, const std::vector<std::vector<TrackedPoint>*>& points,
                   const Eigen::VectorXd& D, double dt, double dynamic_ratio) {
  for (std::vector<TrackedPoint>* list : points) {  // points first: they use the old centroids
    if (!list) continue;
    for (TrackedPoint& tp : *list) {
      const BlockState& b = blocks[static_cast<size_t>(tp.block)];
      tp.current = step_map(b.mass.centroid, block_D(D, tp.block)).apply(tp.current);
    }
  }
  for (size_t i = 0; i < blocks.size(); ++i) {
    BlockState& b = blocks[i];
    const Vec12 Di = block_D(D, static_cast<int>(i));
    apply_increment(b, Di);
    const Vec12 v1 = (2.0 / dt) * Di - b.velocity;  // formulation 3.6
    b.velocity = dynamic_ratio * v1;
  }
}

void project_shear_history(std::vector<ContactRecord>& contacts) {
  for (ContactRecord& c : contacts) {
    const Vec3& n = c.geom.normal;
    c.shear_history -= n * n.dot(c.shear_history);
    if (c.slide_dir.squaredNorm() > 0) {
      Vec3 t = c.slide_dir - n * n.dot(c.slide_dir);
      c.slide_dir = t.norm() > 1e-12 ? Vec3(t.normalized()) : Vec3(Vec3::Zero());
    }
  }
}

}  // namespace dda
