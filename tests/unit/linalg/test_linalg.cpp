// Tests of solver/linear: block-sparse pattern and matvec, CSC export, UMFPACK/KLU/ILU(0),
// restarted GMRES.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "solver/linear/block_sparse_matrix.hpp"
#include "solver/linear/gmres.hpp"
#include "solver/linear/linear_solver.hpp"
#include "tests/unit/linalg/test_helpers.hpp"

namespace {

using linalg::BlockSparseMatrix;
using linalg_test::grid_edges;
using linalg_test::random_vector;

/// Random nonsymmetric values; diagonal blocks made strictly row diagonally dominant.
void fill_random(BlockSparseMatrix& A, unsigned seed, double dominance = 1.5) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double& v : A.values()) v = u(gen);
  const int b = A.block_size();
  for (int i = 0; i < A.n_rows(); ++i) {
    for (int p = 0; p < b; ++p) {
      double off = 0.0;
      for (int s = A.row_ptr()[i]; s < A.row_ptr()[i + 1]; ++s)
        for (int q = 0; q < b; ++q)
          if (s != A.diag_slot(i) || q != p) off += std::abs(A.block(s)[p * b + q]);
      A.block(A.diag_slot(i))[p * b + p] = dominance * off + 0.1;
    }
  }
}

double condition_number(const Eigen::MatrixXd& D) {
  Eigen::BDCSVD<Eigen::MatrixXd> svd(D);
  const auto& s = svd.singularValues();
  return s[0] / s[s.size() - 1];
}

TEST(BlockSparseMatrix, PatternHasDiagonalFirstAndSortedNeighbours) {
  // Adjacency with duplicates, a self loop and unsorted neighbours.
  const std::vector<int> off{0, 3, 4, 6};
  const std::vector<int> adj{2, 1, 2, 0, 1, 2};
  BlockSparseMatrix A(3, 2, off, adj);
  EXPECT_EQ(A.n_blocks(), 3 + 2 + 1 + 1);
  EXPECT_EQ(A.row_ptr(), (std::vector<int>{0, 3, 5, 7}));
  EXPECT_EQ(A.col(), (std::vector<int>{0, 1, 2, 1, 0, 2, 1}));
  EXPECT_EQ(A.slot(0, 0), 0);
  EXPECT_EQ(A.slot(0, 2), 2);
  EXPECT_EQ(A.slot(1, 0), 4);
  EXPECT_EQ(A.diag_slot(2), 5);
  EXPECT_EQ(A.find_slot(1, 2), -1);
  EXPECT_EQ(A.find_slot(2, 0), -1);
  EXPECT_EQ(A.find_slot(5, 0), -1);
  EXPECT_THROW(A.slot(1, 2), std::out_of_range);
  EXPECT_EQ(A.values().size(), 7u * 4u);
}

TEST(BlockSparseMatrix, RejectsBadInput) {
  EXPECT_THROW(BlockSparseMatrix(2, 0, {0, 0, 0}, {}), std::invalid_argument);
  EXPECT_THROW(BlockSparseMatrix(2, 2, {0, 0}, {}), std::invalid_argument);
  EXPECT_THROW(BlockSparseMatrix(2, 2, {0, 1, 1}, {5}), std::invalid_argument);
  try {
    BlockSparseMatrix::from_edges(3, 2, {{0, 1}, {1, 3}});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("edge 1"), std::string::npos) << e.what();
  }
}

TEST(BlockSparseMatrix, AddBlockAndZero) {
  auto A = BlockSparseMatrix::from_edges(3, 2, {{0, 1}, {1, 2}});
  const double blk[4] = {1, 2, 3, 4};
  A.add_block(1, 2, blk);
  A.add_block(A.slot(1, 2), blk, -0.5);
  const Eigen::MatrixXd D = A.to_dense();
  EXPECT_DOUBLE_EQ(D(2, 4), 0.5);
  EXPECT_DOUBLE_EQ(D(2, 5), 1.0);
  EXPECT_DOUBLE_EQ(D(3, 4), 1.5);
  EXPECT_DOUBLE_EQ(D(3, 5), 2.0);
  EXPECT_DOUBLE_EQ(D.cwiseAbs().sum(), 5.0);
  EXPECT_THROW(A.add_block(0, 2, blk), std::out_of_range);
  A.zero();
  EXPECT_DOUBLE_EQ(A.to_dense().cwiseAbs().sum(), 0.0);
}

