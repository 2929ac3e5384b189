// Global block system K D = F (seed eq. 5) and its two solvers: CHOLMOD supernodal Cholesky with
// reused symbolic analysis, and matrix-free block-Jacobi preconditioned CG (formulation 3.6: inertia
// dominates the diagonal in dynamic runs, so CG converges in a few iterations). It is one concept:
// both solvers read the same block storage, its row index and its reduced layout (rigid blocks).
#include "solve/block_system.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>

#include "util/parallel.h"

namespace dda {

void BlockSystem::reset(int n) {
  nblocks = n;
  diag.assign(static_cast<size_t>(n), Mat12::Zero());
  rhs.assign(static_cast<size_t>(n), Vec12::Zero());
  off.clear();
  unknowns.clear();
}

void BlockSystem::add_pair(int i, int j, const PairTerms& t) {
  if (i < 0 || i >= nblocks || j >= nblocks)
    throw std::out_of_range("BlockSystem::add_pair: block " + std::to_string(i) + "-" +
                            std::to_string(j) + " out of range (" + std::to_string(nblocks) +
                            " blocks)");
  diag[static_cast<size_t>(i)] += t.Kii;
  rhs[static_cast<size_t>(i)] += t.Fi;
  if (j < 0) return;  // fixed terrain, D_j = 0 eliminated (formulation 4.6)
  if (i == j) {       // both sides on one block: K_ij + K_ji fold into the diagonal
    diag[static_cast<size_t>(i)] += t.Kjj + t.Kij + t.Kij.transpose();
    rhs[static_cast<size_t>(i)] += t.Fj;
    return;
  }
  diag[static_cast<size_t>(j)] += t.Kjj;
  rhs[static_cast<size_t>(j)] += t.Fj;
  add_off_diagonal(i, j, t.Kij);
}

void BlockSystem::add_off_diagonal(int i, int j, const Mat12& Kij) {
  // Contacts arrive grouped by block pair: fold consecutive ones into one block (fewer products).
  const int a = std::min(i, j), b = std::max(i, j);
  if (!off.empty() && off.back().i == a && off.back().j == b) {
    if (i < j) off.back().K += Kij;
    else off.back().K += Kij.transpose();
    return;
  }
  if (i < j)
    off.push_back({i, j, Kij});
  else
    off.push_back({j, i, Kij.transpose()});
}

namespace {

using Vec = Eigen::VectorXd;
using SpMat = Eigen::SparseMatrix<double>;  // column major, int indices

// Per block row b, the off-diagonal entries of the system that add to row b of K x, in the order
// of sys.off (entry k adds K_k x_j to row i and K_k^T x_i to row j): each row is then summed in
// the same order whatever the thread count. Rebuilt per solve into reused storage.
struct RowIndex {
  std::vector<int> start;  // per block, into entries
  std::vector<int> entries;  // 2 k + 0: row o.i of entry k; 2 k + 1: row o.j
  void build(const BlockSystem& sys) {
    const size_t n = static_cast<size_t>(sys.nblocks);
    start.assign(n + 1, 0);
    for (const auto& o : sys.off) {
      ++start[static_cast<size_t>(o.i) + 1];
      ++start[static_cast<size_t>(o.j) + 1];
    }
    for (size_t b = 0; b < n; ++b) start[b + 1] += start[b];
    entries.resize(2 * sys.off.size());
    std::vector<int>& fill = cursor;
    fill.assign(start.begin(), start.end() - 1);
    for (size_t k = 0; k < sys.off.size(); ++k) {  // increasing k: each row's list in entry order
      entries[static_cast<size_t>(fill[static_cast<size_t>(sys.off[k].i)]++)] = static_cast<int>(2 * k);
      entries[static_cast<size_t>(fill[static_cast<size_t>(sys.off[k].j)]++)] = static_cast<int>(2 * k + 1);
    }
  }
  std::vector<int> cursor;
};

// 12x12 products laid out by hand, with the sums of Eigen's coefficient-based (lazy) products in
// the same order (so the same bits; Eigen's own sent them through an out-of-line loop with
// run-time alignment checks): y = K x sums the columns left to right, K_r0 x_0 + K_r1 x_1 + ...;
// y += K^T x takes each column's dot product with x as Eigen's unrolled packet reduction does,
// pairs (2i, 2i+1) summed as (P0 + (P1 + P2)) + (P3 + (P4 + P5)), then the two lanes.
EIGEN_ALWAYS_INLINE Vec12 times(const Mat12& K, const double* x) {
  Vec12 acc = K.col(0) * x[0];
  for (int k = 1; k < 12; ++k) acc = K.col(k) * x[k] + acc;
  return acc;
}
EIGEN_ALWAYS_INLINE void add_times(Eigen::Ref<Vec12> y, const Mat12& K, const double* x) { y += times(K, x); }
EIGEN_ALWAYS_INLINE void add_transpose_times(Eigen::Ref<Vec12> y, const Mat12& K, const double* x) {
  using V2 = Eigen::Vector2d;
  const Eigen::Map<const Vec12> xv(x);
  for (int c = 0; c < 12; ++c) {
    const auto col = K.col(c);
    auto P = [&](int i) -> V2 { return col.segment<2>(2 * i).cwiseProduct(xv.segment<2>(2 * i)); };
    const V2 sum = (P(0) + (P(1) + P(2))) + (P(3) + (P(4) + P(5)));
    y(c) += sum(0) + sum(1);
  }
}

// Row by row: y_b = K_bb x_b, then the off-diagonal entries of row b in their order (as the
// serial loop over the entries adds them).
void block_multiply(const BlockSystem& sys, const RowIndex& rows, const Vec& x, Vec& y, int threads) {
  y.resize(12 * sys.nblocks);
  const int nb = sys.nblocks;
  parallel_for(nb, threads, kParallelMinBlocks, [&](long b_) { const int b = static_cast<int>(b_);
    auto yb = y.segment<12>(12 * b);
    yb = times(sys.diag[static_cast<size_t>(b)], x.data() + 12 * b);
    for (int q = rows.start[static_cast<size_t>(b)]; q < rows.start[static_cast<size_t>(b) + 1]; ++q) {
      const int e = rows.entries[static_cast<size_t>(q)];
      const auto& o = sys.off[static_cast<size_t>(e >> 1)];
      if ((e & 1) == 0)
        add_times(yb, o.K, x.data() + 12 * o.j);
      else
        add_transpose_times(yb, o.K, x.data() + 12 * o.i);
    }
  });
}

void block_multiply(const BlockSystem& sys, const Vec& x, Vec& y) {
  RowIndex rows;
  rows.build(sys);
  block_multiply(sys, rows, x, y, 1);
}

void rhs_vector(const BlockSystem& sys, Vec& F) {
  F.resize(12 * sys.nblocks);
  for (int b = 0; b < sys.nblocks; ++b) F.segment<12>(12 * b) = sys.rhs[static_cast<size_t>(b)];
}

// Where each block's unknowns sit in the solved vector when some block carries fewer than 12
// (BlockSystem::unknowns): n[b] of them from off[b].
struct Layout {
  std::vector<int> n, off;
  int total = 0;
  bool uniform6 = false;  // every block rigid: fixed-size 6x6 products
};

// The layout of a system with fewer unknowns somewhere; false (L untouched) if all carry 12.
bool reduced_layout(const BlockSystem& sys, Layout& L) {
  if (sys.unknowns.empty() || std::all_of(sys.unknowns.begin(), sys.unknowns.end(), [](int k) { return k == 12; }))
    return false;
  L.n.assign(sys.unknowns.begin(), sys.unknowns.end());
  L.off.resize(L.n.size());
  L.total = 0;
  for (size_t b = 0; b < L.n.size(); ++b) {
    L.off[b] = L.total;
    L.total += L.n[b];
  }
  L.uniform6 = std::all_of(L.n.begin(), L.n.end(), [](int k) { return k == 6; });
  return true;
}

// y = K x over the reduced unknowns: N = 6 when every block is rigid, else Dynamic.
template <int N>
void reduced_multiply_n(const BlockSystem& sys, const Layout& L, const Vec& x, Vec& y) {
  y.resize(L.total);
  for (size_t b = 0; b < L.n.size(); ++b) {
    const int n = L.n[b];
    if (n == 0) continue;
    y.segment<N>(L.off[b], n).noalias() = sys.diag[b].topLeftCorner<N, N>(n, n).lazyProduct(x.segment<N>(L.off[b], n));
  }
  for (const auto& o : sys.off) {
    const int ni = L.n[static_cast<size_t>(o.i)], nj = L.n[static_cast<size_t>(o.j)];
    if (ni == 0 || nj == 0) continue;
    const int oi = L.off[static_cast<size_t>(o.i)], oj = L.off[static_cast<size_t>(o.j)];
    y.segment<N>(oi, ni).noalias() += o.K.topLeftCorner<N, N>(ni, nj).lazyProduct(x.segment<N>(oj, nj));
    y.segment<N>(oj, nj).noalias() += o.K.topLeftCorner<N, N>(ni, nj).transpose().lazyProduct(x.segment<N>(oi, ni));
  }
}

// y = K x: all 12 unknowns per block (L null; rows by `rows`, on `threads`) or the reduced ones.
void multiply_any(const BlockSystem& sys, const Layout* L, const RowIndex& rows, const Vec& x, Vec& y, int threads) {
  if (!L) block_multiply(sys, rows, x, y, threads);
  else if (L->uniform6) reduced_multiply_n<6>(sys, *L, x, y);
  else reduced_multiply_n<Eigen::Dynamic>(sys, *L, x, y);
}

void reduced_rhs(const BlockSystem& sys, const Layout& L, Vec& F) {
  F.resize(L.total);
  for (size_t b = 0; b < L.n.size(); ++b) F.segment(L.off[b], L.n[b]) = sys.rhs[b].head(L.n[b]);
}

// D over all 12 unknowns of every block from the reduced solution (0 where a block has none).
void expand(const Layout& L, const Vec& x, Vec& D) {
  D.setZero(12 * static_cast<Eigen::Index>(L.n.size()));
  for (size_t b = 0; b < L.n.size(); ++b)
    D.segment(12 * static_cast<Eigen::Index>(b), L.n[b]) = x.segment(L.off[b], L.n[b]);
}

double relative_residual(const BlockSystem& sys, const Layout* L, const RowIndex& rows, const Vec& D, const Vec& F,
                         Vec& KD, int threads) {
  multiply_any(sys, L, rows, D, KD, threads);
  const double nf = F.norm();
  return nf > 0 ? (KD - F).norm() / nf : (KD - F).norm();
}

}  // namespace

struct Solver::Impl {
  SolverKind preferred;
  double tol;
  int max_it;
  int threads = 1;
  // Reused from solve to solve: the right-hand side, the CG vectors, the row index of K, the
  // reduced solution (when some block carries fewer than 12 unknowns).
  Vec F, r, z, p, Ap, KD, x_reduced;
  RowIndex rows;

