// Sparse direct factorization and one solve: UMFPACK vs KLU vs block ILU(0), on a block-5
// matrix with the cell adjacency of the 20,756-cell peer mesh (naca4412_small_2d.msh).
// Values: uniform(-1, 1) blocks (fixed seed), diagonal made row-diagonally dominant (factor
// 1.2), so pivoting stays close to the AMD/COLAMD ordering as for a BDF Jacobian.
// Google Benchmark reports the median over the repetitions. Run with OPENBLAS_NUM_THREADS=1.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "mesh/gmsh_io.hpp"
#include "solver/linear/linear_solver.hpp"

namespace {

struct Problem {
  linalg::BlockSparseMatrix A;
  std::vector<double> b, x;
  int cells = 0;
};

const Problem& problem() {
  static const Problem p = [] {
    const auto m = mesh::read_gmsh(BLEEDFOIL_SHARED_DIR "/data/peer/naca4412_small_2d.msh");
    std::vector<std::array<int, 2>> edges;
    for (int f = 0; f < m.n_interior_faces; ++f)
      edges.push_back({m.faces[f].owner, m.faces[f].neighbour});
    Problem q{linalg::BlockSparseMatrix::from_edges(m.n_cells(), 5, edges), {}, {}, m.n_cells()};
    std::mt19937 gen(2024);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (double& v : q.A.values()) v = u(gen);
    for (int i = 0; i < q.A.n_rows(); ++i)
      for (int r = 0; r < 5; ++r) {
        double off = 0.0;
        for (int s = q.A.row_ptr()[i]; s < q.A.row_ptr()[i + 1]; ++s)
          for (int c = 0; c < 5; ++c)
            if (s != q.A.diag_slot(i) || c != r) off += std::abs(q.A.block(s)[r * 5 + c]);
        q.A.block(q.A.diag_slot(i))[r * 5 + r] = 1.2 * off;
      }
    q.b.resize(q.A.n_scalar());
    for (double& v : q.b) v = u(gen);
    q.x.resize(q.A.n_scalar());
    return q;
  }();
  return p;
}

// 0..2: the factory's solvers by name (umfpack = UMFPACK with METIS); 3: UMFPACK with its own
// AMD/COLAMD ordering, for comparison.
std::unique_ptr<linalg::LinearSolver> make_solver(int i) {
  if (i == 3)
    return std::make_unique<linalg::UmfpackSolver>(0, linalg::UmfpackSolver::Ordering::amd);
  return linalg::make_linear_solver(linalg::linear_solver_names().at(i));
}

std::string label(int i, const linalg::LinearSolver& s) {
  return i == 3 ? "umfpack-amd" : s.name();
}

void BM_Factorize(benchmark::State& state) {
  const auto& p = problem();
  auto solver = make_solver(static_cast<int>(state.range(0)));
  solver->analyze(p.A);
  for (auto _ : state) solver->factorize(p.A);
  state.SetLabel(label(static_cast<int>(state.range(0)), *solver));
  state.counters["cells"] = p.cells;
  state.counters["nnz_A"] = static_cast<double>(p.A.values().size());
  state.counters["nnz_LU"] = solver->stats().nnz_factors;
}

void BM_Solve(benchmark::State& state) {
  const auto& p = problem();
  auto solver = make_solver(static_cast<int>(state.range(0)));
  solver->analyze(p.A);
  solver->factorize(p.A);
  std::vector<double> x(p.b.size()), r(p.b.size());
  for (auto _ : state) {
    solver->solve(p.b.data(), x.data());
    benchmark::DoNotOptimize(x.data());
  }
  p.A.multiply(x.data(), r.data());
  double rr = 0.0, bb = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    rr += (r[i] - p.b[i]) * (r[i] - p.b[i]);
    bb += p.b[i] * p.b[i];
  }
  state.SetLabel(label(static_cast<int>(state.range(0)), *solver));
  state.counters["rel_residual"] = std::sqrt(rr / bb);
}

void BM_Analyze(benchmark::State& state) {
  const auto& p = problem();
  auto solver = make_solver(static_cast<int>(state.range(0)));
  for (auto _ : state) solver->analyze(p.A);
  state.SetLabel(label(static_cast<int>(state.range(0)), *solver));
}

void BM_Multiply(benchmark::State& state) {
  const auto& p = problem();
  std::vector<double> y(p.b.size());
  for (auto _ : state) {
    p.A.multiply(p.b.data(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
}

}  // namespace

// Arg: 0 = umfpack (METIS), 1 = klu, 2 = ilu0, 3 = umfpack with AMD/COLAMD.
BENCHMARK(BM_Analyze)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Factorize)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Solve)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Multiply)->Unit(benchmark::kMicrosecond)->Repetitions(3)->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
