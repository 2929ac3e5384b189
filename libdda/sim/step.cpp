// The stages of one DDA time step (formulation sections 3-5). It is one concept: the
// stages share the contact kinematics (T_i, folded springs) and each is a loop over blocks or
// contacts, serial or on threads with the same results (util/parallel.h).
#include "sim/step.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "sim/contact_damping.h"
#include "util/parallel.h"

namespace dda {
namespace {

Vec12 block_D(const Eigen::VectorXd& D, int i) { return D.segment<12>(12 * i); }

struct ContactMatrices {
  Mat3x12 Ti, Tj;  // Tj is zero for the terrain
};

ContactMatrices contact_matrices(const ContactRecord& c, const std::vector<BlockState>& blocks) {
  ContactMatrices m;
  m.Ti = displacement_matrix(c.geom.point_i, blocks[static_cast<size_t>(c.geom.block_i)].mass.centroid);
  if (movable_partner(c.geom, blocks.size()))
    m.Tj = displacement_matrix(c.geom.point_j, blocks[static_cast<size_t>(c.geom.block_j)].mass.centroid);
  else
    m.Tj.setZero();
  return m;
}

Mat3 tangent_projector(const Vec3& n) { return Mat3::Identity() - n * n.transpose(); }

// T(x)^T v for the displacement matrix T of formulation 1.1 (assembly/terms.h), laid out by hand:
// every column of T has at most two nonzeros, so each coefficient is one product or the sum of
// two, the same value as the dense product (a sum of two terms and zeros has one order), at a
// third of the multiplications. `Rows` = 12, or 6 for the rigid rows. Works on any three
// coefficients of one kind (scalars, or columns of a 12 x 3 product).
struct SparseT {
  double X, Y, Z, hX, hY, hZ;  // x - x_c and its halves (T's engineering-shear entries)
  SparseT(const Vec3& point, const Vec3& centroid) {
    const Vec3 d = point - centroid;
    X = d.x(); Y = d.y(); Z = d.z();
    hX = X / 2; hY = Y / 2; hZ = Z / 2;
  }
  // T d for the 12 unknowns d of the block: the sums of Eigen's product of the dense T, rows 0
  // and 1 left to right and row 2 in halves ((0..5) + (6..11), each halved again), skipping T's
  // zeros (checked bitwise against Eigen on random points and D).
  EIGEN_ALWAYS_INLINE Vec3 times(const double* d) const {
    return Vec3(((((d[0] + Z * d[4]) + (-Y) * d[5]) + X * d[6]) + hZ * d[10]) + hY * d[11],
                ((((d[1] + (-Z) * d[3]) + X * d[5]) + Y * d[7]) + hZ * d[9]) + hX * d[11],
                (d[2] + (Y * d[3] + (-X) * d[4])) + (Z * d[8] + (hY * d[9] + hX * d[10])));
  }
  // out(r) = sum_m T(m, r) v_m, r < Rows.
  template <int Rows, class V, class Out>
  EIGEN_ALWAYS_INLINE void transpose_apply(const V& v0, const V& v1, const V& v2, Out&& out) const {
    out(0, v0); out(1, v1); out(2, v2);
    out(3, (-Z) * v1 + Y * v2);
    out(4, Z * v0 + (-X) * v2);
    out(5, (-Y) * v0 + X * v1);
    if (Rows == 6) return;
    out(6, X * v0); out(7, Y * v1); out(8, Z * v2);
    out(9, hZ * v1 + hY * v2);
    out(10, hZ * v0 + hX * v2);
    out(11, hY * v0 + hX * v1);
  }
};

// G = T_a^T C (12 x 3, or its top 6 rows): row r of G is sum_m T(m, r) C.row(m).
template <int Rows>
EIGEN_ALWAYS_INLINE Eigen::Matrix<double, Rows, 3> t_transpose_times(const SparseT& T, const Mat3& C) {
  Eigen::Matrix<double, Rows, 3> G;
  const Eigen::RowVector3d c0 = C.row(0), c1 = C.row(1), c2 = C.row(2);
  T.transpose_apply<Rows>(c0, c1, c2, [&](int r, const Eigen::RowVector3d& v) { G.row(r) = v; });
  return G;
}

// op(c, column c of G T_b) over the leading Rows columns: column c of G T_b is
// sum_l G(:, l) T_b(l, c), the same structure as above on G's columns.
template <int Rows, class Op>
EIGEN_ALWAYS_INLINE void g_times_t(const Eigen::Matrix<double, Rows, 3>& G, const SparseT& T, Op&& op) {
  using Col = Eigen::Matrix<double, Rows, 1>;
  const Col g0 = G.col(0), g1 = G.col(1), g2 = G.col(2);
  T.transpose_apply<Rows>(g0, g1, g2, op);
}

// K_ii += T^T C T over the leading Rows x Rows.
template <int Rows>
EIGEN_ALWAYS_INLINE void add_ttct(Mat12& K, const SparseT& T, const Mat3& C) {
  g_times_t<Rows>(t_transpose_times<Rows>(T, C), T,
                  [&](int c, const Eigen::Matrix<double, Rows, 1>& v) { K.col(c).template head<Rows>() += v; });
}

// The off-diagonal block of contact terms K_ij = -T_i^T C T_j into K (stored for the block pair
// (min, max): transposed when i > j): set by the pair's first contact, summed by the others.
// The dense form was K = Kij, K += Kij or K += Kij^T with Kij = -(G T_j): the same sums.
template <int Rows>
EIGEN_ALWAYS_INLINE void off_diagonal_term(Mat12& K, const SparseT& Ti, const SparseT& Tj, const Mat3& C, bool first,
                                           bool transposed) {
  using Col = Eigen::Matrix<double, Rows, 1>;
  const Eigen::Matrix<double, Rows, 3> G = t_transpose_times<Rows>(Ti, C);
  if (!transposed) {
    if (first) g_times_t<Rows>(G, Tj, [&](int c, const Col& v) { K.col(c).template head<Rows>() = -v; });
    else g_times_t<Rows>(G, Tj, [&](int c, const Col& v) { K.col(c).template head<Rows>() -= v; });
  } else {
    if (first) g_times_t<Rows>(G, Tj, [&](int c, const Col& v) { K.row(c).template head<Rows>() = -v.transpose(); });
    else g_times_t<Rows>(G, Tj, [&](int c, const Col& v) { K.row(c).template head<Rows>() -= v.transpose(); });
  }
}

}  // namespace

Mat6 strain_damping_matrix(const BlockState& b, double ratio) {
  // C = beta V E (stiffness-proportional) with beta = 2 ratio / omega, omega the block's lowest
  // normal-strain frequency sqrt(E_11 V / (rho S_max)).
  const double s_max = b.mass.second_moments.diagonal().maxCoeff();
  const double omega = std::sqrt(b.elasticity(0, 0) * b.mass.volume / (b.density * s_max));
  return (2 * ratio / omega * b.mass.volume) * b.elasticity;
}

namespace {

// Block terms (formulation 3.1-3.6), point loads and fixed points: shared by both assemblies.
void assemble_block_terms(BlockSystem& sys, const std::vector<BlockState>& blocks,
                          const std::vector<TrackedPoint>& fixed, const std::vector<TrackedPoint>& loads,
                          const StepParams& p, double dt) {
  const int n = static_cast<int>(blocks.size());
  sys.reset(n);
  // Rigid blocks solve for their leading 6 unknowns, fixed ones for none (BlockSystem::unknowns).
  if (std::any_of(blocks.begin(), blocks.end(), [](const BlockState& b) { return b.model != BlockModel::Deformable; })) {
    sys.unknowns.resize(static_cast<size_t>(n));
    for (size_t i = 0; i < blocks.size(); ++i) sys.unknowns[i] = block_unknowns(blocks[i].model);
  }
  parallel_for(n, p.threads, kParallelMinBlocks, [&](long i_) { const int i = static_cast<int>(i_);
    const BlockState& b = blocks[static_cast<size_t>(i)];
    Mat12& K = sys.diag[static_cast<size_t>(i)];
    Vec12& F = sys.rhs[static_cast<size_t>(i)];
    if (b.removed || b.model == BlockModel::Fixed) {  // D = 0: a stiffness of the block's own scale and no load
      K = (b.elasticity(0, 0) * b.mass.volume) * Mat12::Identity();
      return;
    }
    const bool strains = b.model == BlockModel::Deformable;  // a rigid block's strain rows are not solved
    if (strains) add_elastic(K, b.mass.volume, b.elasticity);
    if (strains) add_initial_stress(F, b.mass.volume, b.stress);
    add_body_force(F, b.mass.volume, b.density * (p.gravity - p.ground_acceleration));  // g - 0 is g, bit for bit
    if (dt > 0) add_inertia(K, F, mass_matrix(b.density, b.mass.volume, b.mass.second_moments), b.velocity, dt);
    if (strains && dt > 0 && p.strain_damping > 0) {
      const Mat6 C = strain_damping_matrix(b, p.strain_damping);
      K.bottomRightCorner<6, 6>() += (2.0 / dt) * C;
      F.tail<6>() += C * b.velocity.tail<6>();
    }
  });
  for (const TrackedPoint& lp : loads) {
    const BlockState& b = blocks[static_cast<size_t>(lp.block)];
    if (b.removed || b.model == BlockModel::Fixed) continue;
    add_point_load(sys.rhs[static_cast<size_t>(lp.block)], displacement_matrix(lp.current, b.mass.centroid),
                   lp.force);
  }
  for (const TrackedPoint& fp : fixed) {
    const BlockState& b = blocks[static_cast<size_t>(fp.block)];
    if (b.removed || b.model == BlockModel::Fixed) continue;
    add_fixed_point(sys.diag[static_cast<size_t>(fp.block)], sys.rhs[static_cast<size_t>(fp.block)],
                    displacement_matrix(fp.current, b.mass.centroid), p.fixed_point_penalty,
                    fp.original - fp.current);
  }
}

}  // namespace

FrictionLaw friction_law(const StepParams& p, const PairLaw& pair) {
  FrictionLaw law;
  law.shear_stiffness = pair.shear_stiffness;
  law.tan_phi = pair.tan_phi;
  law.cohesion = pair.cohesion;
  law.tolerance = p.friction_tolerance;
  law.stick = p.stick;
  // Cones near zero (no friction, no load) are compared with the force of a shear spring
  // stretched by the open/close band: far below anything that moves a block.
  law.force_floor = p.friction_tolerance * pair.shear_stiffness * std::max(smallest_band(p), 1e-12);
  return law;
}

FrictionLaw friction_law(const StepParams& p) {
  return friction_law(p, PairLaw{p.penalty, p.shear_stiffness, p.tan_phi, p.cohesion});
}

std::vector<ContactTrial> start_trials(const std::vector<ContactRecord>& contacts, const StepParams& p) {
  std::vector<ContactTrial> trials;
  trials.reserve(contacts.size());
  start_trials(contacts, p, trials);
  return trials;
}

void start_trials(const std::vector<ContactRecord>& contacts, const StepParams& p, std::vector<ContactTrial>& trials) {
  const FrictionLaw law = friction_law(p);
  trials.clear();
  for (const ContactRecord& c : contacts)
    trials.push_back(start_trial(c.history, p.pair_law.empty() ? law : friction_law(p, law_of(c, p))));
}

namespace {

// The folded 3x3 stiffness C and load f of one closed contact's springs: the force on i is
// -(C (T_i D_i - T_j D_j) + f) (formulation 4.2, 4.4; sliding: sim/contact_law.h).
void contact_springs(const ContactRecord& c, const ContactTrial& t, const PairLaw& p, Mat3& C, Vec3& f) {
  const Vec3& n = c.geom.normal;
  const Mat3 nn = n * n.transpose();
  const double kn = normal_stiffness(t, p);
  C = kn * nn;
  f = kn * c.geom.d0 * n;
  const Vec3& s0 = c.history.shear;
  if (t.state == ContactState::Locked) {
    C += p.shear_stiffness * (Mat3::Identity() - nn);
    f += p.shear_stiffness * (s0 - n * n.dot(s0));
  } else {  // sliding: mu N along t, and the consistent tangent across it
    const Vec3& d = t.slide_dir;
    const Mat3 side = Mat3::Identity() - nn - d * d.transpose();
    C += t.sideways_stiffness * side;
    f += t.friction_force * d + t.sideways_stiffness * (side * s0);
  }
}

}  // namespace

void assemble(BlockSystem& sys, const std::vector<BlockState>& blocks, const std::vector<ContactRecord>& contacts,
              const std::vector<ContactTrial>& trials, const std::vector<TrackedPoint>& fixed,
              const std::vector<TrackedPoint>& loads, const StepParams& p, double dt) {
  AssemblyWorkspace ws;
  assemble(sys, blocks, contacts, trials, fixed, loads, p, dt, ws);
}

void assemble(BlockSystem& sys, const std::vector<BlockState>& blocks, const std::vector<ContactRecord>& contacts,
              const std::vector<ContactTrial>& trials, const std::vector<TrackedPoint>& fixed,
              const std::vector<TrackedPoint>& loads, const StepParams& p, double dt, AssemblyWorkspace& ws) {
  assemble_block_terms(sys, blocks, fixed, loads, p, dt);
  // Contact terms, formulation 4.2-4.6. The serial form: per closed contact k (in order),
  // K_ii += T_i^T C T_i, F_i -= T_i^T f, and for a block pair K_jj += T_j^T C T_j, F_j += T_j^T f,
  // K_ij -= T_i^T C T_j folded into the last off-diagonal block when it has the same pair. Here the
  // same sums in the same order: per block over its contacts, per off-diagonal run over its.
  ws.closed.clear();
  for (size_t k = 0; k < contacts.size(); ++k)
    if (trials[k].state != ContactState::Open) ws.closed.push_back(static_cast<int>(k));
  const int nc = static_cast<int>(ws.closed.size());
  ws.C.resize(ws.closed.size());
  ws.f.resize(ws.closed.size());
  parallel_for(nc, p.threads, kParallelMinContacts, [&](long q_) { const int q = static_cast<int>(q_);
    const size_t k = static_cast<size_t>(ws.closed[static_cast<size_t>(q)]);
    contact_springs(contacts[k], trials[k], law_of(contacts[k], p), ws.C[static_cast<size_t>(q)], ws.f[static_cast<size_t>(q)]);
  });
  // Each block's closed contacts in contact order, and the runs of one off-diagonal block.
  const size_t nb = blocks.size();
  ws.block_start.assign(nb + 1, 0);
  ws.runs.clear();
  ws.pair_contacts.clear();
  for (int q = 0; q < nc; ++q) {
    const ContactGeometry& g = contacts[static_cast<size_t>(ws.closed[static_cast<size_t>(q)])].geom;
    ++ws.block_start[static_cast<size_t>(g.block_i) + 1];
    if (!movable_partner(g, nb)) continue;  // the fixed terrain or an obstacle: D_j = 0 eliminated (4.6)
    ++ws.block_start[static_cast<size_t>(g.block_j) + 1];
    const int a = std::min(g.block_i, g.block_j), b = std::max(g.block_i, g.block_j);
    if (ws.runs.empty() || ws.runs.back().i != a || ws.runs.back().j != b) {
      const int at = static_cast<int>(ws.pair_contacts.size());
      ws.runs.push_back({a, b, at, at});
    }
    ws.pair_contacts.push_back(q);
    ++ws.runs.back().last;
  }
  for (size_t b = 0; b < nb; ++b) ws.block_start[b + 1] += ws.block_start[b];
  ws.block_terms.resize(static_cast<size_t>(ws.block_start[nb]));
  ws.cursor.assign(ws.block_start.begin(), ws.block_start.end() - 1);
  for (int q = 0; q < nc; ++q) {
    const ContactGeometry& g = contacts[static_cast<size_t>(ws.closed[static_cast<size_t>(q)])].geom;
    ws.block_terms[static_cast<size_t>(ws.cursor[static_cast<size_t>(g.block_i)]++)] = 2 * q;
    if (movable_partner(g, nb)) ws.block_terms[static_cast<size_t>(ws.cursor[static_cast<size_t>(g.block_j)]++)] = 2 * q + 1;
  }
  const int nbi = static_cast<int>(nb);
  parallel_for_dynamic(nbi, p.threads, kParallelMinItems, 8, [&](long b_) { const int b = static_cast<int>(b_);
    Mat12& K = sys.diag[static_cast<size_t>(b)];
    Vec12& F = sys.rhs[static_cast<size_t>(b)];
    // A rigid block's system keeps the 6 x 6 corner only (BlockSystem::unknowns): the same
    // coefficients, a quarter of the products.
    const bool rigid = blocks[static_cast<size_t>(b)].model != BlockModel::Deformable;
    for (int t = ws.block_start[static_cast<size_t>(b)]; t < ws.block_start[static_cast<size_t>(b) + 1]; ++t) {
      const int term = ws.block_terms[static_cast<size_t>(t)], q = term >> 1;
      const ContactRecord& c = contacts[static_cast<size_t>(ws.closed[static_cast<size_t>(q)])];
      const Mat3& C = ws.C[static_cast<size_t>(q)];
      const Vec3& f = ws.f[static_cast<size_t>(q)];
      // K += T^T C T and F -= T^T f (side i) or F += T^T f (side j), T of the block's own point.
      const bool side_i = (term & 1) == 0;
      const SparseT T(side_i ? c.geom.point_i : c.geom.point_j, blocks[static_cast<size_t>(b)].mass.centroid);
      if (rigid) add_ttct<6>(K, T, C);
      else add_ttct<12>(K, T, C);
      if (side_i) T.transpose_apply<12>(f(0), f(1), f(2), [&](int r, double v) { F(r) -= v; });
      else T.transpose_apply<12>(f(0), f(1), f(2), [&](int r, double v) { F(r) += v; });
    }
  });
  // Off-diagonal blocks (the fixed terrain has none: D_j = 0 eliminated, 4.6).
  const size_t first_off = sys.off.size();
  for (const AssemblyWorkspace::Run& r : ws.runs) sys.off.push_back({r.i, r.j, Mat12::Zero()});
  const int nr = static_cast<int>(ws.runs.size());
  parallel_for(nr, p.threads, kParallelMinBlocks, [&](long r_) { const int r = static_cast<int>(r_);
    const AssemblyWorkspace::Run& run = ws.runs[static_cast<size_t>(r)];
    Mat12& K = sys.off[first_off + static_cast<size_t>(r)].K;
    for (int u = run.first; u < run.last; ++u) {
      const int q = ws.pair_contacts[static_cast<size_t>(u)];
      const ContactRecord& c = contacts[static_cast<size_t>(ws.closed[static_cast<size_t>(q)])];
      const int i = c.geom.block_i, j = c.geom.block_j;
      const SparseT Ti(c.geom.point_i, blocks[static_cast<size_t>(i)].mass.centroid);
      const SparseT Tj(c.geom.point_j, blocks[static_cast<size_t>(j)].mass.centroid);
      const Mat3& C = ws.C[static_cast<size_t>(q)];
      if (blocks[static_cast<size_t>(i)].model != BlockModel::Deformable &&
          blocks[static_cast<size_t>(j)].model != BlockModel::Deformable)  // two rigid blocks: the corner only
        off_diagonal_term<6>(K, Ti, Tj, C, u == run.first, i > j);
      else
        off_diagonal_term<12>(K, Ti, Tj, C, u == run.first, i > j);
    }
  });
  add_contact_dashpots(sys, blocks, contacts, trials, p, dt);  // restitution below 1 (sim/contact_damping.h)
}

void assemble_reference(BlockSystem& sys, const std::vector<BlockState>& blocks,
                        const std::vector<ContactRecord>& contacts, const std::vector<ContactTrial>& trials,
                        const std::vector<TrackedPoint>& fixed, const std::vector<TrackedPoint>& loads,
                        const StepParams& p, double dt) {
  assemble_block_terms(sys, blocks, fixed, loads, p, dt);
  for (size_t k = 0; k < contacts.size(); ++k) {
    const ContactTrial& tr = trials[k];
    if (tr.state == ContactState::Open) continue;
    const ContactRecord& c = contacts[k];
    const ContactMatrices m = contact_matrices(c, blocks);
    const Vec3& nrm = c.geom.normal;
    const PairLaw law = law_of(c, p);
    PairTerms t;
    add_normal_spring(t, nrm.transpose() * m.Ti, nrm.transpose() * m.Tj, normal_stiffness(tr, law), c.geom.d0);
    if (tr.state == ContactState::Locked) {
      add_shear_spring(t, m.Ti, m.Tj, nrm, law.shear_stiffness, c.history.shear);
    } else {
      add_friction(t, m.Ti, m.Tj, tr.slide_dir, tr.friction_force);
      const Mat3 side = tangent_projector(nrm) - tr.slide_dir * tr.slide_dir.transpose();
      add_projected_spring(t, m.Ti, m.Tj, side, tr.sideways_stiffness, c.history.shear);
    }
    sys.add_pair(c.geom.block_i, movable_partner(c.geom, blocks.size()) ? c.geom.block_j : kTerrain, t);
  }
  add_contact_dashpots(sys, blocks, contacts, trials, p, dt);
}

ContactEval evaluate_contact(const ContactRecord& c, const std::vector<BlockState>& blocks, const Eigen::VectorXd& D) {
  ContactEval ev;
  const int i = c.geom.block_i, j = c.geom.block_j;
  ev.relative = SparseT(c.geom.point_i, blocks[static_cast<size_t>(i)].mass.centroid).times(D.data() + 12 * i);
  if (movable_partner(c.geom, blocks.size()))
    ev.relative -= SparseT(c.geom.point_j, blocks[static_cast<size_t>(j)].mass.centroid).times(D.data() + 12 * j);
  const Vec3& n = c.geom.normal;
  ev.d = c.geom.d0 + n.dot(ev.relative);  // d = d0 + e D_i - g D_j (4.1)
  const Mat3 Pt = tangent_projector(n);
  ev.slip = Pt * ev.relative;
  ev.shear = Pt * (c.history.shear + ev.relative);
  return ev;
}

namespace {

// The impact stiffness of one contact (step.h, choose_contact_stiffness); 0 = p.
// The rigid-body approach speed of a contact's points at the start of the step and the mass
// that arrives (reduced for two blocks).
struct Approach {
  double speed = 0, mass = 0;
};
Approach approach_of(const ContactRecord& c, const std::vector<BlockState>& blocks) {
  const ContactMatrices m = contact_matrices(c, blocks);
  const BlockState& bi = blocks[static_cast<size_t>(c.geom.block_i)];
  // Rigid-body velocity of the contact points (translation and rotation rows): the block's
  // momentum is in its rigid motion, while strain rates oscillate about the centroid.
  Vec3 v = m.Ti.leftCols<6>() * bi.velocity.head<6>();  // i's contact point relative to j's
  double mass = bi.density * bi.mass.volume;
  if (movable_partner(c.geom, blocks.size())) {
    const BlockState& bj = blocks[static_cast<size_t>(c.geom.block_j)];
    v -= m.Tj.leftCols<6>() * bj.velocity.head<6>();
    const double mj = bj.density * bj.mass.volume;
    mass = mass * mj / (mass + mj);
  }
  return {std::max(0.0, -c.geom.normal.dot(v)), mass};  // n points from j towards i
}

double impact_stiffness(const ContactRecord& c, const std::vector<BlockState>& blocks, const StepParams& p) {
  const Approach a = approach_of(c, blocks);
  const double approach = a.speed, mass = a.mass;
  const double depth = impact_depth(c, p);
  const double k = mass * (approach / depth) * (approach / depth);
  const double penalty = law_of(c, p).penalty;
  return k > penalty ? std::min(k, p.max_stiffness_ratio * penalty) : 0.0;
}

}  // namespace

void choose_contact_stiffness(const std::vector<ContactRecord>& contacts, std::vector<ContactTrial>& trials,
                              const std::vector<BlockState>& blocks, const StepParams& p) {
  if (!p.impact_stiffness) return;
  // Contacts that start the step closed; those that close during it are handled on closing
  // (update_contact_states), which most open contacts never do.
  // A record new this step that starts closed (found inside the band, or deeper: its approach
  // was not seen while open, e.g. two edges crossing at 15 m/s) is an impact as much as an open
  // contact that closes: without this it kept p and went beyond the penetration limit, and every
  // step after was cut to the smallest dt (paper-complex-barrier, docs/obstacles.md).
  for (size_t k = 0; k < contacts.size(); ++k) {
    const ContactHistory& h = contacts[k].history;
    // Only one found deep (a tenth of its penetration limit): a new record of a resting or sliding
    // block (a contact re-found on the next face) is shallow, and giving it an impact spring from
    // the block's tumbling made paper-complex's own run force 5,784 steps.
    const bool fresh = h.state != ContactState::Open && h.normal_force == 0 && h.stiffness == 0 &&
                       std::max(-contacts[k].geom.d0, h.found_depth) > 0.1 * penetration_limit(contacts[k], p);
    if ((h.state == ContactState::Open || fresh) && trials[k].state != ContactState::Open)
      trials[k].stiffness = impact_stiffness(contacts[k], blocks, p);
  }
}

double stiffen_struck_contacts(std::vector<ContactRecord>& contacts, std::vector<ContactTrial>& trials,
                               const std::vector<BlockState>& blocks, const StepParams& p) {
  if (!p.impact_stiffness) return 0.0;
  double loss = 0;
  for (size_t k = 0; k < contacts.size(); ++k) {
    ContactRecord& c = contacts[k];
    ContactTrial& t = trials[k];
    if (c.history.state == ContactState::Open || t.state == ContactState::Open) continue;
    // A deformable block takes part of the blow in its strains (its E L in series with the
    // spring): deformable pairs keep the spring they closed with, as before.
    const bool rigid_i = blocks[static_cast<size_t>(c.geom.block_i)].model != BlockModel::Deformable;
    const bool rigid_j = movable_partner(c.geom, blocks.size()) &&
                         blocks[static_cast<size_t>(c.geom.block_j)].model != BlockModel::Deformable;
    if (!rigid_i && !rigid_j) continue;
    const Approach a = approach_of(c, blocks);
    const double depth = impact_depth(c, p), delta = std::max(0.0, -c.geom.d0);
    const double penalty = law_of(c, p).penalty, k0 = t.stiffness > 0 ? t.stiffness : penalty;
    if (!(a.speed > 0) || delta + a.speed * std::sqrt(a.mass / k0) <= depth) continue;
    const double budget = std::max(depth - delta, 0.25 * depth);
    const double k1 = std::min(a.mass * (a.speed / budget) * (a.speed / budget), p.max_stiffness_ratio * penalty);
    if (!(k1 > k0)) continue;
    const double shift = delta * (1 - k0 / k1);  // k1 (delta - shift) = k0 delta: the force is kept
    loss += 0.5 * k0 * delta * delta * (1 - k0 / k1);
    c.geom.d0 += shift;
    c.history.found_depth += shift;
    t.stiffness = k1;
  }
  return loss;
}

StateUpdate update_contact_states(const std::vector<ContactRecord>& contacts, std::vector<ContactTrial>& trials,
                                  const std::vector<BlockState>& blocks, const Eigen::VectorXd& D,
                                  const std::vector<double>& reach, const StepParams& p) {
  StateUpdate out;
  for (double r : reach) out.max_displacement = std::max(out.max_displacement, r);
  const FrictionLaw run_law = friction_law(p);
  // Each contact on its own. Per chunk of contacts: its change count and deepest penetrations,
  // combined after (a sum of integers and maxima: the same in any order).
  struct Partial {
    int changes = 0;
    double max_pen = 0, pen_excess = 0;
  };
  std::array<Partial, kMaxChunks> part{};
  const long n = static_cast<long>(contacts.size());
  const int chunks = parallel_chunks(n, p.threads, kParallelMinContacts, [&](long begin, long end, int chunk) {
  int& changes = part[static_cast<size_t>(chunk)].changes;
  double& max_pen = part[static_cast<size_t>(chunk)].max_pen;
  double& pen_excess = part[static_cast<size_t>(chunk)].pen_excess;
  for (long kk = begin; kk < end; ++kk) {
    const size_t k = static_cast<size_t>(kk);
    const ContactRecord& c = contacts[k];
    ContactTrial& t = trials[k];
    const PairLaw pair = law_of(c, p);
    const FrictionLaw law = p.pair_law.empty() ? run_law : friction_law(p, pair);
    if (t.state == ContactState::Open) {
      // No point of a block moves further than its farthest vertex (the step map is affine), so
      // an open contact with d0 > reach_i + reach_j cannot close in this solve.
      const double r = reach[static_cast<size_t>(c.geom.block_i)] +
                       (movable_partner(c.geom, blocks.size()) ? reach[static_cast<size_t>(c.geom.block_j)] : 0.0);
      if (c.geom.d0 - r > 2 * contact_band(c, p)) continue;
    }
    const ContactEval ev = evaluate_contact(c, blocks, D);
    const double band = contact_band(c, p);
    // How deep it is against its limit; a redo follows when some contact is deeper than its own.
    auto deepest = [&](double d) {
      max_pen = std::max(max_pen, -d);
      if (p.max_penetration_ratio > 0) pen_excess = std::max(pen_excess, -d / penetration_limit(c, p));
    };
    if (t.state == ContactState::Open) {
      if (ev.d < -band) {  // it penetrates: close, locked with a fresh shear spring
        const ContactTrial was = t;
        t = ContactTrial{};
        t.damper = was.damper;
        t.normal_velocity = was.normal_velocity;
        t.state = ContactState::Locked;
        t.cohesion_lost = c.history.has_slid;
        if (c.history.state == ContactState::Open && p.impact_stiffness)
          t.stiffness = impact_stiffness(c, blocks, p);
        else
          t.stiffness = c.history.stiffness;
        t.normal_force = -normal_stiffness(t, pair) * ev.d + dashpot_force(c, t, normal_stiffness(t, pair), blocks, D, p);
        // With a dashpot, closed means pressing (-N / k < -band), as for staying closed below: a
        // contact let go by its dashpot while it still overlaps, moving apart, stays open.
        if (t.damper > 0 && -t.normal_force / normal_stiffness(t, pair) >= -band) {
          t = was;
          continue;
        }
        ++changes;
        deepest(ev.d);
      }
      continue;
    }
    // N = -k d, less the dashpot's pull (sim/contact_damping.h): d_force = -N / k.
    const double kn = normal_stiffness(t, pair), d_force = ev.d - dashpot_force(c, t, kn, blocks, D, p) / kn;
    if (d_force > band) {  // the spring (and dashpot) would pull: open
      const ContactTrial was = t;
      t = ContactTrial{};
      t.stiffness = was.stiffness;  // kept for the try; a contact that closes again in it is the same spring
      t.damper = was.damper;
      t.normal_velocity = was.normal_velocity;
      ++changes;
      continue;
    }
    const LawOutcome law_out = return_map(t, -kn * d_force, ev.shear, c.geom.area, law);
    if (!law_out.consistent) ++changes;
    t = law_out.next;
    deepest(ev.d);
  }
  });
  int changes = 0;
  double max_pen = 0, pen_excess = 0;
  for (int c = 0; c < chunks; ++c) {
    changes += part[static_cast<size_t>(c)].changes;
    max_pen = std::max(max_pen, part[static_cast<size_t>(c)].max_pen);
    pen_excess = std::max(pen_excess, part[static_cast<size_t>(c)].pen_excess);
  }
  out.changes = changes;
  out.max_penetration = max_pen;
  out.penetration_excess = pen_excess;
  return out;
}

void vertex_reach(const std::vector<BlockState>& blocks, const Eigen::VectorXd& D, std::vector<double>& reach,
                  int threads) {
  reach.assign(blocks.size(), 0.0);
  const int n = static_cast<int>(blocks.size());
  parallel_for(n, threads, kParallelMinBlocks, [&](long bi_) { const int bi = static_cast<int>(bi_);
    const size_t b = static_cast<size_t>(bi);
    const StepMap m = step_map(blocks[b].mass.centroid, block_D(D, static_cast<int>(b)));
    for (const Vec3& v : blocks[b].shape.vertices) reach[b] = std::max(reach[b], (m.apply(v) - v).norm());
  });
}

double max_vertex_displacement(const std::vector<BlockState>& blocks, const Eigen::VectorXd& D) {
  std::vector<double> reach;
  vertex_reach(blocks, D, reach);
  return reach.empty() ? 0.0 : *std::max_element(reach.begin(), reach.end());
}

namespace {
// The energy in a closed record's springs at the start of a step (J): 1/2 k d0^2 (its own
// spring, the pair's penalty if it has none yet) + 1/2 k_s |shear|^2.
double stored_spring_energy(const ContactRecord& c, const PairLaw& pair) {
  const ContactHistory& h = c.history;
  const double pen = std::max(-c.geom.d0, 0.0);
  return 0.5 * (h.stiffness > 0 ? h.stiffness : pair.penalty) * pen * pen + 0.5 * pair.shear_stiffness * h.shear.squaredNorm();
}
}  // namespace

double closed_spring_energy(const std::vector<ContactRecord>& contacts, const StepParams& p) {
  double e = 0;
  for (const ContactRecord& c : contacts)
    if (c.history.state != ContactState::Open) e += stored_spring_energy(c, law_of(c, p));
  return e;
}

double update_contact_history(std::vector<ContactRecord>& contacts, const std::vector<ContactTrial>& trials,
                              const std::vector<BlockState>& blocks, const Eigen::VectorXd& D,
                              const StepParams& p, double* spring_energy, double* integration_loss,
                              double* damping_work) {
  const FrictionLaw run_law = friction_law(p);
  double friction_work = 0, springs = 0, loss = 0, dashpots = 0;
  for (size_t k = 0; k < contacts.size(); ++k) {
    ContactRecord& c = contacts[k];
    const ContactTrial& t = trials[k];
    ContactHistory& h = c.history;
    const PairLaw pair = law_of(c, p);
    const FrictionLaw law = p.pair_law.empty() ? run_law : friction_law(p, pair);
    if (t.state == ContactState::Open) {  // no spring: nothing to evaluate
      // A spring closed at the start that is left out of the step's solve (it opened) releases
      // its stored energy without doing work: the all-or-nothing contact of the open-close loop.
      if (h.state != ContactState::Open) loss += stored_spring_energy(c, pair);
      const bool slid = h.has_slid;
      double found = h.found_depth;  // the geometry's overlap is still there
      // One let go by its dashpot while it overlaps has its spring at rest at that depth, like a
      // found one (contact/records.h): closing again there would make 1/2 k d^2 from nothing.
      if (t.damper > 0) found += std::max(0.0, -evaluate_contact(c, blocks, D).d);
      h = ContactHistory{};
      h.has_slid = slid;
      h.found_depth = found;
      continue;
    }
    const ContactEval ev = evaluate_contact(c, blocks, D);
    const double kn = normal_stiffness(t, pair);
    // A spring that was open at the start stored nothing across its gap d0 > 0.
    const double dn = ev.d - c.geom.d0, gap = h.state == ContactState::Open ? std::max(c.geom.d0, 0.0) : 0.0;
    loss += 0.5 * kn * (dn * dn - gap * gap);
    // The law at the accepted solution (consistent with the solve within the friction tolerance).
    // The dashpot's work on the step (dissipated; sim/contact_damping.h).
    double nd = 0;
    dashpots += dashpot_work(c, t, kn, blocks, D, p, &nd);
    const LawOutcome o = return_map(t, -kn * ev.d + nd, ev.shear, c.geom.area, law);
    const Vec3 s0 = h.state == ContactState::Open ? Vec3(Vec3::Zero()) : h.shear;
    // Work of the shear force on the tangential motion = change of the spring's energy + friction
    // (mu N times the plastic slip s_trial - s_new) + the time integration's 1/2 k_s |s_new - s0|^2.
    const Vec3 plastic = ev.shear - o.elastic_shear;
    friction_work += o.shear_force.norm() * plastic.norm();
    loss += 0.5 * pair.shear_stiffness * (o.elastic_shear - s0).squaredNorm();
    springs += 0.5 * kn * ev.d * ev.d + 0.5 * pair.shear_stiffness * o.elastic_shear.squaredNorm();
    h.state = o.next.state;
    h.has_slid = o.next.cohesion_lost;
    h.shear = o.elastic_shear;
    h.normal_force = o.next.normal_force;
    h.stiffness = t.stiffness;
  }
  if (spring_energy) *spring_energy += springs;
  if (integration_loss) *integration_loss += loss;
  if (damping_work) *damping_work += dashpots;
  return friction_work;
}

void move_blocks(std::vector<BlockState>& blocks, const std::vector<std::vector<TrackedPoint>*>& points,
                 const Eigen::VectorXd& D, int threads) {
  for (std::vector<TrackedPoint>* list : points) {  // points first: they use the old centroids
    if (!list) continue;
    for (TrackedPoint& tp : *list) {
      const BlockState& b = blocks[static_cast<size_t>(tp.block)];
      tp.current = step_map(b.mass.centroid, block_D(D, tp.block)).apply(tp.current);
    }
  }
  const int n = static_cast<int>(blocks.size());
  parallel_for(n, threads, kParallelMinBlocks, [&](long i_) { const int i = static_cast<int>(i_); apply_increment(blocks[static_cast<size_t>(i)], block_D(D, i));
  });
}

void update_blocks(std::vector<BlockState>& blocks, const std::vector<std::vector<TrackedPoint>*>& points,
                   const Eigen::VectorXd& D, double dt, double dynamic_ratio) {
  BlockUpdateScratch scratch;
  update_blocks(blocks, points, D, dt, dynamic_ratio, scratch, 1);
}

void update_blocks(std::vector<BlockState>& blocks, const std::vector<std::vector<TrackedPoint>*>& points,
                   const Eigen::VectorXd& D, double dt, double dynamic_ratio, BlockUpdateScratch& scratch,
                   int threads) {
  // The step's momentum balance is M_n (v1 - v0) = impulse, with M_n of the geometry at the start
  // of the step; its rotation rows hold the angular momentum about the centroid. Formulation 3.6
  // (v1 = 2 D / dt - v0, D_r = dt (w0 + w1) / 2 with both spins against the start inertia) keeps
  // the spin axis fixed in space while the inertia tensor turns with the block: a free block
  // spinning about a skew axis changed its angular momentum by 62 % in 2 s (1 x 2 x 3 m box).
  // Instead the rigid angular momentum L = I_n w1 the step ended with is carried across the move
  // (w1 := I_{n+1}^-1 L), and the rotation is the trapezoidal rule of that spin, D_r = dt (w0 +
  // I(D_r)^-1 L) / 2, solved by fixed point (it contracts by about |w| dt per iteration). With no
  // torque this keeps L exactly and the kinetic energy to second order (docs/departures.md).
  // Translation and strain rates are kept as solved; the strain rates' share of L is left out
  // (in a small block they alternate in sign from step to step).
  auto inertia = [](const BlockState& b) { return rotational_inertia(b.density, b.mass.second_moments); };
  Eigen::VectorXd& Dm = scratch.D;
  Dm = D;
  std::vector<Vec3>& momentum = scratch.momentum;
  std::vector<Vec12>& v1 = scratch.v1;
  momentum.resize(blocks.size());
  v1.resize(blocks.size());
  const int n = static_cast<int>(blocks.size());
  parallel_for(n, threads, kParallelMinBlocks, [&](long ii_) { const int ii = static_cast<int>(ii_);
    const size_t i = static_cast<size_t>(ii);
    const BlockState& b = blocks[i];
    v1[i] = (2.0 / dt) * block_D(D, static_cast<int>(i)) - b.velocity;  // formulation 3.6
    const Mat3 I0 = inertia(b);
    momentum[i] = I0 * v1[i].segment<3>(3);
    if (I0.determinant() <= 0) return;
    const Vec3 w0 = b.velocity.segment<3>(3);
    Vec3 r = Dm.segment<3>(12 * static_cast<long>(i) + 3);
    for (int it = 0; it < 4; ++it) {
      const Mat3 R = rotation_matrix(r);
      const Vec3 w1 = (R * I0 * R.transpose()).ldlt().solve(momentum[i]);
      r = 0.5 * dt * (w0 + w1);
    }
    Dm.segment<3>(12 * static_cast<long>(i) + 3) = r;
  });
  move_blocks(blocks, points, Dm, threads);
  parallel_for(n, threads, kParallelMinBlocks, [&](long ii_) { const int ii = static_cast<int>(ii_);
    const size_t i = static_cast<size_t>(ii);
    const Mat3 I = inertia(blocks[i]);
    if (I.determinant() > 0) v1[i].segment<3>(3) = I.ldlt().solve(momentum[i]);
    blocks[i].velocity = dynamic_ratio * v1[i];
  });
}

void add_settle_regularization(BlockSystem& sys, const std::vector<BlockState>& blocks,
                               const std::vector<double>& factor) {
  for (size_t i = 0; i < blocks.size(); ++i) {
    const BlockState& b = blocks[i];
    // Rigid rows only: the strains have the block's elasticity, and a stand-in there would only
    // slow the static steps of a small block (whose strain inertia is tiny against its springs).
    sys.diag[i].topLeftCorner<6, 6>() +=
        factor[i] * mass_matrix(b.density, b.mass.volume, b.mass.second_moments).topLeftCorner<6, 6>();
  }
}

void project_shear_history(std::vector<ContactRecord>& contacts) {
  for (ContactRecord& c : contacts) {
    const Vec3& n = c.geom.normal;
    c.history.shear -= n * n.dot(c.history.shear);
  }
}

}  // namespace dda
