// Temporal order of BDF2 on a moving mesh (issue 4, verification 2).
//
// The flow: an isentropic vortex carried by the free stream, an exact unsteady solution of the
// Euler equations (no source term needed), on a box whose interior nodes move by a non-rigid
// analytic wave, so the grid velocity is non-zero where the solution has its gradients. The
// same spatial discretization (mesh, motion x(X, t), second-order fluxes) is advanced to the
// same end time with dt, dt/2, dt/4, dt/8. Differences between successive solutions,
// d_k = max over cells and equations of |U(dt_k) - U(dt_k / 2)| / |U_inf| (each equation
// scaled by its free-stream magnitude, the x-momentum's by |rho u_inf| = 1), remove the spatial
// error exactly, and the observed order is log2(d_k / d_{k+1}); asymptotically it is the order of
// the time integrator on this moving mesh (BDF2 with a BDF1 first step, whose O(dt^2) local error
// keeps the global order 2). The issue asks for >= 1.9. The error against the exact vortex is
// reported too: it is dominated by the spatial error of the 32 x 32 mesh, and shows that the
// solution is the vortex.
//
// Newton is converged to 1e-12 relative (1e-13 floor), far below the smallest difference
// (~1e-6), so the algebraic error does not enter the ratios.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "ale/motion.hpp"
#include "mesh/structured.hpp"
#include "solver/time/bdf.hpp"
#include "tests/unit/flow/flow_case.hpp"

namespace {

constexpr double kGamma = 1.4;
constexpr double kMach = 0.2;
constexpr double kAlphaDeg = 15.0;
constexpr double kRadius = 0.15;   // vortex radius R
constexpr double kStrength = 0.3;  // peak swirl speed / c_inf at r = R
constexpr double kT = 0.2;         // end time
const mesh::Vec2 kCentre0(-0.2, -0.1);

/// Primitive state (rho, u, v, p) of the isentropic vortex at (x, y) and time t: a steady vortex
/// in the frame moving with the free stream (rho_inf = 1, |u_inf| = 1, p_inf = 1/(gamma M^2)).
/// Swirl v_theta = s c_inf r/R exp((1 - r^2/R^2)/2); radial balance of an isentropic flow,
/// dh/dr = v_theta^2 / r, gives T/T_inf = 1 - (gamma - 1)/2 s^2 exp(1 - r^2/R^2), and
/// rho/rho_inf = (T/T_inf)^(1/(gamma-1)), p/p_inf = (T/T_inf)^(gamma/(gamma-1)).
std::array<double, 4> vortex(double x, double y, double t) {
  const double a = kAlphaDeg * std::numbers::pi / 180.0;
  const double uinf = std::cos(a), vinf = std::sin(a);
  const double pinf = 1.0 / (kGamma * kMach * kMach), cinf = 1.0 / kMach;
  const double dx = x - (kCentre0.x() + uinf * t), dy = y - (kCentre0.y() + vinf * t);
  const double r2 = (dx * dx + dy * dy) / (kRadius * kRadius);
  const double g = std::exp(0.5 * (1.0 - r2));
  const double vs = kStrength * cinf / kRadius * g;  // v_theta / r
  const double T = 1.0 - 0.5 * (kGamma - 1.0) * kStrength * kStrength * g * g;
  const double rho = std::pow(T, 1.0 / (kGamma - 1.0));
  return {rho, uinf - vs * dy, vinf + vs * dx, pinf * std::pow(T, kGamma / (kGamma - 1.0))};
}

struct VortexRun {
  Eigen::VectorXd U;       // conservative state at kT
  Eigen::VectorXd scale;   // per-equation free-stream magnitude
  double exact_error = 0;  // L2 (area-weighted) density error against the vortex at kT
  long newton = 0;
};

VortexRun advance(int n_steps) {
  mesh::Mesh2D m = mesh::box(1.0, 32, mesh::CellPattern::mixed, 0.2);
  const auto system = flow::ftest::make_finite_volume(
      m,
      "[flow]\nphysics = \"euler\"\nmach = 0.2\nalpha_deg = 15\n[bc.farfield]\ntype = "
      "\"farfield\"\n");
  flow::FiniteVolume& fv = *system;
  const int nv = fv.n_var();
  const std::vector<mesh::Vec2> x0 = m.nodes;
  // Interior nodes move (sin(pi x) sin(pi y) vanishes on the box sides); peak displacement 0.05,
  // peak grid speed 0.05 * 4 pi = 0.63 of the free stream.
  const ale::AnalyticWave wave{0.05, 1.0, 4.0 * std::numbers::pi, mesh::Vec2(0.6, 0.8)};

  Eigen::VectorXd W(m.n_cells() * nv), U;
  for (int c = 0; c < m.n_cells(); ++c) {
    const auto w = vortex(m.cell_centroid[c].x(), m.cell_centroid[c].y(), 0.0);
    for (int k = 0; k < nv; ++k) W[c * nv + k] = w[k];
  }
  fv.to_conservative_field(W, U);

  flow::TimeOptions o;
  o.scheme = "bdf2";
  o.dt = kT / n_steps;
  o.newton.cfl_initial = 1e6;
  o.newton.cfl_max = 1e12;
  o.newton.max_iterations = 20;
  o.newton.orders = 12;
  o.newton.residual_floor = 1e-13;
  o.newton.gmres_tolerance = 1e-10;
  o.newton.gmres_tolerance_max = 0.0;
  flow::BdfIntegrator integ(fv, m, o, {});
  integ.initialize(0.0, U);
  VortexRun run;
  for (int n = 0; n < n_steps; ++n) {
    const flow::BdfStepReport rep =
        integ.step(o.dt, [&](double t, std::vector<mesh::Vec2>& x) { wave.positions(t, x0, x); });
    run.newton += rep.newton_iterations;
  }
  EXPECT_NEAR(integ.time(), kT, 1e-12);
  run.U = integ.state();
  const Eigen::VectorXd Uinf = fv.freestream_field().head(nv);
  run.scale =
      Uinf.cwiseAbs().cwiseMax(1.0);  // rho_inf = 1, rho u_inf, rho v_inf (at least 1), rho E_inf
  double e2 = 0, area = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    const auto w = vortex(m.cell_centroid[c].x(), m.cell_centroid[c].y(), kT);
    e2 += m.cell_area[c] * std::pow(run.U[c * nv] - w[0], 2);
    area += m.cell_area[c];
  }
  run.exact_error = std::sqrt(e2 / area);
  return run;
}

}  // namespace

