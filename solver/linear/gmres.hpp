#pragma once
/// Restarted, right-preconditioned GMRES(m) with modified Gram-Schmidt and Givens rotations
/// (Saad & Schultz, SIAM J. Sci. Stat. Comput. 7(3):856-869, 1986; Saad, "Iterative Methods
/// for Sparse Linear Systems", 2nd ed., Alg. 9.5).
///
/// Solves A x = b as A M^{-1} u = b, x = M^{-1} u, so the Arnoldi residual estimate is the
/// true (unpreconditioned) residual norm ||b - A x||_2. Stops when that norm is at most
/// max(rel_tol * ||b - A x0||_2, abs_tol) or after max_iterations inner iterations; the true
/// residual is recomputed at every restart and at exit. The workspace (Krylov basis of
/// m + 1 vectors, Hessenberg matrix) is allocated on the first call and reused; later calls
/// with the same size and restart do not allocate. Serial dot products: deterministic.
#include <functional>
#include <vector>

#include "solver/linear/block_sparse_matrix.hpp"
#include "solver/linear/linear_solver.hpp"

namespace linalg {

/// y = A x for vectors of the operator's size (x, y must not alias).
using LinearOperator = std::function<void(const double* x, double* y)>;

/// Adapter: the assembled matrix as an operator (A must outlive the returned function).
LinearOperator matrix_operator(const BlockSparseMatrix& A);

struct GmresOptions {
  int restart = 30;          ///< Krylov dimension m per cycle (>= 1)
  int max_iterations = 200;  ///< total inner iterations (>= 1)
  double rel_tol = 1e-8;     ///< relative to the initial residual norm
  double abs_tol = 1e-14;    ///< absolute floor on the residual norm
};

struct GmresResult {
  int iterations = 0;             ///< inner iterations (operator applications in Arnoldi)
  int restarts = 0;               ///< completed restart cycles
  double initial_residual = 0.0;  ///< ||b - A x0||
  double final_residual = 0.0;    ///< ||b - A x|| recomputed at exit
  bool converged = false;
};

class Gmres {
 public:
  /// Throws std::invalid_argument for restart < 1, max_iterations < 1 or negative tolerances.
  explicit Gmres(GmresOptions options = {});
  const GmresOptions& options() const { return m_opt; }
  /// Relative tolerance of the following solves (the forcing term of an inexact Newton).
  void set_relative_tolerance(double rel_tol) { m_opt.rel_tol = rel_tol; }
  /// Inner-iteration limit of the following solves (>= 1).
  void set_max_iterations(int max_iterations) { m_opt.max_iterations = max_iterations; }
  /// The true residual b - A x at the exit of the last solve (n entries; recomputed there).
  const double* last_residual() const { return m_r.data(); }

  /// Solve A x = b with n unknowns. `x` holds the initial guess on entry and the solution
  /// on exit. `M` (may be null = identity) must already be factorized; M->solve is applied
  /// once per inner iteration plus once per cycle to form x.
  GmresResult solve(int n, const LinearOperator& A, LinearSolver* M, const double* b, double* x);

 private:
  void ensure_workspace(int n);
  GmresOptions m_opt;
  int m_n = -1;
  std::vector<double> m_v;  ///< (m+1) * n Krylov basis, vector k at [k*n, (k+1)*n)
  std::vector<double> m_h;  ///< (m+1) * m Hessenberg, column-major H(i,j) = m_h[j*(m+1)+i]
  std::vector<double> m_cs, m_sn, m_g, m_y;
  std::vector<double> m_w, m_z, m_r;
};

}  // namespace linalg