TEST(BlockSparseMatrix, MultiplyMatchesDense) {
  for (int b : {1, 4, 5}) {
    auto A = BlockSparseMatrix::from_edges(35, b, grid_edges(7, 5));
    fill_random(A, 11u + b);
    const Eigen::VectorXd x = random_vector(A.n_scalar(), 3);
    Eigen::VectorXd y(A.n_scalar());
    A.multiply(x.data(), y.data());
    const Eigen::VectorXd yd = A.to_dense() * x;
    // Same products, different summation order: a few ulps of the row sums of |a||x|.
    EXPECT_LE((y - yd).lpNorm<Eigen::Infinity>(), 1e-13 * yd.lpNorm<Eigen::Infinity>() + 1e-13)
        << "b = " << b;
  }
}

TEST(CscMap, ReproducesTheDenseMatrixWithSortedRows) {
  auto A = BlockSparseMatrix::from_edges(12, 3, grid_edges(4, 3));
  fill_random(A, 5);
  linalg::CscMap csc(A);
  csc.scatter(A);
  ASSERT_EQ(csc.n(), 36);
  ASSERT_EQ(csc.nnz(), A.n_blocks() * 9);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(36, 36);
  for (int c = 0; c < csc.n(); ++c)
    for (int k = csc.col_ptr()[c]; k < csc.col_ptr()[c + 1]; ++k) {
      if (k > csc.col_ptr()[c]) {
        EXPECT_LT(csc.row_index()[k - 1], csc.row_index()[k]);
      }
      D(csc.row_index()[k], c) = csc.values()[k];
    }
  EXPECT_EQ((D - A.to_dense()).cwiseAbs().maxCoeff(), 0.0);
  // New values, same map.
  fill_random(A, 6);
  csc.scatter(A);
  for (int c = 0; c < csc.n(); ++c)
    for (int k = csc.col_ptr()[c]; k < csc.col_ptr()[c + 1]; ++k)
      EXPECT_EQ(csc.values()[k], A.to_dense()(csc.row_index()[k], c));
  auto other = BlockSparseMatrix::from_edges(12, 3, grid_edges(4, 3));
  EXPECT_THROW(csc.scatter(other), std::invalid_argument);
}

class DirectSolver : public ::testing::TestWithParam<std::string> {};

TEST_P(DirectSolver, SolvesLikeDenseLuAndRefactorizes) {
  auto A = BlockSparseMatrix::from_edges(9 * 8, 5, grid_edges(9, 8));
  fill_random(A, 21);
  auto solver = linalg::make_linear_solver(GetParam());
  solver->analyze(A);
  for (unsigned round = 0; round < 3; ++round) {
    if (round > 0) fill_random(A, 21 + round, 0.8 + 0.5 * round);
    solver->factorize(A);
    const Eigen::MatrixXd D = A.to_dense();
    const double kappa = condition_number(D);
    const Eigen::VectorXd b = random_vector(A.n_scalar(), 100 + round);
    const Eigen::VectorXd xref = D.partialPivLu().solve(b);
    Eigen::VectorXd x(A.n_scalar());
    solver->solve(b.data(), x.data());
    // Both LU solves are backward stable: forward error <= c * kappa * eps each; c = 100
    // covers the growth factors of the pivoted factorizations at this size (n = 360).
    const double tol = 100.0 * kappa * std::numeric_limits<double>::epsilon();
    EXPECT_LT(kappa, 1e4);
    EXPECT_LE((x - xref).norm() / xref.norm(), tol) << "round " << round << " kappa " << kappa;
    EXPECT_LE((D * x - b).norm() / b.norm(), 1e-13);
  }
  EXPECT_EQ(solver->stats().n_analyses, 1);
  EXPECT_EQ(solver->stats().n_factorizations, 3);
  EXPECT_GE(solver->stats().nnz_factors, static_cast<double>(A.values().size()) * 0.5);
}

