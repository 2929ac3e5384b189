#pragma once
// The global system K D = F of seed eq. (5): sparse, symmetric, 12x12 blocks.
// Assembled from per-block diagonal blocks and per-contact off-diagonal blocks, then solved by
// CHOLMOD (supernodal, symbolic analysis reused while the pattern is unchanged) or by
// block-Jacobi preconditioned CG (dynamic runs, where inertia dominates the diagonal).
#include <Eigen/Dense>
#include <memory>
#include <utility>
#include <vector>

#include "assembly/terms.h"

namespace dda {

struct BlockSystem {
  int nblocks = 0;
  std::vector<Mat12> diag;  // K_ii
  std::vector<Vec12> rhs;   // F_i
  /// Off-diagonal K_ij for i < j (K_ji = K_ij^T is implied). Several entries may share (i, j).
  struct OffDiag { int i, j; Mat12 K; };
  std::vector<OffDiag> off;
  /// Unknowns of each block (12 deformable, 6 rigid, 0 fixed: model/dofs.h); empty = 12 for
  /// every block. A block with fewer keeps the leading ones: the solve uses the top-left corners
  /// of its K_ii and K_ij and the head of F_i, and its other unknowns are 0 in D (the constraint
  /// D_k = 0 eliminated), so the global system has n_i n_j entries per pair instead of 144.
  std::vector<int> unknowns;
  int block_unknowns(int b) const { return unknowns.empty() ? 12 : unknowns[static_cast<size_t>(b)]; }

  void reset(int n);  // n blocks, all zero, 12 unknowns each
  /// Adds a contact's terms; j < 0 means the fixed terrain (only Kii, Fi kept).
  void add_pair(int i, int j, const PairTerms& t);
  /// Adds K_ij (i != j, both >= 0; stored as (min, max), transposed if i > j), folding it into the
  /// last entry when that has the same pair.
  void add_off_diagonal(int i, int j, const Mat12& Kij);
};

enum class SolverKind { Cholmod, BlockJacobiCG };

struct SolveStats {
  SolverKind used = SolverKind::Cholmod;
  int cg_iterations = 0;
  bool symbolic_reused = false;
  double residual = 0;  // relative residual |K D - F| / |F|
  bool fell_back = false;               // CG was asked for but stalled or met a non-SPD matrix
  bool preconditioner_reused = false;   // block-Jacobi inverses all kept: diagonal blocks within 0.1 %
  bool block_diagonal = false;          // no off-diagonal blocks: each 12x12 solved directly
};

/// What a solve depends on besides its system: the diagonal blocks the block-Jacobi
/// preconditioner's inverses were made from (an inverse is kept while its block changes little,
/// so CG's iterates depend on them). A run restarted from a checkpoint restores it, so that its
/// solves are bit-identical to the uninterrupted run's (run/checkpoint.h).
struct SolverMemory {
  bool valid = false;                  // the inverses of `blocks` are in use
  std::vector<Mat12> blocks;           // per block: the K_ii its inverse was made from
};

/// Keeps factorisation state between calls so CHOLMOD's symbolic analysis and the block-Jacobi
/// preconditioner can be reused.
class Solver {
 public:
  explicit Solver(SolverKind preferred = SolverKind::Cholmod, double cg_tolerance = 1e-12,
                  int cg_max_iterations = 200);
  ~Solver();
  /// Solves and returns D (12 * nblocks; the unknowns a block does not carry are 0). Falls back to CHOLMOD when CG stalls or the matrix is
  /// not SPD. A system without off-diagonal blocks is solved block by block (either kind).
  /// CHOLMOD's symbolic analysis is reused while the set of (i, j) block pairs is unchanged; the
  /// block-Jacobi preconditioner keeps the inverse of every diagonal block that changed by at
  /// most 1e-3 in Jacobi scale since it was made (bitwise unchanged when the preconditioner is the
  /// solve itself, a system without off-diagonal blocks) and refactors only the others. Throws std::runtime_error if the
  /// matrix is not positive definite (a DDA matrix always is: inertia is SPD, the rest PSD).
  Eigen::VectorXd solve(const BlockSystem& sys, SolveStats* stats = nullptr);
  /// The same into D (resized; its storage and the solver's CG vectors are reused, so a CG or
  /// block-diagonal solve allocates nothing once sizes are steady; CHOLMOD allocates inside).
  void solve(const BlockSystem& sys, Eigen::VectorXd& D, SolveStats* stats = nullptr);
  /// Threads of the CG products and the preconditioner (per block row, each row summed in the
  /// order of the system's entries: the same D for any count). Default 1.
  void set_threads(int threads);
  /// The preconditioner's memory, and its restoration (the inverses are recomputed from the
  /// blocks, bit-identically). CHOLMOD's symbolic analysis needs no restoring: it is redone from
  /// the same pattern with the same result.
  SolverMemory memory() const;
  void restore(const SolverMemory& memory);
  /// y = K x using the block structure (no sparse matrix), over all 12 unknowns of every block.
  static Eigen::VectorXd multiply(const BlockSystem& sys, const Eigen::VectorXd& x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dda