  // CHOLMOD state: the block pattern of the current factor and the lower-triangle CSC matrix.
  Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> chol;
  bool analysed = false;
  int pattern_n = -1;
  std::vector<std::pair<int, int>> pattern;  // unique (i, j), i < j, sorted
  std::vector<int> pattern_unknowns;  // the layout's unknowns per block (empty: 12 each)
  SpMat A;
  Layout layout;  // of the current solve, when some block carries fewer than 12 unknowns

  // Block-Jacobi preconditioner: the inverse of each diagonal block (applied as one vectorised
  // 12x12 product per CG iteration) and the block it was made from, so that blocks that hardly
  // changed keep their inverse.
  std::vector<Mat12> pre_src, pre_inv;  // the block, its inverse
  std::vector<int> pre_n;  // the unknowns each inverse was made for (its top-left n x n corner)
  bool pre_ok = false;

  // Builds or refills A from sys (over the unknowns of L, or all 12 per block); returns true when
  // the block pattern is the cached one.
  bool assemble(const BlockSystem& sys, const Layout* L) {
    const int n = sys.nblocks;
    // Sum entries that share (i, j); order them by (i, j).
    std::vector<int> idx(sys.off.size());
    std::iota(idx.begin(), idx.end(), 0);
    auto key = [&sys](int k) {
      const auto& o = sys.off[static_cast<size_t>(k)];
      return std::make_pair(std::min(o.i, o.j), std::max(o.i, o.j));
    };
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return key(a) < key(b); });
    std::vector<std::pair<int, int>> pat;
    std::vector<Mat12> sum;  // K_ij of each unique pair, i < j
    std::vector<Mat12> diag_extra(static_cast<size_t>(n), Mat12::Zero());
    for (int k : idx) {
      const auto& o = sys.off[static_cast<size_t>(k)];
      if (o.i == o.j) {  // K_ii and K_ii^T both land on the diagonal
        diag_extra[static_cast<size_t>(o.i)] += o.K + o.K.transpose();
        continue;
      }
      const Mat12 K = o.i < o.j ? o.K : Mat12(o.K.transpose());
      if (!pat.empty() && pat.back() == key(k)) {
        sum.back() += K;
      } else {
        pat.push_back(key(k));
        sum.push_back(K);
      }
    }
    auto sz = [L](int b) { return L ? L->n[static_cast<size_t>(b)] : 12; };
    auto at = [L](int b) { return L ? L->off[static_cast<size_t>(b)] : 12 * b; };
    const bool same = analysed && n == pattern_n && pat == pattern &&
                      (L ? L->n == pattern_unknowns : pattern_unknowns.empty());