class AnySolver : public ::testing::TestWithParam<std::string> {};

TEST_P(AnySolver, SingularMatrixAndPatternErrors) {
  auto A = BlockSparseMatrix::from_edges(4, 2, grid_edges(2, 2));
  fill_random(A, 1);
  auto solver = linalg::make_linear_solver(GetParam());
  EXPECT_THROW(solver->factorize(A), linalg::LinearSolverError);
  solver->analyze(A);
  // Rows 0 and 1 identical in every block -> exactly singular.
  for (int s = 0; s < A.n_blocks(); ++s) {
    double* v = A.block(s);
    v[2] = v[0];
    v[3] = v[1];
  }
  try {
    solver->factorize(A);
    FAIL() << "singular matrix accepted";
  } catch (const linalg::LinearSolverError& e) {
    const std::string what = e.what();
    const std::string expected = GetParam() == "umfpack" || GetParam() == "schwarz"
                                     ? "UMFPACK_WARNING_singular_matrix"
                                 : GetParam() == "klu" ? "KLU_SINGULAR"
                                                       : "singular diagonal block";
    EXPECT_NE(what.find(expected), std::string::npos) << what;
  }
  auto B = BlockSparseMatrix::from_edges(4, 2, grid_edges(2, 2));
  fill_random(B, 2);
  try {
    solver->factorize(B);
    FAIL() << "foreign pattern accepted";
  } catch (const linalg::LinearSolverError& e) {
    EXPECT_NE(std::string(e.what()).find("pattern"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Linalg, DirectSolver, ::testing::Values("umfpack", "klu"));

INSTANTIATE_TEST_SUITE_P(Linalg, AnySolver, ::testing::Values("umfpack", "klu", "ilu0", "schwarz"));

TEST(UmfpackSolver, UsesMetisByDefaultAndBothOrderingsSolve) {
  auto A = BlockSparseMatrix::from_edges(12 * 10, 5, grid_edges(12, 10));
  fill_random(A, 5);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 6);
  for (auto ordering :
       {linalg::UmfpackSolver::Ordering::metis, linalg::UmfpackSolver::Ordering::amd}) {
    linalg::UmfpackSolver solver(0, ordering);
    EXPECT_EQ(solver.ordering_used(), "");
    solver.analyze(A);
    solver.factorize(A);
    if (ordering == linalg::UmfpackSolver::Ordering::metis)
      EXPECT_EQ(solver.ordering_used(), "metis");
    else
      EXPECT_NE(solver.ordering_used(), "metis");
    Eigen::VectorXd x(A.n_scalar());
    solver.solve(b.data(), x.data());
    EXPECT_LE((A.to_dense() * x - b).norm() / b.norm(), 1e-12);
  }
  // The factory's solver is the METIS one.
  auto any = linalg::make_linear_solver("umfpack");
  any->analyze(A);
  EXPECT_EQ(dynamic_cast<linalg::UmfpackSolver&>(*any).ordering_used(), "metis");
}

// The solver analyses the Jacobian's pattern before any values exist (all zero). UMFPACK's
// automatic strategy then sees no diagonal and orders A'A (unsymmetric strategy), with 47 % more
// fill on the peer mesh; the solver forces the symmetric strategy instead.
TEST(UmfpackSolver, ZeroValuedAnalysisGetsTheSymmetricStrategyAndItsFill) {
  auto A = BlockSparseMatrix::from_edges(30 * 30, 5, grid_edges(30, 30));
  fill_random(A, 8);
  BlockSparseMatrix pattern = A;
  pattern.zero();
  linalg::UmfpackSolver with_values, from_pattern;
  with_values.analyze(A);
  with_values.factorize(A);
  from_pattern.analyze(pattern);
  from_pattern.factorize(A);
  EXPECT_EQ(with_values.strategy_used(), "symmetric");
  EXPECT_EQ(from_pattern.strategy_used(), "symmetric");
  EXPECT_EQ(from_pattern.stats().nnz_factors, with_values.stats().nnz_factors);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 4);
  Eigen::VectorXd x(A.n_scalar());
  from_pattern.solve(b.data(), x.data());
  EXPECT_LE((A.to_dense() * x - b).norm() / b.norm(), 1e-12);
}

// Weak diagonal entries (1e-5 of the off-diagonal ones, as in the first-order Jacobian at a
// large pseudo-time CFL): with UMFPACK's default symmetric pivot tolerance (1e-3) the
// factorization pivots off the diagonal and departs from the analysed fill; with the solver's
// 1e-8 it keeps the diagonal pivots and the fill of the analysis, and still solves.
TEST(UmfpackSolver, WeakDiagonalsKeepTheAnalysedPivotsAndFill) {
  auto A = BlockSparseMatrix::from_edges(20 * 20, 5, grid_edges(20, 20));
  fill_random(A, 11);
  BlockSparseMatrix pattern = A;
  pattern.zero();
  linalg::UmfpackSolver planned;  // diagonally dominant values: the analysis's own fill
  planned.analyze(pattern);
  planned.factorize(A);
  ASSERT_EQ(planned.stats().offdiag_pivots, 0.0);
  std::mt19937 gen(12);
  std::uniform_real_distribution<double> u(0.5, 1.0);
  for (int i = 0; i < A.n_rows(); ++i)
    for (int p = 0; p < 5; ++p) A.block(A.diag_slot(i))[p * 5 + p] = 1e-5 * u(gen);
  linalg::UmfpackSolver umf_default(0, linalg::UmfpackSolver::Ordering::metis, 1e-3), ours;
  umf_default.analyze(pattern);
  umf_default.factorize(A);
  ours.analyze(pattern);
  ours.factorize(A);
  EXPECT_GT(umf_default.stats().offdiag_pivots, 100.0);
  EXPECT_GT(umf_default.stats().nnz_factors, planned.stats().nnz_factors);
  EXPECT_EQ(ours.stats().offdiag_pivots, 0.0);
  EXPECT_EQ(ours.stats().nnz_factors, planned.stats().nnz_factors);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 13);
  Eigen::VectorXd x(A.n_scalar());
  ours.solve(b.data(), x.data());
  const double rel = (A.to_dense() * x - b).norm() / b.norm();
  std::printf("[info] weak-diagonal solve, diagonal pivots: relative residual %.2e\n", rel);
  EXPECT_LE(rel, 1e-6);
}

