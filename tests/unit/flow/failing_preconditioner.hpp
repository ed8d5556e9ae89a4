#pragma once
// A test preconditioner whose factorizations fail: the first `failures` ones (-1: all) with a
// linalg::LinearSolverResourceError (out of memory) or a plain linalg::LinearSolverError; the
// others, and every solve, by UMFPACK.
#include <memory>
#include <string>

#include "solver/linear/linear_solver.hpp"

namespace flow::ftest {

class FailingPreconditioner final : public linalg::LinearSolver {
 public:
  FailingPreconditioner(bool resource, int failures)
      : m_inner(linalg::make_linear_solver("umfpack")), m_resource(resource), m_left(failures) {}
  void analyze(const linalg::BlockSparseMatrix& A) override { m_inner->analyze(A); }
  void factorize(const linalg::BlockSparseMatrix& A) override {
    ++m_calls;
    if (m_left != 0) {
      if (m_left > 0) --m_left;
      if (m_resource) throw linalg::LinearSolverResourceError("test: UMFPACK_ERROR_out_of_memory");
      throw linalg::LinearSolverError("test: UMFPACK_WARNING_singular_matrix");
    }
    m_inner->factorize(A);
  }
  void solve(const double* b, double* x) override { m_inner->solve(b, x); }
  std::string name() const override { return "failing"; }
  linalg::FactorStats stats() const override { return m_inner->stats(); }
  int calls() const { return m_calls; }

 private:
  std::unique_ptr<linalg::LinearSolver> m_inner;
  bool m_resource;
  int m_left;
  int m_calls = 0;
};

}  // namespace flow::ftest
