// Sparse direct factorization and one solve: UMFPACK vs KLU vs block ILU(0), on a block-5
// matrix with the cell adjacency of the 20,756-cell peer mesh (naca4412_small_2d.msh, second
// argument 0) or of the default level-1 bleed mesh (51,837 cells, second argument 1).
// Values: uniform(-1, 1) blocks (fixed seed), diagonal made row-diagonally dominant (factor
// 1.2), so pivoting stays close to the AMD/COLAMD ordering as for a BDF Jacobian.
// Google Benchmark reports the median over the repetitions. Run with OPENBLAS_NUM_THREADS=1.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "mesh/generator.hpp"
#include "mesh/gmsh_io.hpp"
#include "solver/linear/linear_solver.hpp"

namespace {

struct Problem {
  linalg::BlockSparseMatrix A;
  std::vector<double> b, x;
  int cells = 0;
};

mesh::Mesh2D load_mesh(int which) {
  if (which == 0) return mesh::read_gmsh(BLEEDFOIL_SHARED_DIR "/data/peer/naca4412_small_2d.msh");
  // The [mesh] section of cases/naca4412-bleed/open.toml.
  auto cfg = core::Config::parse(
      "[mesh]\nlevel = 1\nbody = \"naca\"\nnaca = \"4412\"\ntrailing_edge = \"sharp\"\n"
      "farfield = \"circle\"\nfarfield_radius = 100.0\n[mesh.channel]\nenabled = true\n"
      "inlet_x = 0.01\noutlet_x = 0.15\nwidth = 0.01\nconstriction = 0.5\n",
      "bench");
  return mesh::generate_mesh(mesh::parse_mesh_config(cfg.root().sub("mesh", "mesh"))).mesh;
}

Problem make_problem(int which) {
  const auto m = load_mesh(which);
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
}

const Problem& problem(int which) {
  if (which == 0) {
    static const Problem peer = make_problem(0);
    return peer;
  }
  static const Problem level1 = make_problem(1);
  return level1;
}

// 0..2: umfpack (METIS), klu, ilu0 from the factory; 3: UMFPACK with its own AMD/COLAMD
// ordering, for comparison; 4: schwarz (2 subdomains, overlap 2; concurrent on 2 threads when
// OMP_NUM_THREADS allows).
std::unique_ptr<linalg::LinearSolver> make_solver(int i) {
  if (i == 3)
    return std::make_unique<linalg::UmfpackSolver>(0, linalg::UmfpackSolver::Ordering::amd);
  if (i == 4) return linalg::make_linear_solver("schwarz");
  return linalg::make_linear_solver(linalg::linear_solver_names().at(i));
}

std::string label(int i, const linalg::LinearSolver& s) {
  if (const auto* u = dynamic_cast<const linalg::UmfpackSolver*>(&s))
    return (i == 3 ? "umfpack-amd " : "umfpack ") + u->ordering_used() + " " + u->strategy_used();
  return s.name();
}

void BM_Factorize(benchmark::State& state) {
  const auto& p = problem(static_cast<int>(state.range(1)));
  auto solver = make_solver(static_cast<int>(state.range(0)));
  // As in the solver: analysed on the zero-valued pattern, factorized with values.
  linalg::BlockSparseMatrix pattern = p.A;
  pattern.zero();
  solver->analyze(pattern);
  for (auto _ : state) solver->factorize(p.A);
  state.SetLabel(label(static_cast<int>(state.range(0)), *solver));
  state.counters["cells"] = p.cells;
  state.counters["nnz_A"] = static_cast<double>(p.A.values().size());
  state.counters["nnz_LU"] = solver->stats().nnz_factors;
  if (const auto* ras = dynamic_cast<const linalg::SchwarzUmfpack*>(solver.get())) {
    const auto owned = ras->subdomain_sizes(false), all = ras->subdomain_sizes(true);
    for (std::size_t k = 0; k < owned.size(); ++k) {
      state.counters["owned" + std::to_string(k)] = owned[k];
      state.counters["cells" + std::to_string(k)] = all[k];
      state.counters["nnz_LU" + std::to_string(k)] = ras->subdomain_factor_nnz()[k];
    }
    std::string l;
    for (const auto& o : ras->subdomain_orderings()) l += " " + o;
    state.SetLabel("schwarz" + l);
    return;
  }
}

void BM_Solve(benchmark::State& state) {
  const auto& p = problem(static_cast<int>(state.range(1)));
  auto solver = make_solver(static_cast<int>(state.range(0)));
  linalg::BlockSparseMatrix pattern = p.A;
  pattern.zero();
  solver->analyze(pattern);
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
  const auto& p = problem(static_cast<int>(state.range(1)));
  auto solver = make_solver(static_cast<int>(state.range(0)));
  for (auto _ : state) solver->analyze(p.A);
  state.SetLabel(label(static_cast<int>(state.range(0)), *solver));
}

void BM_Multiply(benchmark::State& state) {
  const auto& p = problem(static_cast<int>(state.range(0)));
  std::vector<double> y(p.b.size());
  for (auto _ : state) {
    p.A.multiply(p.b.data(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
}

}  // namespace

// Args: solver (0 = umfpack (METIS), 1 = klu, 2 = ilu0, 3 = umfpack with AMD/COLAMD,
// 4 = schwarz), mesh
// (0 = peer small, 1 = level-1 bleed).
BENCHMARK(BM_Analyze)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Factorize)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Solve)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Multiply)
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