TEST(KluSolver, RefactorReusesPivots) {
  auto A = BlockSparseMatrix::from_edges(30, 4, grid_edges(6, 5));
  fill_random(A, 3);
  linalg::KluSolver klu;
  klu.analyze(A);
  klu.factorize(A);
  fill_random(A, 4);
  klu.factorize(A);
  EXPECT_EQ(klu.n_full_factorizations(), 1);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 9);
  Eigen::VectorXd x(A.n_scalar());
  klu.solve(b.data(), x.data());
  EXPECT_LE((A.to_dense() * x - b).norm() / b.norm(), 1e-13);
}

TEST(Factory, UnknownNameListsAllowed) {
  try {
    linalg::make_linear_solver("superlu");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("umfpack, klu, ilu0"), std::string::npos) << e.what();
  }
}

/// Dense reference block ILU(0) (IKJ on the block pattern) and its solve.
Eigen::VectorXd dense_ilu0_solve(const BlockSparseMatrix& A, const Eigen::VectorXd& rhs) {
  const int n = A.n_rows(), b = A.block_size();
  Eigen::MatrixXd LU = A.to_dense();
  auto blk = [&](int i, int j) { return LU.block(i * b, j * b, b, b); };
  auto in = [&](int i, int j) { return A.find_slot(i, j) >= 0; };
  for (int i = 1; i < n; ++i)
    for (int k = 0; k < i; ++k) {
      if (!in(i, k)) continue;
      blk(i, k) = Eigen::MatrixXd(blk(i, k) * blk(k, k).inverse());
      for (int j = k + 1; j < n; ++j)
        if (in(i, j) && in(k, j)) blk(i, j) -= Eigen::MatrixXd(blk(i, k) * blk(k, j));
    }
  Eigen::MatrixXd L = Eigen::MatrixXd::Identity(n * b, n * b),
                  U = Eigen::MatrixXd::Zero(n * b, n * b);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (!in(i, j)) continue;
      if (j < i)
        L.block(i * b, j * b, b, b) = blk(i, j);
      else
        U.block(i * b, j * b, b, b) = blk(i, j);
    }
  const Eigen::VectorXd y = L.triangularView<Eigen::UnitLower>().solve(rhs);
  // U is block upper triangular with full diagonal blocks: not scalar triangular.
  return U.partialPivLu().solve(y);
}

