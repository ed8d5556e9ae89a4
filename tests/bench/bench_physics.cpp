// Micro-benchmarks of the pointwise physics: Roe/HLLC flux with and without the exact
// Jacobians (the chain-rule Jacobians of the Roe and compact viscous fluxes beside their
// all-dual references), SA source Jacobian. Run: build/bench/bench_physics
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "solver/physics/inviscid.hpp"
#include "solver/physics/sa_model.hpp"
#include "solver/physics/viscous.hpp"

namespace {

using namespace flow;

struct Sample {
  Vec<5> UL, UR;
  FaceMotion f;
};

std::vector<Sample> samples(const Gas& g) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> r(0.0, 1.0);
  std::vector<Sample> s(256);
  for (auto& x : s) {
    Vec<5> WL, WR;
    WL << 0.8 + 0.4 * r(rng), r(rng), r(rng) - 0.5, g.r_gas * (0.9 + 0.2 * r(rng)), 1e-4 * r(rng);
    WR << 0.8 + 0.4 * r(rng), r(rng), r(rng) - 0.5, g.r_gas * (0.9 + 0.2 * r(rng)), 1e-4 * r(rng);
    x.UL = conservative<5>(WL, g);
    x.UR = conservative<5>(WR, g);
    const double a = 6.283 * r(rng);
    x.f = FaceMotion{Vec2(std::cos(a), std::sin(a)), 0.01 * r(rng)};
  }
  return s;
}

Gas gas() {
  Gas g;
  g.r_gas = 1.0 / (1.4 * 0.04);
  return g;
}

void BM_RoeFlux(benchmark::State& st) {
  const Gas g = gas();
  const auto s = samples(g);
  const RoeOptions opt;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ & 255];
    benchmark::DoNotOptimize(roe_flux<5>(x.UL, x.UR, x.f, g, opt));
  }
}
BENCHMARK(BM_RoeFlux);

/// Times a Roe Jacobian function `jac(UL, UR, f, g, opt, F, JL, JR)` over the samples.
template <class Jac>
void roe_jacobian_loop(benchmark::State& st, Jac&& jac) {
  const Gas g = gas();
  const auto s = samples(g);
  const RoeOptions opt;
  Vec<5> F;
  Mat<5> JL, JR;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ & 255];
    jac(x.UL, x.UR, x.f, g, opt, F, JL, JR);
    benchmark::DoNotOptimize(JL.data());
    benchmark::DoNotOptimize(JR.data());
  }
}
void BM_RoeFluxJacobian(benchmark::State& st) {
  roe_jacobian_loop(st, roe_flux_jacobian<5>);
}
BENCHMARK(BM_RoeFluxJacobian);
void BM_RoeFluxJacobianAllDual(benchmark::State& st) {
  roe_jacobian_loop(st, roe_flux_jacobian_ad<5>);
}
BENCHMARK(BM_RoeFluxJacobianAllDual);

void BM_HllcFluxJacobian(benchmark::State& st) {
  const Gas g = gas();
  const auto s = samples(g);
  Vec<5> F;
  Mat<5> JL, JR;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ & 255];
    hllc_flux_jacobian<5>(x.UL, x.UR, x.f, g, F, JL, JR);
    benchmark::DoNotOptimize(JL.data());
    benchmark::DoNotOptimize(JR.data());
  }
}
BENCHMARK(BM_HllcFluxJacobian);

/// Times a compact viscous Jacobian function (signature of viscous_flux_compact_jacobian).
template <class Jac>
void viscous_jacobian_loop(benchmark::State& st, Jac&& jac) {
  const Gas g = gas();
  const auto s = samples(g);
  ViscosityLaw visc;
  visc.mu_inf = 1e-5;
  const SaConstants sa;
  Gradients avg = Gradients::Constant(0.1);
  Vec<5> F;
  Mat<5> JL, JR;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ & 255];
    jac(x.UL, x.UR, avg, Vec2(0.01, 0.002), x.f.n, g, visc, sa, F, JL, JR);
    benchmark::DoNotOptimize(JL.data());
    benchmark::DoNotOptimize(JR.data());
  }
}
void BM_ViscousCompactJacobian(benchmark::State& st) {
  viscous_jacobian_loop(st, viscous_flux_compact_jacobian<5>);
}
BENCHMARK(BM_ViscousCompactJacobian);
void BM_ViscousCompactJacobianAllDual(benchmark::State& st) {
  viscous_jacobian_loop(st, viscous_flux_compact_jacobian_ad<5>);
}
BENCHMARK(BM_ViscousCompactJacobianAllDual);

void BM_SaSourceJacobian(benchmark::State& st) {
  const Gas g = gas();
  const auto s = samples(g);
  ViscosityLaw visc;
  visc.mu_inf = 1e-5;
  const SaConstants sa;
  const SaSourceInputs in{30.0, 0.01, 0.01, 0.02};
  double q;
  Vec<5> dq;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& x = s[i++ & 255];
    sa_source_jacobian(x.UL, in, g, visc, sa, SaVariant::noft2, q, dq);
    benchmark::DoNotOptimize(dq.data());
  }
}
BENCHMARK(BM_SaSourceJacobian);

}  // namespace

BENCHMARK_MAIN();
