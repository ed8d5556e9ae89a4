// Boundary states: defining properties and exact Jacobians dU_b/dU_i against central finite
// differences (row-relative tolerance 1e-6, see test_physics_inviscid.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "solver/physics/boundary.hpp"
#include "solver/physics/inviscid.hpp"
#include "test_physics_util.hpp"

namespace flow {
namespace {

const Freestream kFs = Freestream::make(0.2, 1e5, 3.0, 300.0);

template <class F>
void expect_jacobian(F&& f, const Vec<5>& Ui, const Mat<5>& J) {
  const auto fv = [&](const Vec<5>& u) { return f(u); };
  EXPECT_LT(ptest::rel_error(J, ptest::fd_jacobian<5, 5>(fv, Ui)), 1e-6);
}

TEST(PhysicsBoundary, WallStateHasZeroMassFlux) {
  const Gas& g = kFs.gas;
  std::mt19937 rng(41);
  for (int t = 0; t < 20; ++t) {
    const Vec<5> Ui = conservative<5>(ptest::random_primitive<5>(rng, g), g);
    const Vec2 n = ptest::random_normal(rng);
    const Vec2 uw(0.1 * std::sin(t), 0.2 * std::cos(t));
    Mat<5> J;
    const Vec<5> Ub = wall_state<5>(Ui, uw, g, J);
    const Vec<5> Wb = primitive<5>(Ub, g), Wi = primitive<5>(Ui, g);
    EXPECT_NEAR(Wb[1], uw[0], 1e-14);
    EXPECT_NEAR(Wb[2], uw[1], 1e-14);
    EXPECT_NEAR(Wb[3], Wi[3], 1e-12);
    EXPECT_NEAR(Wb[0], Wi[0], 1e-14);
    EXPECT_DOUBLE_EQ(Ub[4], 0.0);
    const FaceMotion f{n, uw.dot(n)};
    const Vec<5> F = physical_flux<5>(Ub, f, g);
    EXPECT_NEAR(F[0], 0.0, 1e-15);
    EXPECT_NEAR(F[4], 0.0, 1e-18);
    EXPECT_NEAR(F[1], Wi[3] * n[0], 1e-12);       // pressure only
    EXPECT_NEAR(F[3], Wi[3] * uw.dot(n), 1e-12);  // work of the moving wall
    expect_jacobian([&](const Vec<5>& u) { return wall_state<5>(u, uw, g); }, Ui, J);
  }
}

TEST(PhysicsBoundary, FarfieldKeepsFreestreamAndJacobian) {
  const Gas& g = kFs.gas;
  const Vec<5> Winf = kFs.primitive<5>();
  const Vec<5> Uinf = kFs.conservative<5>();
  std::mt19937 rng(42);
  for (int t = 0; t < 40; ++t) {
    const Vec2 n = ptest::random_normal(rng);  // inflow and outflow faces
    Mat<5> J;
    const Vec<5> Ub = farfield_state<5>(Uinf, n, 0.0, Winf, g, J);
    EXPECT_LT((Ub - Uinf).cwiseAbs().maxCoeff(), 1e-12 * Uinf.cwiseAbs().maxCoeff());
    // Perturbed interior: Jacobian vs FD (subsonic in- and outflow branches).
    const Vec<5> Wi = ptest::random_primitive<5>(rng, g, 1.2, 1e-5, 1e-4);
    const Vec<5> Ui = conservative<5>(Wi, g);
    const double vgn = 0.05 * std::sin(t);
    const Vec<5> Ub2 = farfield_state<5>(Ui, n, vgn, Winf, g, J);
    expect_jacobian([&](const Vec<5>& u) { return farfield_state<5>(u, n, vgn, Winf, g); }, Ui, J);
    // The outgoing invariant is the interior one, the incoming one the freestream's.
    const Vec<5> Wb = primitive<5>(Ub2, g);
    const double cb = sound_speed(Wb[0], Wb[3], g), ci = sound_speed(Wi[0], Wi[3], g);
    const double vb = Wb.segment<2>(1).dot(n) - vgn, vi = Wi.segment<2>(1).dot(n) - vgn;
    const double vinf = Winf.segment<2>(1).dot(n) - vgn;
    EXPECT_NEAR(vb + 5.0 * cb, vi + 5.0 * ci, 1e-11);
    EXPECT_NEAR(vb - 5.0 * cb, vinf - 5.0 * 5.0, 1e-11);  // c_inf = 5 at M = 0.2
  }
  // Supersonic outflow takes the interior state.
  Vec<5> Ws = Winf;
  Ws[1] = 8.0;
  const Vec<5> Us = conservative<5>(Ws, g);
  EXPECT_LT((farfield_state<5>(Us, Vec2(1, 0), 0.0, Winf, g) - Us).norm(), 1e-14);
}

TEST(PhysicsBoundary, PointVortexCirculationAndInvariants) {
  const Gas& g = kFs.gas;
  PointVortex pv{true, 1.1, 1.0, Vec2(0.25, 0.0)};
  // Circulation on a circle about the vortex: the compressibility factor integrates to 1,
  // int_0^2pi beta/(1 - M^2 sin^2) dtheta = 2 pi, so the circulation is exactly -Gamma.
  const double radius = 20.0;
  const int npts = 4000;
  double circ = 0.0;
  for (int i = 0; i < npts; ++i) {
    const double th = 2.0 * std::numbers::pi * (i + 0.5) / npts;
    const Vec2 x = pv.center + radius * Vec2(std::cos(th), std::sin(th));
    const Vec<5> W = farfield_primitive<5>(kFs, x, pv);
    circ += (W[1] * -std::sin(th) + W[2] * std::cos(th)) * radius * 2.0 * std::numbers::pi / npts;
    // Total enthalpy and entropy are those of the freestream.
    EXPECT_NEAR(total_enthalpy<5>(W, g), total_enthalpy<5>(kFs.primitive<5>(), g), 1e-10);
    EXPECT_NEAR(W[3] / std::pow(W[0], 1.4), kFs.p, 1e-10);
  }
  EXPECT_NEAR(circ, -0.5 * 1.1, 1e-10);
  // CL = 0 or disabled: plain freestream.
  pv.cl = 0.0;
  EXPECT_LT((farfield_primitive<5>(kFs, Vec2(3, 4), pv) - kFs.primitive<5>()).norm(), 1e-14);
}

TEST(PhysicsBoundary, SubsonicInflowRecoversTotals) {
  const Gas& g = kFs.gas;
  const InflowData in{1.02828 * kFs.p, 1.008, Vec2(1, 0), 3e-5};
  std::mt19937 rng(43);
  for (int t = 0; t < 20; ++t) {
    Vec<5> Wi = ptest::random_primitive<5>(rng, g);
    Wi[3] = kFs.p * (0.98 + 0.04 * (t / 20.0));  // p < p0
    const Vec<5> Ui = conservative<5>(Wi, g);
    Mat<5> J;
    const Vec<5> Ub = inflow_state<5>(Ui, in, g, J);
    const Vec<5> Wb = primitive<5>(Ub, g);
    EXPECT_NEAR(total_pressure<5>(Wb, g), in.total_pressure, 1e-11);
    EXPECT_NEAR(total_temperature<5>(Wb, g), in.total_temperature, 1e-12);
    EXPECT_NEAR(Wb[3], Wi[3], 1e-12);
    EXPECT_NEAR(Wb[2], 0.0, 1e-15);
    EXPECT_NEAR(Wb[4], 3e-5, 1e-18);
    expect_jacobian([&](const Vec<5>& u) { return inflow_state<5>(u, in, g); }, Ui, J);
  }
  // Freestream interior with the freestream totals gives back the freestream state.
  const Freestream fs0 = Freestream::make(0.2, 1e5, 0.0, 300.0);
  const InflowData in0{total_pressure<5>(fs0.primitive<5>(), g), 1.008, Vec2(1, 0), 3e-5};
  const Vec<5> Ub0 = inflow_state<5>(fs0.conservative<5>(), in0, g);
  EXPECT_LT((Ub0 - fs0.conservative<5>()).norm(), 1e-11);
}

TEST(PhysicsBoundary, SubsonicInflowStagnatesWithAFiniteJacobian) {
  // Interior pressure above p0 (back-flow start-up): the inflow stagnates (M = 0, the state is
  // at rest with T = T0) and the Jacobian stays finite (it was inf/NaN from sqrt(0)).
  const Gas& g = kFs.gas;
  const InflowData in{1.01 * kFs.p, 1.008, Vec2(1, 0), 3e-5};
  Vec<5> Wi = kFs.primitive<5>();
  Wi[3] = 1.05 * kFs.p;
  Mat<5> J;
  const Vec<5> Wb = primitive<5>(inflow_state<5>(conservative<5>(Wi, g), in, g, J), g);
  EXPECT_EQ(Wb[1], 0.0);
  EXPECT_EQ(Wb[2], 0.0);
  EXPECT_NEAR(Wb[3], Wi[3], 1e-12);
  EXPECT_TRUE(J.allFinite()) << J;
}

TEST(PhysicsBoundary, OutflowAndSymmetry) {
  const Gas& g = kFs.gas;
  std::mt19937 rng(44);
  for (int t = 0; t < 20; ++t) {
    const Vec<5> Wi = ptest::random_primitive<5>(rng, g);
    const Vec<5> Ui = conservative<5>(Wi, g);
    const Vec2 n = ptest::random_normal(rng);
    Mat<5> J;
    const Vec<5> Ub = outflow_state<5>(Ui, n, 0.0, kFs.p, g, J);
    const Vec<5> Wb = primitive<5>(Ub, g);
    EXPECT_NEAR(Wb[3], kFs.p, 1e-12);
    EXPECT_LT((Wb.segment<3>(0) - Wi.segment<3>(0)).norm(), 1e-13);
    expect_jacobian([&](const Vec<5>& u) { return outflow_state<5>(u, n, 0.0, kFs.p, g); }, Ui, J);
    const Vec<5> Us = symmetry_state<5>(Ui, n, J);
    EXPECT_NEAR(primitive<5>(Us, g).segment<2>(1).dot(n), -Wi.segment<2>(1).dot(n), 1e-13);
    EXPECT_NEAR(roe_flux<5>(Ui, Us, FaceMotion{n, 0.0}, g)[0], 0.0, 1e-13);
    expect_jacobian([&](const Vec<5>& u) { return symmetry_state<5>(u, n); }, Ui, J);
  }
}

}  // namespace
}  // namespace flow
