// Free-stream preservation on moving meshes (docs/verification-targets.md §5): a uniform flow on
// a mesh without walls, moved by the blended plunge (random amplitudes) and by a non-rigid
// analytic motion, stays uniform to round-off with BDF1 and variable-step BDF2 for every
// equation including nu_tilde.
#include <gtest/gtest.h>

#include <random>

#include "ale/motion.hpp"
#include "mesh/structured.hpp"
#include "solver/time/bdf.hpp"
#include "tests/unit/flow/flow_case.hpp"

namespace {

struct AleCase {
  mesh::Mesh2D mesh;
  std::unique_ptr<flow::FiniteVolume> fv;
};

AleCase make(flow::Physics physics) {
  AleCase s;
  s.mesh = mesh::box(1.0, 12, mesh::CellPattern::mixed, 0.2);
  const std::string phys = physics == flow::Physics::rans_sa ? "rans_sa" : "laminar";
  s.fv = flow::ftest::make_finite_volume(
      s.mesh, "[flow]\nphysics = \"" + phys +
                  "\"\nmach = 0.2\nreynolds = 1e5\nalpha_deg = 15\n[bc.farfield]\ntype = "
                  "\"farfield\"\n");
  return s;
}

/// Max over cells and equations of |U - U_inf| / scale, scale = max(|U_inf,k|, rho_inf).
double deviation(const Eigen::VectorXd& U, const Eigen::VectorXd& Uinf, int nv) {
  double d = 0;
  for (int k = 0; k < nv; ++k) {
    const double scale =
        std::max(std::abs(Uinf[k]), k == nv - 1 && nv == 5 ? std::abs(Uinf[k]) : 1e-300);
    for (int i = 0; i < U.size() / nv; ++i)
      d = std::max(d, std::abs(U[i * nv + k] - Uinf[k]) / scale);
  }
  return d;
}

flow::TimeOptions options(const std::string& scheme, double dt) {
  flow::TimeOptions o;
  o.scheme = scheme;
  o.dt = dt;
  o.newton.cfl_initial = 1e6;
  o.newton.cfl_max = 1e12;
  o.newton.max_iterations = 5;
  o.newton.orders = 12;
  o.newton.residual_floor = 1e-13;
  return o;
}

}  // namespace

class FreeStream : public ::testing::TestWithParam<std::tuple<flow::Physics, std::string, double>> {
};

TEST_P(FreeStream, PreservedUnderBlendedPlungeAndAnalyticMotion) {
  const auto [physics, scheme, dt] = GetParam();
  AleCase s = make(physics);
  const int nv = s.fv->n_var();
  const Eigen::VectorXd U0 = s.fv->freestream_field();
  const std::vector<mesh::Vec2> x0 = s.mesh.nodes;

  // 1. Blended plunge at full amplitude with a seeded random amplitude sequence (ramped).
  ale::BlendedPlunge plunge({mesh::Vec2(0.1, -0.05), mesh::Vec2(0.3, -1.0), 0.2, 0.7}, x0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> amp(0.0, 0.15);
  std::vector<double> h{0.0};
  for (int i = 0; i < 40; ++i) h.push_back(amp(rng));
  const double sample = 2 * dt;
  auto plunge_motion = [&](double t, std::vector<mesh::Vec2>& x) {
    const int k = std::min<int>(static_cast<int>(t / sample), static_cast<int>(h.size()) - 2);
    const double f = t / sample - k;
    plunge.positions(h[k] + f * (h[k + 1] - h[k]), x);
  };
  {
    flow::BdfIntegrator integ(*s.fv, s.mesh, options(scheme, dt), {});
    integ.initialize(0.0, U0);
    double worst = 0;
    // Variable steps: alternate dt and 0.6 dt to exercise omega != 1.
    for (int n = 0; n < 30; ++n) {
      integ.step(n % 3 == 2 ? 0.6 * dt : dt, plunge_motion);
      worst = std::max(worst, deviation(integ.state(), U0.head(nv), nv));
    }
    EXPECT_LT(worst, 1e-12) << "blended plunge";
    // The mesh really moved.
    double moved = 0;
    for (int i = 0; i < s.mesh.n_nodes(); ++i)
      moved = std::max(moved, (s.mesh.nodes[i] - x0[i]).norm());
    EXPECT_GT(moved, 1e-3);
  }
  // 2. Non-rigid analytic motion on the same mesh.
  s.mesh.nodes = x0;
  s.mesh.update_geometry();
  s.fv->update_geometry();
  ale::AnalyticWave wave{0.08, 2.0, 2.0 * M_PI, mesh::Vec2(1.0, 0.8)};
  flow::BdfIntegrator integ(*s.fv, s.mesh, options(scheme, dt), {});
  integ.initialize(0.0, U0);
  double worst = 0;
  for (int n = 0; n < 30; ++n) {
    integ.step(dt, [&](double t, std::vector<mesh::Vec2>& x) { wave.positions(t, x0, x); });
    worst = std::max(worst, deviation(integ.state(), U0.head(nv), nv));
  }
  EXPECT_LT(worst, 1e-12) << "analytic wave";
}

INSTANTIATE_TEST_SUITE_P(
    Ale, FreeStream,
    ::testing::Values(std::make_tuple(flow::Physics::rans_sa, std::string("bdf2"), 0.03),
                      std::make_tuple(flow::Physics::rans_sa, std::string("bdf2"), 0.3),
                      std::make_tuple(flow::Physics::rans_sa, std::string("bdf1"), 0.03),
                      std::make_tuple(flow::Physics::laminar, std::string("bdf2"), 0.1)));
