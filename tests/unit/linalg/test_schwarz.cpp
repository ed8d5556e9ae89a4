// Tests of the restricted additive Schwarz preconditioner (solver/linear/schwarz.cpp).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "solver/linear/block_sparse_matrix.hpp"
#include "solver/linear/gmres.hpp"
#include "solver/linear/linear_solver.hpp"
#include "tests/unit/linalg/test_helpers.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using linalg::BlockSparseMatrix;
using linalg::SchwarzUmfpack;
using linalg_test::grid_edges;
using linalg_test::random_vector;

/// A 2D convection-diffusion-like block operator: diffusion coupling -1 to each neighbour,
/// an upwind-biased convection part, random 5x5 coupling inside each block; the diagonal
/// makes it diagonally dominant by `dominance` (not strongly: a local preconditioner is
/// then visibly inexact).
BlockSparseMatrix operator_on_grid(int nx, int ny, double dominance, unsigned seed) {
  auto A = BlockSparseMatrix::from_edges(nx * ny, 5, grid_edges(nx, ny));
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int i = 0; i < A.n_rows(); ++i)
    for (int s = A.row_ptr()[i]; s < A.row_ptr()[i + 1]; ++s) {
      double* blk = A.block(s);
      const int j = A.col()[s];
      for (int p = 0; p < 25; ++p) blk[p] = u(gen);
      if (j != i)
        for (int p = 0; p < 5; ++p) blk[p * 5 + p] = j < i ? -1.6 : -0.4;
    }
  for (int i = 0; i < A.n_rows(); ++i)
    for (int p = 0; p < 5; ++p) {
      double off = 0.0;
      for (int s = A.row_ptr()[i]; s < A.row_ptr()[i + 1]; ++s)
        for (int q = 0; q < 5; ++q)
          if (s != A.diag_slot(i) || q != p) off += std::abs(A.block(s)[p * 5 + q]);
      A.block(A.diag_slot(i))[p * 5 + p] = dominance * off;
    }
  return A;
}

/// Analysed on the zero-valued pattern, as the Newton solver does, then factorized.
void setup(linalg::LinearSolver& M, const BlockSparseMatrix& A) {
  BlockSparseMatrix pattern = A;
  pattern.zero();
  M.analyze(pattern);
  M.factorize(A);
}

