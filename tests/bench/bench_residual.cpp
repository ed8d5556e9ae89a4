// The cost model of a Newton iterate (issue 3, "Performance"), on the OpenFOAM peer's mesh
// (naca4412_small_2d.msh, 20,756 cells) with the peer case's physics (cases/peer/
// naca4412_small.toml: RANS-SA, M 0.2, Re 1e5, alpha 15 deg, hybrid gradients, second order):
//   BM_Residual          the second-order residual R(U)                (arg: OpenMP threads)
//   BM_ResidualFirst     the first-order residual                     (arg: OpenMP threads)
//   BM_Jacobian          the preconditioner matrix: the exact first-order Jacobian (arg: threads)
//   BM_JacobianVector    one product of the exact second-order Jacobian with a vector (dual
//                        numbers; what each GMRES iteration costs besides the preconditioner)
//   BM_Factorize         UMFPACK numeric factorization of J + 1.5 A/dt (BDF2, dt = 0.03)
//   BM_Solve             one solve with those factors (one preconditioner application)
// Counters: per_cell (wall time per cell).
// The state: the freestream with a wall-distance boundary layer and eddy viscosity (smooth, all
// terms active; the cost of these loops does not depend on the values). Google Benchmark
// reports medians over the repetitions. BLEEDFOIL_BENCH_CASE=FILE.toml takes another case's mesh
// and physics. Run with OPENBLAS_NUM_THREADS=1:
//   OPENBLAS_NUM_THREADS=1 build/bench/bench_residual --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <utility>

#include "solver/app/case.hpp"
#include "solver/app/run.hpp"
#include "solver/linear/linear_solver.hpp"

