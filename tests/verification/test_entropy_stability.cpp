// Linear stability of the unlimited second-order scheme on the generated level-0 bleed mesh.
//
// Uniform flow (Euler, M = 0.2, alpha = 0) is an exact steady solution when every boundary tag is
// a far field, so a small density perturbation at constant pressure and velocity (an entropy
// wave) obeys the linearised scheme: it is advected downstream and damped by the upwind
// dissipation. With face-neighbour least-squares gradients on the triangles, that operator has
// eigenvalues with Re > 0 localized at single triangles (at this flow direction near (0.55,
// -0.065) and (0.013, -0.05), growth rates about 6 and 14 per time unit); the same mode made the
// density of cell 6291 of the level-0 mesh collapse in the NACA 4412 runs. With the vertex
// stencil (the default) there is none. Those modes sat at badly shaped triangles of the layer
// edge: on the smoothed mesh (session 9, triangles >= 30 deg) the face stencil damps too.
//
// Measured (BDF1, dt = 0.03, perturbation 1e-4 in the cells within 1.5 chords of mid-chord): with
// the vertex stencil the largest |rho - 1| falls to 3.6e-5 in 25 steps (t = 0.75), with the face
// stencil to 4.2e-5; on the session-8 mesh the face stencil grew to 7.3e-3 after 11 steps and
// 0.128 after 16. The threshold (below the initial value) is about the sign of the growth rate,
// not its size.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "mesh/generator.hpp"
#include "mesh/mesh_config.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/time/bdf.hpp"

namespace {

constexpr int kSteps = 25;

struct Growth {
  double initial = 0.0;
  double final = 0.0;
  int worst_cell = -1;
};

mesh::Mesh2D level0_mesh() {
  auto mcfg = core::Config::parse("[mesh]\nlevel = 0\n", "test.toml");
  return mesh::generate_mesh(mesh::parse_mesh_config(mcfg.root().sub("mesh", "mesh"))).mesh;
}

Growth entropy_perturbation_growth(flow::GradientStencil stencil, mesh::Mesh2D mesh,
                                   mesh::Vec2 centre = {0.5, 0.0}) {
  auto fcfg = core::Config::parse("[flow]\nphysics = \"euler\"\nmach = 0.2\nalpha_deg = 0.0\n",
                                  "test.toml");
  const flow::FlowConfig flow = flow::parse_flow_config(fcfg.root().sub("flow", "flow"));
  auto ncfg = core::Config::parse("[numerics]\ngradient = \"hybrid\"\n", "test.toml");
  flow::NumericsConfig num = flow::parse_numerics_config(ncfg.root().sub("numerics", "numerics"));
  num.gradient_stencil = stencil;
  std::vector<std::unique_ptr<flow::BoundaryCondition>> bcs;
  for (std::size_t t = 0; t < mesh.tags.size(); ++t)
    bcs.push_back(flow::make_boundary_condition("type = \"farfield\"", flow));
  flow::FiniteVolume fv(mesh, flow, num, std::move(bcs));

  const int nc = fv.n_cells(), nv = fv.n_var();
  Eigen::VectorXd W;
  fv.to_primitive_field(fv.freestream_field(), W);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double amplitude = 1e-4;
  for (int c = 0; c < nc; ++c)
    if ((mesh.cell_centroid[c] - centre).norm() < 1.5) W[c * nv] *= 1.0 + amplitude * unit(rng);
  Eigen::VectorXd U0;
  fv.to_conservative_field(W, U0);

  const auto max_density_deviation = [&](const Eigen::VectorXd& U, int* where) {
    double d = 0.0;
    for (int c = 0; c < nc; ++c)
      if (std::abs(U[c * nv] - 1.0) > d) {
        d = std::abs(U[c * nv] - 1.0);
        if (where) *where = c;
      }
    return d;
  };

  flow::TimeOptions opt;
  opt.scheme = "bdf1";
  opt.dt = 0.03;
  opt.newton = flow::SteadyOptions::unsteady_defaults();
  opt.newton.residual_floor = 0.0;
  flow::BdfIntegrator integ(fv, mesh, opt, {});
  integ.initialize(0.0, U0);
  Growth g;
  g.initial = max_density_deviation(U0, nullptr);
  for (int n = 0; n < kSteps; ++n) {
    const flow::BdfStepReport r = integ.step(opt.dt, {});
    const double d = max_density_deviation(integ.state(), nullptr);
    if (n % 5 == 0)
      std::printf("  step %d: newton %d, max |rho - 1| %.3g\n", n + 1, r.newton_iterations, d);
    if (d > 1e3 * g.initial) break;  // grown beyond doubt; the nonlinear run would fail later
  }
  g.final = max_density_deviation(integ.state(), &g.worst_cell);
  std::printf("stencil %s: max |rho - 1| %.3g -> %.3g at t = %.2f (%s)\n",
              stencil == flow::GradientStencil::vertex ? "vertex" : "face", g.initial, g.final,
              integ.time(), fv.describe_cell(g.worst_cell).c_str());
  return g;
}

}  // namespace

TEST(EntropyStability, VertexStencilDampsPerturbations) {
  const Growth g = entropy_perturbation_growth(flow::GradientStencil::vertex, level0_mesh());
  EXPECT_LT(g.final, g.initial);
}

TEST(EntropyStability, FaceStencilDampsPerturbationsOnTheSmoothedMesh) {
  // The face stencil grew on the level-0 mesh of session 8 (triangles down to 18.75 deg at the
  // layer edge: 1e-4 -> 0.128 in 16 steps at cell 6664). Since the layer edge and the Steiner
  // points are smoothed it decays there too (1e-4 -> 4.2e-5 in 25 steps, measured 2026-12-17), so
  // the growing modes need badly shaped triangles. The vertex stencil stays the default: it does
  // not depend on the mesh being good (MMS orders in docs/numerics-steady.md section 8).
  const Growth g = entropy_perturbation_growth(flow::GradientStencil::face, level0_mesh());
  EXPECT_LT(g.final, g.initial);
}