TEST(BlockIlu0, MatchesDenseReferenceIlu0) {
  auto A = BlockSparseMatrix::from_edges(20, 3, grid_edges(5, 4));
  fill_random(A, 8);
  linalg::BlockIlu0 ilu;
  ilu.analyze(A);
  ilu.factorize(A);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 10);
  Eigen::VectorXd x(A.n_scalar());
  ilu.solve(b.data(), x.data());
  const Eigen::VectorXd xref = dense_ilu0_solve(A, b);
  EXPECT_LE((x - xref).norm() / xref.norm(), 1e-12);
  // On a grid ILU(0) drops fill, so it is not the exact inverse.
  EXPECT_GT((A.to_dense() * x - b).norm() / b.norm(), 1e-6);
}

TEST(BlockIlu0, ExactOnAChain) {
  // 1-D chain (tridiagonal block pattern): LU has no fill, ILU(0) = LU.
  std::vector<std::array<int, 2>> e;
  for (int i = 0; i + 1 < 40; ++i) e.push_back({i, i + 1});
  auto A = BlockSparseMatrix::from_edges(40, 5, e);
  fill_random(A, 12);
  linalg::BlockIlu0 ilu;
  ilu.analyze(A);
  ilu.factorize(A);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 13);
  Eigen::VectorXd x(A.n_scalar());
  ilu.solve(b.data(), x.data());
  EXPECT_LE((A.to_dense() * x - b).norm() / b.norm(), 1e-13);
}

struct GmresCase {
  BlockSparseMatrix A;
  Eigen::VectorXd b;
};

GmresCase gmres_case() {
  // Weak dominance (0.6): nonsymmetric, needs many unpreconditioned iterations.
  auto A = BlockSparseMatrix::from_edges(12 * 10, 5, grid_edges(12, 10));
  fill_random(A, 31, 0.6);
  return {A, random_vector(A.n_scalar(), 32)};
}

double true_residual(const BlockSparseMatrix& A, const Eigen::VectorXd& x,
                     const Eigen::VectorXd& b) {
  return (A.to_dense() * x - b).norm();
}

TEST(Gmres, ConvergesUnpreconditionedToTolerance) {
  auto [A, b] = gmres_case();
  linalg::Gmres gmres({.restart = 20, .max_iterations = 2000, .rel_tol = 1e-10, .abs_tol = 0});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(A.n_scalar());
  const auto r = gmres.solve(A.n_scalar(), linalg::matrix_operator(A), nullptr, b.data(), x.data());
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 20);  // needs restarts: the test exercises them
  EXPECT_GT(r.restarts, 0);
  EXPECT_NEAR(r.initial_residual, b.norm(), 1e-12 * b.norm());
  EXPECT_LE(r.final_residual, 1e-10 * b.norm());
  EXPECT_NEAR(true_residual(A, x, b), r.final_residual, 1e-3 * r.final_residual);
  EXPECT_LE(true_residual(A, x, b), 1e-10 * b.norm() * (1 + 1e-6));
}