namespace {

struct Peer {
  explicit Peer(app::Case c) : cs(std::move(c)) {}
  app::Case cs;
  std::unique_ptr<app::RunContext> ctx;
  Eigen::VectorXd U, V, R, JV;
  double seconds_per_residual_1t = 0.0;
};

// Built once, on the heap: the RunContext keeps a reference to the Case beside it.
Peer& peer() {
  static const std::unique_ptr<Peer> p = [] {
    const char* other = std::getenv("BLEEDFOIL_BENCH_CASE");
    std::vector<std::string> overrides;
    if (const char* set = std::getenv("BLEEDFOIL_BENCH_SET")) {
      std::istringstream words(set);
      for (std::string w; words >> w;) overrides.push_back(w);
    }
    auto owner = std::make_unique<Peer>(app::load_case(
        other ? other : BLEEDFOIL_SOURCE_DIR "/cases/peer/naca4412_small.toml", overrides));
    Peer& q = *owner;
    q.ctx = std::make_unique<app::RunContext>(q.cs, "/tmp");
    flow::FiniteVolume& fv = *q.ctx->fv;
    const int nc = fv.n_cells(), nv = fv.n_var();
    q.U = fv.freestream_field();
    const auto& d = fv.mesh().wall_distance;
    for (int c = 0; c < nc; ++c) {
      // u = u_inf tanh(d / 0.02); nu_tilde grows to 40 nu_inf across the layer.
      double* u = q.U.data() + static_cast<std::size_t>(c) * nv;
      const double f = std::tanh(d[c] / 0.02), ke_old = 0.5 * (u[1] * u[1] + u[2] * u[2]) / u[0];
      u[1] *= f;
      u[2] *= f;
      u[3] += 0.5 * (u[1] * u[1] + u[2] * u[2]) / u[0] - ke_old;
      if (nv == 5) u[4] *= 1.0 + 13.0 * d[c] / 0.05 * std::exp(1.0 - d[c] / 0.05);
    }
    q.V.resize(q.U.size());
    for (Eigen::Index i = 0; i < q.V.size(); ++i) q.V[i] = std::sin(0.37 * static_cast<double>(i));
    return owner;
  }();
  return *p;
}

// Times `kernel(peer, fv)` on state.range(0) OpenMP threads; reports the time per cell.
template <class Kernel>
void time_per_cell(benchmark::State& state, Kernel&& kernel) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  Peer& p = peer();
  flow::FiniteVolume& fv = *p.ctx->fv;
  for (auto _ : state) kernel(p, fv);
  state.counters["cells"] = fv.n_cells();
  // Seconds per cell (printed with an SI prefix: 250n = 250 ns).
  state.counters["per_cell"] = benchmark::Counter(
      static_cast<double>(fv.n_cells()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Residual(benchmark::State& state) {
  time_per_cell(state, [](Peer& p, flow::FiniteVolume& fv) {
    fv.residual(p.U, p.R);
    benchmark::DoNotOptimize(p.R.data());
  });
}

void BM_ResidualFirst(benchmark::State& state) {
  time_per_cell(state, [](Peer& p, flow::FiniteVolume& fv) {
    fv.residual_first_order(p.U, p.R);
    benchmark::DoNotOptimize(p.R.data());
  });
}

void BM_Jacobian(benchmark::State& state) {
  linalg::BlockSparseMatrix J = peer().ctx->fv->pattern();
  time_per_cell(state, [&J](Peer& p, flow::FiniteVolume& fv) {
    fv.jacobian(p.U, J);
    benchmark::DoNotOptimize(J.values().data());
  });
}

void BM_JacobianVector(benchmark::State& state) {
  time_per_cell(state, [&state](Peer& p, flow::FiniteVolume& fv) {
    if (!fv.jacobian_vector(p.U, p.V, p.JV)) state.SkipWithError("no exact product");
    benchmark::DoNotOptimize(p.JV.data());
  });
}

// J + (3/2) A / dt on the diagonal: the BDF2 Newton matrix at the peer case's dt.
linalg::BlockSparseMatrix newton_matrix() {
  omp_set_num_threads(1);
  Peer& p = peer();
  flow::FiniteVolume& fv = *p.ctx->fv;
  linalg::BlockSparseMatrix J = fv.pattern();
  fv.jacobian(p.U, J);
  const double dt = p.cs.time.dt;
  for (int c = 0; c < fv.n_cells(); ++c)
    for (int k = 0; k < fv.n_var(); ++k)
      J.block(J.diag_slot(c))[k * fv.n_var() + k] += 1.5 * fv.cell_area()[c] / dt;
  return J;
}

// UMFPACK analysed as in the solver: on the zero-valued pattern of `A`.
std::unique_ptr<linalg::LinearSolver> analysed_umfpack(const linalg::BlockSparseMatrix& A) {
  auto solver = linalg::make_linear_solver("umfpack");
  linalg::BlockSparseMatrix pattern = A;
  pattern.zero();
  solver->analyze(pattern);
  return solver;
}

void BM_Factorize(benchmark::State& state) {
  const linalg::BlockSparseMatrix A = newton_matrix();
  auto solver = analysed_umfpack(A);
  for (auto _ : state) solver->factorize(A);
  state.counters["nnz_A"] = static_cast<double>(A.values().size());
  state.counters["nnz_LU"] = solver->stats().nnz_factors;
}

void BM_Solve(benchmark::State& state) {
  const linalg::BlockSparseMatrix A = newton_matrix();
  auto solver = analysed_umfpack(A);
  solver->factorize(A);
  Peer& p = peer();
  Eigen::VectorXd x(p.V.size());
  for (auto _ : state) {
    solver->solve(p.V.data(), x.data());
    benchmark::DoNotOptimize(x.data());
  }
  Eigen::VectorXd r(p.V.size());
  A.multiply(x.data(), r.data());
  state.counters["rel_residual"] = (r - p.V).norm() / p.V.norm();
}

}  // namespace

BENCHMARK(BM_Residual)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ResidualFirst)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Jacobian)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_JacobianVector)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Factorize)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Solve)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