TEST(TimeOrder, Bdf2IsSecondOrderOnAMovingMeshWithAnIsentropicVortex) {
  const int steps[] = {10, 20, 40, 80};
  std::vector<VortexRun> runs;
  for (int n : steps) runs.push_back(advance(n));
  std::vector<double> d;
  for (std::size_t k = 0; k + 1 < runs.size(); ++k) {
    const Eigen::VectorXd diff = runs[k].U - runs[k + 1].U;
    double worst = 0;
    const int nv = static_cast<int>(runs[k].scale.size());
    for (Eigen::Index i = 0; i < diff.size(); ++i)
      worst = std::max(worst, std::abs(diff[i]) / runs[k].scale[i % nv]);
    d.push_back(worst);
  }
  for (std::size_t k = 0; k < runs.size(); ++k)
    std::printf("dt = %.5f: %ld Newton iterations, density error against the exact vortex %.3e\n",
                kT / steps[k], runs[k].newton, runs[k].exact_error);
  for (std::size_t k = 0; k < d.size(); ++k)
    std::printf("max |U(dt) - U(dt/2)| / |U_inf| at dt = %.5f: %.3e%s\n", kT / steps[k], d[k],
                k == 0 ? "" : ("  order " + std::to_string(std::log2(d[k - 1] / d[k]))).c_str());
  ASSERT_GT(d.back(), 1e-9) << "differences at round-off: the test would not measure an order";
  const double order_fine = std::log2(d[1] / d[2]);
  const double order_coarse = std::log2(d[0] / d[1]);
  EXPECT_GE(order_fine, 1.9);
  EXPECT_GE(order_coarse, 1.7);
  EXPECT_LT(order_fine, 2.3) << "above 2: not in the asymptotic range";
}