    // Per block column b: its off-diagonal partners j > b in increasing order.
    std::vector<int> first(static_cast<size_t>(n) + 1, 0);
    for (const auto& p : pat) ++first[static_cast<size_t>(p.first) + 1];
    for (int b = 0; b < n; ++b) first[static_cast<size_t>(b) + 1] += first[static_cast<size_t>(b)];

    const Eigen::Index N = L ? L->total : 12 * static_cast<Eigen::Index>(n);
    if (!same) {
      // Lower triangle: column at(b)+a holds rows at(b)+a..at(b)+sz(b)-1, then sz(j) rows of
      // each partner j (with 12 unknowns each: 78 + 144 per pair).
      Eigen::Index nnz = 0;
      for (int b = 0; b < n; ++b) nnz += sz(b) * (sz(b) + 1) / 2;
      for (const auto& p : pat) nnz += static_cast<Eigen::Index>(sz(p.first)) * sz(p.second);
      A.resize(N, N);
      A.resizeNonZeros(nnz);
      int* outer = A.outerIndexPtr();
      int* inner = A.innerIndexPtr();
      Eigen::Index pos = 0;
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < sz(b); ++a) {
          outer[at(b) + a] = static_cast<int>(pos);
          for (int r = a; r < sz(b); ++r) inner[pos++] = at(b) + r;
          for (int q = first[static_cast<size_t>(b)]; q < first[static_cast<size_t>(b) + 1]; ++q) {
            const int j = pat[static_cast<size_t>(q)].second;
            for (int r = 0; r < sz(j); ++r) inner[pos++] = at(j) + r;
          }
        }
      outer[N] = static_cast<int>(pos);
      pattern = pat;
      pattern_n = n;
      if (L) pattern_unknowns = L->n;
      else pattern_unknowns.clear();
    }
    double* val = A.valuePtr();
    Eigen::Index pos = 0;
    for (int b = 0; b < n; ++b) {
      const Mat12 Kd = sys.diag[static_cast<size_t>(b)] + diag_extra[static_cast<size_t>(b)];
      for (int a = 0; a < sz(b); ++a) {
        for (int r = a; r < sz(b); ++r) val[pos++] = Kd(r, a);
        for (int q = first[static_cast<size_t>(b)]; q < first[static_cast<size_t>(b) + 1]; ++q) {
          const Mat12& K = sum[static_cast<size_t>(q)];  // K_bj; entry (at(j)+r, at(b)+a) = K_bj(a, r)
          const int j = pat[static_cast<size_t>(q)].second;
          for (int r = 0; r < sz(j); ++r) val[pos++] = K(a, r);
        }
      }
    }
    return same;
  }

  Vec solve_cholmod(const BlockSystem& sys, const Vec& F, SolveStats& st, const Layout* L) {
    const bool same = assemble(sys, L);
    chol.cholmod().print = 0;  // the failure is reported by the exception below
    if (!same) {
      chol.analyzePattern(A);
      analysed = true;
    }
    chol.factorize(A);
    st.used = SolverKind::Cholmod;
    st.symbolic_reused = same;
    if (chol.info() != Eigen::Success) {
      analysed = false;  // leave no half-usable factor behind
      throw std::runtime_error(std::string("block system: matrix is not positive definite (CHOLMOD") +
                               (st.fell_back ? ", after block-Jacobi CG fell back)" : ")"));
    }
    Vec D = chol.solve(F);
    st.residual = relative_residual(sys, L, rows, D, F, KD, threads);
    return D;
  }

  // Inverts every diagonal block by LLT; false if one is not SPD. A block keeps its inverse while
  // it differs from the block the inverse was made from by at most kReuse in Jacobi scale,
  // |dK_ab| <= kReuse sqrt(K_aa K_bb) (CG converges to the same tolerance with a preconditioner
  // that close, in a few more iterations at most); `exact` asks for bitwise-equal blocks, for when
  // the preconditioner is the solve itself (no off-diagonal).
  // In a DDA step the inertia 2M/dt^2 dominates each block (about 1e4 times one contact spring),
  // so the blocks change by ~1e-4 from one step to the next and were refactored every step.
  static constexpr double kReuse = 1e-3;
  static bool close_in_jacobi_scale(const Mat12& old_block, const Mat12& block, int n = 12) {
    const Vec12 d = block.diagonal().cwiseAbs().cwiseSqrt();
    for (int a = 0; a < n; ++a)
      for (int c = 0; c < n; ++c)
        if (std::abs(old_block(c, a) - block(c, a)) > kReuse * d[a] * d[c]) return false;
    return true;
  }
  static bool invert(const Mat12& block, Mat12& inverse, int n = 12) {
    if (n == 6) {  // a rigid block: the inverse of its 6 x 6 corner, in the top-left of `inverse`
      const Eigen::LLT<Mat6> llt(block.topLeftCorner<6, 6>());
      if (llt.info() != Eigen::Success) return false;
      inverse.setZero();
      inverse.topLeftCorner<6, 6>() = llt.solve(Mat6::Identity());
      return true;
    }
    if (n == 0) {  // a fixed block has no unknowns
      inverse.setZero();
      return true;
    }
    const Eigen::LLT<Mat12> llt(block);
    if (llt.info() != Eigen::Success) return false;
    inverse = llt.solve(Mat12::Identity());
    return true;
  }
  bool prepare_preconditioner(const BlockSystem& sys, SolveStats& st, bool exact) {
    const size_t n = static_cast<size_t>(sys.nblocks);
    if (pre_src.size() != n) {
      pre_src.assign(n, Mat12::Zero());
      pre_inv.assign(n, Mat12::Zero());
      pre_n.assign(n, 12);
      pre_ok = false;
    }
    // Each block on its own; the flags only ever go one way, the same in any order.
    std::atomic<bool> all_reused{pre_ok}, failed{false};
    const bool was_ok = pre_ok;
    parallel_for(static_cast<long>(n), threads, kParallelMinBlocks, [&](long bi) {
      const size_t b = static_cast<size_t>(bi);
      const int nb = sys.block_unknowns(static_cast<int>(b));
      if (was_ok && pre_n[b] == nb) {
        if (std::memcmp(pre_src[b].data(), sys.diag[b].data(), sizeof(Mat12)) == 0) return;
        if (!exact && close_in_jacobi_scale(pre_src[b], sys.diag[b], nb)) return;
      }
      all_reused.store(false, std::memory_order_relaxed);
      pre_src[b] = sys.diag[b];
      pre_n[b] = nb;
      if (!invert(pre_src[b], pre_inv[b], nb)) failed.store(true, std::memory_order_relaxed);
    });
    if (failed) {
      pre_ok = false;  // refactor everything next time
      return false;
    }
    // pre_ok stays false until one full pass succeeded (blocks not compared before are factored).
    pre_ok = true;
    st.preconditioner_reused = all_reused;
    return true;
  }

  void apply_pre(const Vec& r, Vec& z, const Layout* L) const {
    if (L) {
      z.resize(r.size());
      for (size_t b = 0; b < pre_inv.size(); ++b) {
        const int n = L->n[b], o = L->off[b];
        if (L->uniform6)
          z.segment<6>(o).noalias() = pre_inv[b].topLeftCorner<6, 6>().lazyProduct(r.segment<6>(o));
        else if (n > 0)
          z.segment(o, n).noalias() = pre_inv[b].topLeftCorner(n, n).lazyProduct(r.segment(o, n));
      }
      return;
    }
    z.resize(r.size());
    const int nb = static_cast<int>(pre_inv.size());
    parallel_for(nb, threads, kParallelMinBlocks, [&](long b_) {
      const Eigen::Index o = 12 * static_cast<Eigen::Index>(b_);
      z.segment<12>(o) = times(pre_inv[static_cast<size_t>(b_)], r.data() + o);
    });
  }

  // Block-Jacobi PCG from D = 0. Returns false (stall or non-SPD) so the caller can fall back.
  bool solve_cg(const BlockSystem& sys, const Vec& F, Vec& x, SolveStats& st, const Layout* L) {
    st.used = SolverKind::BlockJacobiCG;
    st.cg_iterations = 0;
    const Eigen::Index N = F.size();
    x.setZero(N);
    const double nf = F.norm();
    if (nf == 0) {
      st.residual = 0;
      return true;
    }
    if (!prepare_preconditioner(sys, st, sys.off.empty())) return false;
    if (sys.off.empty()) {  // block diagonal: the preconditioner is the exact inverse
      apply_pre(F, x, L);
      st.block_diagonal = true;
      st.residual = relative_residual(sys, L, rows, x, F, KD, threads);
      return true;
    }
    r = F;
    apply_pre(r, z, L);
    p = z;
    double rz = r.dot(z);
    for (int it = 1; it <= max_it; ++it) {
      multiply_any(sys, L, rows, p, Ap, threads);
      const double pAp = p.dot(Ap);
      if (!(pAp > 0) || !(rz > 0)) return false;  // not SPD (or NaN)
      const double alpha = rz / pAp;
      x.noalias() += alpha * p;
      r.noalias() -= alpha * Ap;
      st.cg_iterations = it;
      if (r.norm() <= tol * nf) {
        st.residual = relative_residual(sys, L, rows, x, F, KD, threads);
        // the recursive residual can drift from the true one on ill-conditioned systems
        return st.residual <= 100 * tol;
      }
      apply_pre(r, z, L);
      const double rz_new = r.dot(z);
      p = z + (rz_new / rz) * p;  // elementwise: no temporary
      rz = rz_new;
    }
    return false;  // stalled
  }
};