TEST(Schwarz, RejectsBadParametersNamingTheAllowedValues) {
  for (int parts : {0, 3, 6, 128}) {
    try {
      SchwarzUmfpack s(parts, 1);
      FAIL() << "parts = " << parts << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("power of two"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(SchwarzUmfpack(2, -1), std::invalid_argument);
  EXPECT_THROW(SchwarzUmfpack(2, 17), std::invalid_argument);
  SchwarzUmfpack s(2, 1);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(10);
  Eigen::VectorXd x(10);
  EXPECT_THROW(s.solve(b.data(), x.data()), linalg::LinearSolverError);
}

// Every cell is owned by exactly one subdomain; the parts are balanced; each overlapped set holds
// its owned cells and exactly the cells within `overlap` graph steps of them.
TEST(Schwarz, PartitionOwnsEveryCellOnceAndOverlapIsTheNeighbourLayers) {
  const int nx = 40, ny = 30;
  const BlockSparseMatrix A = operator_on_grid(nx, ny, 1.2, 1);
  for (int parts : {2, 4}) {
    for (int overlap : {0, 1, 3}) {
      SchwarzUmfpack M(parts, overlap);
      setup(M, A);
      const auto owned = M.subdomain_sizes(false);
      const auto all = M.subdomain_sizes(true);
      ASSERT_EQ(static_cast<int>(owned.size()), parts);
      int total = 0;
      for (int p = 0; p < parts; ++p) {
        total += owned[p];
        // Node bisection with the separator on the smaller side: within 35-65 % per split.
        const double levels = std::log2(parts);
        EXPECT_GT(owned[p], std::pow(0.35, levels) * nx * ny) << parts << " parts, part " << p;
        EXPECT_LT(owned[p], std::pow(0.65, levels) * nx * ny) << parts << " parts, part " << p;
        EXPECT_GE(all[p], owned[p]);
        if (overlap == 0) {
          EXPECT_EQ(all[p], owned[p]);
        }
      }
      EXPECT_EQ(total, nx * ny);
      const auto& owner = M.owner();
      ASSERT_EQ(static_cast<int>(owner.size()), nx * ny);
      // Expected overlapped sizes by breadth-first layers from each part's owned cells.
      for (int p = 0; p < parts; ++p) {
        std::vector<int> dist(nx * ny, -1), front;
        for (int c = 0; c < nx * ny; ++c)
          if (owner[c] == p) {
            dist[c] = 0;
            front.push_back(c);
          }
        int count = static_cast<int>(front.size());
        for (int layer = 1; layer <= overlap; ++layer) {
          std::vector<int> next;
          for (int c : front)
            for (int s = A.row_ptr()[c] + 1; s < A.row_ptr()[c + 1]; ++s)
              if (dist[A.col()[s]] < 0) {
                dist[A.col()[s]] = layer;
                next.push_back(A.col()[s]);
              }
          count += static_cast<int>(next.size());
          front = std::move(next);
        }
        EXPECT_EQ(all[p], count) << parts << " parts, overlap " << overlap << ", part " << p;
      }
    }
  }
}

// One part is the whole matrix: the same UMFPACK factorization and solve, bit for bit.
TEST(Schwarz, OnePartIsTheExactSolve) {
  const BlockSparseMatrix A = operator_on_grid(14, 11, 1.1, 2);
  SchwarzUmfpack M(1, 0);
  linalg::UmfpackSolver lu;
  setup(M, A);
  setup(lu, A);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 3);
  Eigen::VectorXd x1(A.n_scalar()), x2(A.n_scalar());
  M.solve(b.data(), x1.data());
  lu.solve(b.data(), x2.data());
  EXPECT_EQ(x1, x2);
  EXPECT_EQ(M.stats().nnz_factors, lu.stats().nnz_factors);
}

// With an overlap that reaches across the whole graph every subdomain is the whole matrix, so
// the restricted combination is exact.
TEST(Schwarz, OverlapCoveringTheGraphIsExact) {
  const BlockSparseMatrix A = operator_on_grid(7, 6, 1.1, 4);  // graph diameter 11
  SchwarzUmfpack M(2, 12);
  setup(M, A);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 5);
  Eigen::VectorXd x(A.n_scalar());
  M.solve(b.data(), x.data());
  EXPECT_LE((A.to_dense() * x - b).norm() / b.norm(), 1e-13);
  const auto all = M.subdomain_sizes(true);
  EXPECT_EQ(all[0], 42);
  EXPECT_EQ(all[1], 42);
}

// A genuine approximation: not exact with a small overlap, and a better GMRES preconditioner
// with more overlap.
TEST(Schwarz, PreconditionsGmresBetterWithMoreOverlap) {
  const BlockSparseMatrix A = operator_on_grid(48, 40, 1.02, 6);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 7);
  const auto iterations = [&](linalg::LinearSolver& M) {
    setup(M, A);
    linalg::Gmres gmres({.restart = 60, .max_iterations = 600, .rel_tol = 1e-10, .abs_tol = 0});
    Eigen::VectorXd x = Eigen::VectorXd::Zero(A.n_scalar());
    const auto r = gmres.solve(A.n_scalar(), linalg::matrix_operator(A), &M, b.data(), x.data());
    EXPECT_TRUE(r.converged) << M.name();
    EXPECT_LE((A.to_dense() * x - b).norm() / b.norm(), 2e-10) << M.name();
    return r.iterations;
  };
  SchwarzUmfpack ras0(2, 0), ras1(2, 1), ras3(2, 3);
  linalg::UmfpackSolver lu;
  const int n0 = iterations(ras0), n1 = iterations(ras1), n3 = iterations(ras3),
            n_lu = iterations(lu);
  EXPECT_LE(n_lu, 2);
  EXPECT_GT(n3, n_lu);  // inexact
  EXPECT_LE(n3, n1);
  EXPECT_LT(n1, n0);
  RecordProperty("iterations_ras0_ras1_ras3_lu", std::to_string(n0) + " " + std::to_string(n1) +
                                                     " " + std::to_string(n3) + " " +
                                                     std::to_string(n_lu));
}

// The subdomains run concurrently when threads allow; each cell's value comes from its owner,
// so the result is the same bit for bit with one thread or two, and after a refactorization.
TEST(Schwarz, ThreadCountDoesNotChangeTheResult) {
  BlockSparseMatrix A = operator_on_grid(30, 25, 1.05, 8);
  const Eigen::VectorXd b = random_vector(A.n_scalar(), 9);
  std::vector<Eigen::VectorXd> x;
#ifdef _OPENMP
  const int threads_before = omp_get_max_threads();
#endif
  for (int threads : {1, 2, 4}) {
#ifdef _OPENMP
    omp_set_num_threads(threads);
#else
    (void)threads;
#endif
    SchwarzUmfpack M(4, 2);
    setup(M, A);
    BlockSparseMatrix A2 = A;  // same pattern, other values
    for (double& v : A2.values()) v *= 1.5;
    M.factorize(A2);
    M.factorize(A);
    x.emplace_back(A.n_scalar());
    M.solve(b.data(), x.back().data());
    EXPECT_EQ(M.stats().n_factorizations, 3);
  }
#ifdef _OPENMP
  omp_set_num_threads(threads_before);
#endif
  EXPECT_EQ(x[0], x[1]);
  EXPECT_EQ(x[0], x[2]);
}

}  // namespace