TEST(Gmres, ExactPreconditionerConvergesInOneIteration) {
  auto [A, b] = gmres_case();
  linalg::UmfpackSolver lu;
  lu.analyze(A);
  lu.factorize(A);
  linalg::Gmres gmres({.restart = 10, .max_iterations = 50, .rel_tol = 1e-10, .abs_tol = 0});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(A.n_scalar());
  const auto r = gmres.solve(A.n_scalar(), linalg::matrix_operator(A), &lu, b.data(), x.data());
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_LE(true_residual(A, x, b), 1e-10 * b.norm());
}

TEST(Gmres, Ilu0PreconditionerReducesIterationsAndRunsAreBitwiseRepeatable) {
  auto [A, b] = gmres_case();
  linalg::BlockIlu0 ilu;
  ilu.analyze(A);
  ilu.factorize(A);
  linalg::Gmres gmres({.restart = 20, .max_iterations = 2000, .rel_tol = 1e-10, .abs_tol = 0});
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(A.n_scalar());
  const auto plain =
      gmres.solve(A.n_scalar(), linalg::matrix_operator(A), nullptr, b.data(), x0.data());
  Eigen::VectorXd x1 = Eigen::VectorXd::Zero(A.n_scalar());
  Eigen::VectorXd x2 = Eigen::VectorXd::Zero(A.n_scalar());
  const auto r1 = gmres.solve(A.n_scalar(), linalg::matrix_operator(A), &ilu, b.data(), x1.data());
  const auto r2 = gmres.solve(A.n_scalar(), linalg::matrix_operator(A), &ilu, b.data(), x2.data());
  EXPECT_TRUE(r1.converged);
  EXPECT_LT(r1.iterations, plain.iterations);
  EXPECT_LE(true_residual(A, x1, b), 1e-10 * b.norm() * (1 + 1e-6));
  EXPECT_EQ(r1.iterations, r2.iterations);
  EXPECT_EQ((x1 - x2).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Gmres, MatrixFreeOperatorInitialGuessAndIterationLimit) {
  auto [A, b] = gmres_case();
  const Eigen::MatrixXd D = A.to_dense();
  const int n = A.n_scalar();
  linalg::LinearOperator op = [&](const double* x, double* y) {
    Eigen::Map<Eigen::VectorXd>(y, n) = D * Eigen::Map<const Eigen::VectorXd>(x, n);
  };
  // Iteration cap: stops unconverged after exactly 7 iterations.
  linalg::Gmres capped({.restart = 5, .max_iterations = 7, .rel_tol = 1e-12, .abs_tol = 0});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const auto r = capped.solve(n, op, nullptr, b.data(), x.data());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 7);
  EXPECT_LT(r.final_residual, r.initial_residual);
  // Starting from the exact solution: converged with zero iterations (absolute floor).
  Eigen::VectorXd xe = D.partialPivLu().solve(b);
  linalg::Gmres floor({.restart = 5, .max_iterations = 7, .rel_tol = 0, .abs_tol = 1e-10});
  const auto r0 = floor.solve(n, op, nullptr, b.data(), xe.data());
  EXPECT_TRUE(r0.converged);
  EXPECT_EQ(r0.iterations, 0);
}

TEST(Gmres, RejectsBadOptions) {
  EXPECT_THROW(linalg::Gmres({.restart = 0}), std::invalid_argument);
  EXPECT_THROW(linalg::Gmres({.max_iterations = 0}), std::invalid_argument);
  EXPECT_THROW(linalg::Gmres({.rel_tol = -1}), std::invalid_argument);
}

}  // namespace