Solver::Solver(SolverKind preferred, double cg_tolerance, int cg_max_iterations)
    : impl_(std::make_unique<Impl>()) {
  impl_->preferred = preferred;
  impl_->tol = cg_tolerance;
  impl_->max_it = cg_max_iterations;
}

Solver::~Solver() = default;

Eigen::VectorXd Solver::multiply(const BlockSystem& sys, const Eigen::VectorXd& x) {
  Vec y;
  block_multiply(sys, x, y);
  return y;
}

SolverMemory Solver::memory() const {
  SolverMemory m;
  m.valid = impl_->pre_ok;
  if (m.valid) m.blocks = impl_->pre_src;
  return m;
}

void Solver::restore(const SolverMemory& m) {
  impl_->pre_src = m.blocks;
  impl_->pre_inv.assign(m.blocks.size(), Mat12::Zero());
  // Inverted over all 12 unknowns; a block with fewer is inverted again from its corner at the
  // next solve (prepare_preconditioner), as the uninterrupted run inverted it.
  impl_->pre_n.assign(m.blocks.size(), 12);
  impl_->pre_ok = m.valid;
  for (size_t b = 0; b < m.blocks.size() && impl_->pre_ok; ++b)
    impl_->pre_ok = Impl::invert(m.blocks[b], impl_->pre_inv[b]);
}

