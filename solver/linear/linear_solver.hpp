#pragma once
/// One interface over the linear solvers used for the Newton systems J dU = -R:
///  - `umfpack`: UMFPACK multifrontal LU (symbolic analysis once per pattern, numeric
///    factorization per refactorization) — T. A. Davis, ACM TOMS 30(2), 2004;
///  - `klu`: KLU left-looking LU with BTF + AMD (klu_analyze once, klu_factor first, then
///    klu_refactor with the same pivots) — Davis & Palamadai Natarajan, ACM TOMS 37(3), 2010;
///  - `ilu0`: block incomplete LU with zero fill on the pattern of A (Saad, "Iterative
///    Methods for Sparse Linear Systems", 2nd ed., §10.3), a cheap preconditioner for GMRES.
/// All three are exact solvers of their factorization: M x = b with M = A for the direct
/// ones and M = L U (block ILU(0)) for `ilu0`.
#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/linear/block_sparse_matrix.hpp"

namespace linalg {

/// Error from a linear solver; `what()` names the solver, the call and the library status
/// (e.g. "UMFPACK umfpack_dl_numeric: UMFPACK_WARNING_singular_matrix").
class LinearSolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A LinearSolverError from a lack of resources (the factorization ran out of memory, or the
/// problem exceeds the library's index range): the same matrix at another CFL or time step will
/// not fit either, so callers stop instead of retrying.
class LinearSolverResourceError : public LinearSolverError {
 public:
  using LinearSolverError::LinearSolverError;
};

/// Figures of the last factorization (for logs and benchmarks).
struct FactorStats {
  double nnz_factors = 0;    ///< stored nonzeros of L + U (scalar)
  int n_factorizations = 0;  ///< numeric factorizations since analyze()
  int n_analyses = 0;        ///< symbolic analyses since construction
  /// Pivots taken off the diagonal in the last numeric factorization (UMFPACK; 0 for the
  /// others). Each one departs from the fill the symbolic analysis planned for.
  double offdiag_pivots = 0;
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  /// Symbolic analysis (ordering) for the pattern of A. Call once per pattern.
  virtual void analyze(const BlockSparseMatrix& A) = 0;
  /// Numeric factorization of A (same pattern as analysed; the values may change between
  /// calls). Throws LinearSolverError when A is singular or the pattern differs.
  virtual void factorize(const BlockSparseMatrix& A) = 0;
  /// x = M^{-1} b, vectors of length A.n_scalar(); b and x must not alias.
  virtual void solve(const double* b, double* x) = 0;
  /// Name as used in the configuration ("umfpack", "klu", "ilu0").
  virtual std::string name() const = 0;
  virtual FactorStats stats() const = 0;
};

/// Parameters of the solvers that have any (the others ignore them).
struct LinearSolverOptions {
  int schwarz_parts = 2;    ///< `schwarz`: number of subdomains (a power of two)
  int schwarz_overlap = 2;  ///< `schwarz`: layers of neighbour cells added to each subdomain
};

/// Names accepted by make_linear_solver.
const std::vector<std::string>& linear_solver_names();
/// Factory by name; throws std::invalid_argument listing the allowed names.
std::unique_ptr<LinearSolver> make_linear_solver(const std::string& name,
                                                 const LinearSolverOptions& options = {});

/// UMFPACK (real, 32-bit indices). Iterative refinement is off by default (the solve is a
/// preconditioner or followed by a Newton update); `refinement_steps` > 0 enables it.
/// The fill-reducing column ordering is METIS nested dissection by default: on the cell graph
/// of the 20,756-cell peer mesh one solve takes 29-42 ms against 54-73 ms with UMFPACK's own
/// AMD/COLAMD choice, and a factorization 1.0 s against 1.3 s (tests/bench/bench_linalg.cpp).
/// A diagonal entry is taken as the pivot when it is at least kSymmetricPivotTolerance of the
/// largest entry of its column (UMFPACK's default 1e-3). At the large pseudo-time CFL of a steady
/// solve the first-order Jacobian's diagonal entries are weak: with 1e-3 the NACA 0012 225x65
/// solve at alpha = 10 deg ended with about 1,350 off-diagonal pivots per factorization, 21.5 M
/// factor nonzeros instead of the planned 15.1 M and 1.33 s per factorization instead of
/// 0.77 s; with 1e-8 none, and the same GMRES counts (docs/verification-steady.md, section 3).
class UmfpackSolver final : public LinearSolver {
 public:
  static constexpr double kSymmetricPivotTolerance = 1e-8;
  enum class Ordering { metis, amd };
  explicit UmfpackSolver(int refinement_steps = 0, Ordering ordering = Ordering::metis,
                         double symmetric_pivot_tolerance = kSymmetricPivotTolerance);
  ~UmfpackSolver() override;
  UmfpackSolver(const UmfpackSolver&) = delete;
  UmfpackSolver& operator=(const UmfpackSolver&) = delete;
  void analyze(const BlockSparseMatrix& A) override;
  void factorize(const BlockSparseMatrix& A) override;
  void solve(const double* b, double* x) override;
  std::string name() const override { return "umfpack"; }
  FactorStats stats() const override { return m_stats; }
  /// The column ordering UMFPACK reports it used in the last analyze() ("metis", "amd",
  /// "colamd", "given", "none", or "" before any analysis).
  std::string ordering_used() const;
  /// "symmetric" or "unsymmetric": UMFPACK's strategy in the last analyze() ("" before any).
  std::string strategy_used() const;

 private:
  void free_numeric();
  void free_symbolic();
  /// The pattern with 64-bit indices for UMFPACK's dl interface. The di interface (32-bit
  /// integers, also for its memory counts) failed the first factorization of the NACA 0012
  /// 225x65 grid split twice (229,376 cells, 1.15 M unknowns) with UMFPACK_ERROR_out_of_memory
  /// while 19 GB were free; the dl one factors it in about 8 GB.
  CscMap64 m_csc;
  void* m_symbolic = nullptr;
  void* m_numeric = nullptr;
  std::vector<double> m_control;
  std::vector<double> m_info;
  FactorStats m_stats;
};

/// KLU (real, 32-bit indices). The first factorization after analyze() pivots
/// (klu_factor); later ones reuse the pivot sequence (klu_refactor) and fall back to a full
/// klu_factor when the cheap condition estimate klu_rcond (min/max |diag U|) drops below
/// `min_rcond` (stale pivots).
class KluSolver final : public LinearSolver {
 public:
  explicit KluSolver(double min_rcond = 1e-12);
  ~KluSolver() override;
  KluSolver(const KluSolver&) = delete;
  KluSolver& operator=(const KluSolver&) = delete;
  void analyze(const BlockSparseMatrix& A) override;
  void factorize(const BlockSparseMatrix& A) override;
  void solve(const double* b, double* x) override;
  std::string name() const override { return "klu"; }
  FactorStats stats() const override { return m_stats; }
  /// Number of factorizations that re-pivoted with klu_factor (the first one included).
  int n_full_factorizations() const { return m_full; }

 private:
  void release();
  struct Impl;
  std::unique_ptr<Impl> m_impl;
  CscMap m_csc;
  double m_min_rcond;
  int m_full = 0;
  FactorStats m_stats;
};

/// Block ILU(0) on the pattern of A, natural (cell) order. The update list
/// (s_kj, s_ij) per lower slot s_ik is computed once in analyze(); factorize() runs it serially
/// (deterministic) and stores the inverse diagonal blocks.
class BlockIlu0 final : public LinearSolver {
 public:
  void analyze(const BlockSparseMatrix& A) override;
  void factorize(const BlockSparseMatrix& A) override;
  void solve(const double* b, double* x) override;
  std::string name() const override { return "ilu0"; }
  FactorStats stats() const override { return m_stats; }

 private:
  int m_n = 0, m_b = 0;
  std::uint64_t m_pattern_id = 0;
  std::vector<int> m_row_ptr, m_col;
  /// For a lower slot s = (i, k), k < i: updates m_upd[m_upd_ptr[s] .. m_upd_ptr[s+1]) as
  /// (s_kj, s_ij) pairs for every j > k present in both rows; empty for other slots.
  std::vector<int> m_upd_ptr;
  std::vector<std::array<int, 2>> m_upd;
  std::vector<double> m_lu;    ///< factor values, pattern of A
  std::vector<double> m_dinv;  ///< inverse diagonal blocks, b*b per row
  std::vector<double> m_tmp;
  FactorStats m_stats;
};

/// Restricted additive Schwarz (RAS, Cai & Sarkis 1999) over `parts` subdomains of the cell
/// graph, each overlapped by `overlap` layers of neighbour cells and factored exactly by
/// UMFPACK; the subdomains are factored and solved concurrently on OpenMP threads (at most
/// one per subdomain). The cells are split by recursive node bisection (CHOLMOD's
/// cholmod_bisect, METIS underneath). Each cell takes its value from the one subdomain that
/// owns it, so the result does not depend on the thread count. M differs from A: an
/// approximation whose quality falls with the number of parts and rises with the overlap.
class SchwarzUmfpack final : public LinearSolver {
 public:
  explicit SchwarzUmfpack(int parts = 2, int overlap = 2);
  ~SchwarzUmfpack() override;
  SchwarzUmfpack(const SchwarzUmfpack&) = delete;
  SchwarzUmfpack& operator=(const SchwarzUmfpack&) = delete;
  void analyze(const BlockSparseMatrix& A) override;
  void factorize(const BlockSparseMatrix& A) override;
  void solve(const double* b, double* x) override;
  std::string name() const override { return "schwarz"; }
  FactorStats stats() const override { return m_stats; }
  /// Cells per subdomain after analyze(): owned only, or with the overlap layers.
  std::vector<int> subdomain_sizes(bool with_overlap) const;
  /// Subdomain that owns each cell (after analyze()).
  const std::vector<int>& owner() const { return m_owner; }
  /// Stored nonzeros of each subdomain's factors, and the ordering UMFPACK used for it.
  std::vector<double> subdomain_factor_nnz() const;
  std::vector<std::string> subdomain_orderings() const;

 private:
  struct Sub {
    std::vector<int> cells;  ///< global cells, the n_owned owned ones first
    int n_owned = 0;
    BlockSparseMatrix A;        ///< R_k A R_k^T
    std::vector<int> slot_map;  ///< local slot -> slot of the global matrix
    std::vector<double> b, x;   ///< local work vectors
    std::unique_ptr<UmfpackSolver> lu;
  };
  template <class F>
  void run_parallel(F&& f);
  int m_parts, m_overlap;
  int m_n = 0, m_b = 0;
  std::uint64_t m_pattern_id = 0;
  std::vector<int> m_owner;
  std::vector<Sub> m_sub;
  FactorStats m_stats;
};

}  // namespace linalg