void Solver::set_threads(int threads) { impl_->threads = std::max(1, threads); }

Eigen::VectorXd Solver::solve(const BlockSystem& sys, SolveStats* stats) {
  Vec D;
  solve(sys, D, stats);
  return D;
}

void Solver::solve(const BlockSystem& sys, Eigen::VectorXd& D, SolveStats* stats) {
  SolveStats st;
  Impl& m = *impl_;
  // Some block carries fewer than 12 unknowns: solve over the reduced ones, then expand.
  const Layout* L = reduced_layout(sys, m.layout) ? &m.layout : nullptr;
  if (L) reduced_rhs(sys, *L, m.F);
  else rhs_vector(sys, m.F);
  const Vec& F = m.F;
  if (sys.nblocks == 0 || (L && L->total == 0)) {  // nothing moves
    if (L) expand(*L, F, D);
    else D.resize(0);
    if (stats) *stats = st;
    return;
  }
  if (!L) m.rows.build(sys);
  Vec& x = L ? m.x_reduced : D;
  // CG whenever it is asked for, and for block-diagonal systems (one 12x12 solve per block).
  bool solved = false;
  if (m.preferred == SolverKind::BlockJacobiCG || sys.off.empty()) {
    solved = m.solve_cg(sys, F, x, st, L);
    if (!solved) {
      st.fell_back = m.preferred == SolverKind::BlockJacobiCG;
      st.block_diagonal = false;
    }
  }
  if (!solved) x = m.solve_cholmod(sys, F, st, L);
  if (L) expand(*L, x, D);
  if (stats) *stats = st;
}

}  // namespace dda
