// FiniteVolume: free-stream preservation, conservation, source quadrature, first-order
// Jacobian against finite differences (all BC types), OpenMP determinism, wall shear and
// forces, and the residual cost per cell.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "mesh/renumber.hpp"
#include "mesh/structured.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/numerics/flow_config.hpp"
#include "solver/numerics/forces.hpp"
#include "solver/time/steady.hpp"

namespace {

flow::FlowConfig make_flow(const std::string& physics, double mach, double re, double alpha,
                           const std::string& extra = "") {
  core::Config cfg =
      core::Config::parse("[flow]\nphysics = \"" + physics + "\"\nmach = " + std::to_string(mach) +
                              "\nreynolds = " + std::to_string(re) +
                              "\nalpha_deg = " + std::to_string(alpha) + "\n" + extra,
                          "test.toml");
  return flow::parse_flow_config(cfg.root().sub("flow", "flow"));
}

flow::NumericsConfig make_numerics(const std::string& body = "") {
  core::Config cfg = core::Config::parse("[numerics]\n" + body, "test.toml");
  return flow::parse_numerics_config(cfg.root().sub("numerics", "numerics"));
}

/// One BC per mesh tag from TOML bodies given in tag order.
std::vector<std::unique_ptr<flow::BoundaryCondition>> make_bcs(
    const std::vector<std::string>& bodies, const flow::FlowConfig& f) {
  std::vector<std::unique_ptr<flow::BoundaryCondition>> v;
  for (const auto& b : bodies) v.push_back(flow::make_boundary_condition(b, f));
  return v;
}

/// Unit square of nx x ny mixed cells, nodes perturbed by 0.2 of the spacing.
mesh::Mesh2D perturbed_rectangle(int nx, int ny) {
  mesh::RectangleSpec spec;
  spec.nx = nx;
  spec.ny = ny;
  spec.pattern = mesh::CellPattern::mixed;
  spec.perturbation = 0.2;
  return mesh::rectangle(spec);
}

/// The wall distance of the tags whose condition is a wall (none: nothing to do).
void add_wall_distance(mesh::Mesh2D& m,
                       const std::vector<std::unique_ptr<flow::BoundaryCondition>>& bcs) {
  std::vector<std::string> walls;
  for (int t = 0; t < m.n_tags(); ++t)
    if (bcs[t]->is_wall()) walls.push_back(m.tags[t]);
  if (!walls.empty()) m.compute_wall_distance(walls);
}

/// Smooth non-uniform state around the freestream (primitive perturbations of a few percent).
Eigen::VectorXd smooth_field(const flow::FiniteVolume& fv, double amp) {
  const auto& m = fv.mesh();
  const int nv = fv.n_var();
  const flow::Freestream& fs = fv.flow_config().freestream;
  Eigen::VectorXd W(fv.n_unknowns());
  for (int c = 0; c < m.n_cells(); ++c) {
    const double x = m.cell_centroid[c][0], y = m.cell_centroid[c][1];
    W[c * nv + 0] = fs.rho * (1.0 + amp * std::sin(2.1 * x + 0.7 * y));
    W[c * nv + 1] = fs.u + amp * std::cos(1.3 * x - 2.2 * y);
    W[c * nv + 2] = fs.v + amp * std::sin(0.9 * x + 1.7 * y + 0.3);
    W[c * nv + 3] = fs.p * (1.0 + 0.6 * amp * std::cos(1.1 * x + 2.5 * y));
    if (nv == 5) W[c * nv + 4] = fs.nu_tilde * (1.0 + 10.0 * amp * std::sin(3.0 * x * y + 1.0));
  }
  Eigen::VectorXd U;
  fv.to_conservative_field(W, U);
  return U;
}

// ---------------------------------------------------------------------------------------------
struct FsCase {
  std::string physics;
  mesh::CellPattern pattern;
  double perturbation;
};
class FreestreamPreservation : public ::testing::TestWithParam<FsCase> {};

TEST_P(FreestreamPreservation, UniformFlowHasZeroResidual) {
  const FsCase fc = GetParam();
  const mesh::Mesh2D m = mesh::box(5.0, 12, fc.pattern, fc.perturbation);
  const flow::FlowConfig f = make_flow(fc.physics, 0.2, 1e5, 7.0);
  for (const std::string lim : {"none", "venkatakrishnan"}) {
    flow::FiniteVolume fv(m, f, make_numerics("limiter = \"" + lim + "\"\n"),
                          make_bcs({"type = \"farfield\""}, f));
    const Eigen::VectorXd U = fv.freestream_field();
    Eigen::VectorXd R;
    fv.residual(U, R);
    // Scale: the pressure flux through a face, p_inf h.
    const double scale = f.freestream.p * 10.0 / 12.0;
    for (int k = 0; k < fv.n_var(); ++k) {
      double mx = 0.0;
      for (int c = 0; c < fv.n_cells(); ++c) mx = std::max(mx, std::abs(R[c * fv.n_var() + k]));
      EXPECT_LT(mx / (scale * (k == 4 ? f.freestream.nu_tilde : 1.0)), 1e-13)
          << fc.physics << " eq " << k << " limiter " << lim;
    }
    fv.residual_first_order(U, R);
    EXPECT_LT(R.cwiseAbs().maxCoeff() / scale, 1e-13);
  }
}

INSTANTIATE_TEST_SUITE_P(Physics, FreestreamPreservation,
                         ::testing::Values(FsCase{"euler", mesh::CellPattern::triangles, 0.25},
                                           FsCase{"laminar", mesh::CellPattern::mixed, 0.25},
                                           FsCase{"rans_sa", mesh::CellPattern::quads, 0.25},
                                           FsCase{"rans_sa", mesh::CellPattern::mixed, 0.2}));

// The point vortex's lift is relaxed: with point_vortex_relaxation w, each fed lift moves the
// vortex's by w of the difference (0 -> 0.5 -> 0.75 for two feeds of 1 at w = 0.5), so the
// far field equals that of an unrelaxed vortex (w = 1) fed 0.75 once. The unrelaxed feed
// (the lift taken whole) gave the NACA 0012 two-cycle of docs/verification-steady.md section 3.
TEST(PointVortex, LiftFeedIsRelaxed) {
  const mesh::Mesh2D m = mesh::box(5.0, 8, mesh::CellPattern::mixed, 0.2);
  const flow::FlowConfig f = make_flow("euler", 0.2, 1e5, 7.0);
  auto fv_with = [&](const std::string& w) {
    return flow::FiniteVolume(m, f, make_numerics(),
                              make_bcs({"type = \"farfield\"\npoint_vortex = true\n" + w}, f));
  };
  flow::FiniteVolume half = fv_with("point_vortex_relaxation = 0.5\n");
  flow::FiniteVolume whole = fv_with("point_vortex_relaxation = 1.0\n");
  flow::FiniteVolume dflt = fv_with("");
  const Eigen::VectorXd U = half.freestream_field();
  Eigen::VectorXd Rh, Rw, Rd, R0;
  whole.residual(U, R0);  // vortex of zero lift: the freestream
  half.set_lift_coefficient(1.0);
  half.set_lift_coefficient(1.0);
  dflt.set_lift_coefficient(1.0);
  dflt.set_lift_coefficient(1.0);
  whole.set_lift_coefficient(0.75);
  half.residual(U, Rh);
  whole.residual(U, Rw);
  dflt.residual(U, Rd);
  const double scale = (Rw - R0).cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-3);  // the vortex does move the far-field state (fluxes are O(1))
  EXPECT_LT((Rh - Rw).cwiseAbs().maxCoeff(), 1e-12 * scale);
  EXPECT_LT((Rd - Rw).cwiseAbs().maxCoeff(), 1e-12 * scale);  // the default is 0.5
  whole.set_lift_coefficient(1.0);                            // w = 1 takes the lift whole
  whole.residual(U, Rw);
  EXPECT_GT((Rh - Rw).cwiseAbs().maxCoeff(), 0.1 * scale);
}

// ---------------------------------------------------------------------------------------------
TEST(Conservation, SumOfResidualsIsBoundaryFlux) {
  mesh::RectangleSpec spec;
  spec.nx = 10;
  spec.ny = 8;
  spec.pattern = mesh::CellPattern::mixed;
  spec.perturbation = 0.2;
  const mesh::Mesh2D m = mesh::rectangle(spec);
  const flow::FlowConfig f = make_flow("laminar", 0.3, 200.0, 10.0);
  flow::FiniteVolume fv(m, f, make_numerics("limiter = \"venkatakrishnan\"\n"),
                        make_bcs({"type = \"farfield\"", "type = \"outflow\"", "type = \"wall\"",
                                  "type = \"symmetry\""},
                                 f));
  const Eigen::VectorXd U = smooth_field(fv, 0.05);
  Eigen::VectorXd R;
  fv.residual(U, R);
  const int nv = fv.n_var();
  for (int k = 0; k < nv; ++k) {
    double sum_r = 0.0, sum_b = 0.0, mag = 0.0;
    for (int c = 0; c < fv.n_cells(); ++c) {
      sum_r += R[c * nv + k];
      mag += std::abs(R[c * nv + k]);
    }
    for (int fi = m.n_interior_faces; fi < m.n_faces(); ++fi) sum_b += fv.face_flux()[fi * nv + k];
    EXPECT_NEAR(sum_r, sum_b, 1e-13 * (mag + 1.0)) << "eq " << k;
  }
  // The wall carries no mass flux.
  const int wall = m.find_tag("bottom");
  for (int fi = m.faces_begin(wall); fi < m.faces_end(wall); ++fi)
    EXPECT_EQ(fv.face_flux()[fi * nv], 0.0);
}

// ---------------------------------------------------------------------------------------------
TEST(Source, QuadratureIsExactForQuadratics) {
  mesh::RectangleSpec spec;
  spec.nx = 5;
  spec.ny = 4;
  spec.pattern = mesh::CellPattern::mixed;
  spec.perturbation = 0.25;
  const mesh::Mesh2D m = mesh::rectangle(spec);
  const flow::FlowConfig f = make_flow("euler", 0.3, 1e6, 0.0);
  flow::FiniteVolume fv(m, f, make_numerics(),
                        make_bcs({"type = \"farfield\"", "type = \"farfield\"",
                                  "type = \"farfield\"", "type = \"farfield\""},
                                 f));
  const Eigen::VectorXd U = smooth_field(fv, 0.02);
  Eigen::VectorXd R0, R1;
  fv.residual(U, R0);
  // S = (x^2, x y, y^2 + 1, 3 - x): integral over the unit square = (1/3, 1/4, 4/3, 5/2).
  fv.set_source([](double x, double y, double* s) {
    s[0] = x * x;
    s[1] = x * y;
    s[2] = y * y + 1.0;
    s[3] = 3.0 - x;
  });
  fv.residual(U, R1);
  const double exact[4] = {1.0 / 3.0, 0.25, 4.0 / 3.0, 2.5};
  for (int k = 0; k < 4; ++k) {
    double total = 0.0;
    for (int c = 0; c < fv.n_cells(); ++c) total += R0[c * 4 + k] - R1[c * 4 + k];
    EXPECT_NEAR(total, exact[k], 1e-13) << k;
  }
  // Per cell: x^2 over a single (perturbed) cell against a fine sub-triangulation is implied
  // by the exactness on every triangle; check one cell against the polygon moment formula.
  const int c = 7;
  const int o = m.cell_offsets[c];
  const int nn = m.cell_size(c);
  double ix2 = 0.0;  // integral of x^2 over the polygon (Green's theorem)
  for (int i = 0; i < nn; ++i) {
    const mesh::Vec2& a = m.nodes[m.cell_nodes[o + i]];
    const mesh::Vec2& b = m.nodes[m.cell_nodes[o + (i + 1) % nn]];
    const double cr = a[0] * b[1] - b[0] * a[1];
    ix2 += cr * (a[0] * a[0] + a[0] * b[0] + b[0] * b[0]) / 12.0;
  }
  EXPECT_NEAR(R0[c * 4] - R1[c * 4], ix2, 1e-14);
}

// ---------------------------------------------------------------------------------------------
struct JacCase {
  std::string physics;
  std::vector<std::string> bcs;  ///< left, right, bottom, top
  std::string numerics;
};
class FirstOrderJacobian : public ::testing::TestWithParam<JacCase> {};

TEST_P(FirstOrderJacobian, MatchesFiniteDifferences) {
  const JacCase jc = GetParam();
  mesh::Mesh2D m = perturbed_rectangle(4, 3);
  const flow::FlowConfig f = make_flow(jc.physics, 0.3, 50.0, 10.0);
  auto bcs = make_bcs(jc.bcs, f);
  add_wall_distance(m, bcs);
  flow::FiniteVolume fv(m, f, make_numerics(jc.numerics), std::move(bcs));
  // A moving grid (arbitrary face speeds) exercises the grid-velocity terms as well.
  std::vector<double> vg(m.n_faces());
  for (int i = 0; i < m.n_faces(); ++i) vg[i] = 0.05 * std::sin(1.0 + i) * m.face_length[i];
  if (jc.physics != "euler") fv.set_face_grid_speed(vg);
  const Eigen::VectorXd U0 = smooth_field(fv, 0.05);
  linalg::BlockSparseMatrix J = fv.pattern();
  fv.jacobian(U0, J);
  const Eigen::MatrixXd Ja = J.to_dense();
  const int n = fv.n_unknowns();
  Eigen::MatrixXd Jf(n, n);
  Eigen::VectorXd Up = U0, Um = U0, Rp, Rm;
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(std::abs(U0[j]), 1e-3);
    Up[j] = U0[j] + h;
    Um[j] = U0[j] - h;
    fv.residual_first_order(Up, Rp, &U0);
    fv.residual_first_order(Um, Rm, &U0);
    Jf.col(j) = (Rp - Rm) / (2.0 * h);
    Up[j] = Um[j] = U0[j];
  }
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const double scale = Jf.row(i).cwiseAbs().maxCoeff() + 1e-12;
    for (int j = 0; j < n; ++j) {
      const double err = std::abs(Ja(i, j) - Jf(i, j)) / scale;
      worst = std::max(worst, err);
      // Entries outside the pattern must be zero in the FD Jacobian too (compact stencil).
      if (J.find_slot(i / fv.n_var(), j / fv.n_var()) < 0) {
        EXPECT_EQ(Jf(i, j), 0.0);
      }
    }
  }
  EXPECT_LT(worst, 1e-6) << jc.physics;
}

const std::vector<std::string> kBcsA = {
    "type = \"inflow\"\ntotal_pressure_ratio = 1.1\ntotal_temperature_ratio = 1.02",
    "type = \"outflow\"", "type = \"wall\"", "type = \"farfield\""};
const std::vector<std::string> kBcsB = {"type = \"farfield\"", "type = \"farfield\"",
                                        "type = \"symmetry\"", "type = \"wall\""};

INSTANTIATE_TEST_SUITE_P(
    Cases, FirstOrderJacobian,
    ::testing::Values(JacCase{"euler", kBcsA, ""}, JacCase{"euler", kBcsB, "flux = \"hllc\""},
                      JacCase{"laminar", kBcsA, ""}, JacCase{"laminar", kBcsB, ""},
                      JacCase{"rans_sa", kBcsA, ""}, JacCase{"rans_sa", kBcsB, ""},
                      JacCase{"rans_sa", kBcsA, "low_mach_fix = \"rieper\""}));

// ---------------------------------------------------------------------------------------------
// The exact Jacobian-vector product of the second-order residual (dual numbers) against a
// central difference of residual() along the same direction. Central differences with a step
// of 1e-6 of each variable's scale are accurate to ~1e-9 of the largest entry for these smooth
// states (truncation h^2 ~ 1e-12, rounding 1e-16/1e-6 = 1e-10), so a 1e-6 bound leaves room
// while any missing term (a gradient path, a boundary state, a source input) shows as O(1).
struct JvCase {
  std::string physics;
  std::vector<std::string> bcs;  ///< left, right, bottom, top
  std::string numerics;
  std::string flow_extra;
  bool negative_nu_tilde = false;  ///< SA-neg branch in some cells
};
class ExactJacobianVector : public ::testing::TestWithParam<JvCase> {};

TEST_P(ExactJacobianVector, MatchesCentralDifferencesOfTheSecondOrderResidual) {
  const JvCase jc = GetParam();
  mesh::Mesh2D m = perturbed_rectangle(5, 4);
  const flow::FlowConfig f = make_flow(jc.physics, 0.3, 50.0, 10.0, jc.flow_extra);
  auto bcs = make_bcs(jc.bcs, f);
  add_wall_distance(m, bcs);
  flow::FiniteVolume fv(m, f, make_numerics(jc.numerics), std::move(bcs));
  fv.set_lift_coefficient(0.8);  // point-vortex far fields (others ignore it)
  std::vector<double> vg(m.n_faces());
  for (int i = 0; i < m.n_faces(); ++i) vg[i] = 0.05 * std::sin(1.0 + i) * m.face_length[i];
  if (jc.physics != "euler") fv.set_face_grid_speed(vg);
  Eigen::VectorXd U = smooth_field(fv, 0.05);
  const int nv = fv.n_var(), nc = fv.n_cells();
  if (jc.negative_nu_tilde) {
    Eigen::VectorXd W;
    fv.to_primitive_field(U, W);
    const double nt = f.freestream.nu_tilde;
    for (int c = 0; c < nc; ++c) W[c * nv + 4] = nt * (1.0 + 3.0 * std::sin(2.0 * c + 0.5));
    fv.to_conservative_field(W, U);
  }
  // Direction: O(1) relative changes of every variable (scaled like the Newton solver's).
  Eigen::VectorXd V(U.size());
  for (int i = 0; i < U.size(); ++i) {
    const int k = i % nv;
    double scale = 0.0;
    for (int c = 0; c < nc; ++c) scale = std::max(scale, std::abs(U[c * nv + k]));
    V[i] = scale * std::sin(0.37 * i + 0.1 * k + 0.2);
  }
  Eigen::VectorXd JV;
  ASSERT_TRUE(fv.jacobian_vector(U, V, JV));
  const double h = 1e-6;
  Eigen::VectorXd Rp, Rm;
  fv.residual(U + h * V, Rp);
  fv.residual(U - h * V, Rm);
  const Eigen::VectorXd fd = (Rp - Rm) / (2.0 * h);
  double worst = 0.0;
  for (int k = 0; k < nv; ++k) {
    double scale = 1e-300, err = 0.0;
    for (int c = 0; c < nc; ++c) {
      scale = std::max(scale, std::abs(fd[c * nv + k]));
      err = std::max(err, std::abs(JV[c * nv + k] - fd[c * nv + k]));
    }
    worst = std::max(worst, err / scale);
    EXPECT_LT(err / scale, 1e-6) << jc.physics << " " << jc.numerics << " equation " << k;
  }
  // The product must not disturb the residual's own state (face fluxes of the last residual).
  Eigen::VectorXd R0, R1;
  fv.residual(U, R0);
  const std::vector<double> flux0 = fv.face_flux();
  ASSERT_TRUE(fv.jacobian_vector(U, V, JV));
  EXPECT_EQ(fv.face_flux(), flux0);
  fv.residual(U, R1);
  EXPECT_EQ((R1 - R0).cwiseAbs().maxCoeff(), 0.0);
}

const std::vector<std::string> kBcsPv = {"type = \"farfield\"\npoint_vortex = true",
                                         "type = \"outflow\"", "type = \"wall\"",
                                         "type = \"symmetry\""};

INSTANTIATE_TEST_SUITE_P(
    Cases, ExactJacobianVector,
    ::testing::Values(JvCase{"euler", kBcsA, "", "", false},
                      JvCase{"euler", kBcsB, "flux = \"hllc\"", "", false},
                      JvCase{"laminar", kBcsA, "", "", false},
                      JvCase{"laminar", kBcsB, "gradient = \"green_gauss\"", "", false},
                      JvCase{"rans_sa", kBcsA, "", "", false},
                      JvCase{"rans_sa", kBcsB, "gradient = \"hybrid\"", "", false},
                      JvCase{"rans_sa", kBcsPv,
                             "gradient_stencil = \"face\"\nsa_convection = \"first\"", "", false},
                      JvCase{"rans_sa", kBcsA, "low_mach_fix = \"rieper\"", "", false},
                      JvCase{"rans_sa", kBcsB, "", "ft2 = true\nviscosity = \"constant\"", false},
                      JvCase{"rans_sa", kBcsA, "", "", true},
                      JvCase{"laminar", kBcsA, "boundary_gradient = \"quadratic\"", "", false},
                      JvCase{"rans_sa", kBcsB, "boundary_gradient = \"quadratic\"", "", false},
                      JvCase{"rans_sa", kBcsPv, "boundary_gradient = \"quadratic\"", "", true},
                      JvCase{"euler", kBcsA, "boundary_gradient = \"quadratic\"", "", false}));

TEST(ExactJacobianVectorLimiter, IsNotOfferedWithTheLimiter) {
  mesh::RectangleSpec spec;
  spec.nx = 3;
  spec.ny = 3;
  mesh::Mesh2D m = mesh::rectangle(spec);
  const flow::FlowConfig f = make_flow("euler", 0.3, 50.0, 0.0);
  flow::FiniteVolume fv(m, f, make_numerics("limiter = \"venkatakrishnan\""), make_bcs(kBcsB, f));
  const Eigen::VectorXd U = smooth_field(fv, 0.05);
  Eigen::VectorXd JV;
  EXPECT_FALSE(fv.jacobian_vector(U, U, JV));
  EXPECT_EQ(JV.size(), 0);
}

// ---------------------------------------------------------------------------------------------
TEST(Determinism, OneAndTwoThreadsGiveIdenticalResults) {
#ifndef _OPENMP
  GTEST_SKIP() << "built without OpenMP";
#else
  mesh::RectangleSpec spec;
  spec.nx = 30;
  spec.ny = 20;
  spec.pattern = mesh::CellPattern::mixed;
  spec.perturbation = 0.2;
  mesh::Mesh2D m = mesh::rectangle(spec);
  m.compute_wall_distance({"bottom"});
  const flow::FlowConfig f = make_flow("rans_sa", 0.2, 1e4, 4.0);
  flow::FiniteVolume fv(m, f, make_numerics("limiter = \"venkatakrishnan\"\n"),
                        make_bcs({"type = \"farfield\"", "type = \"outflow\"", "type = \"wall\"",
                                  "type = \"farfield\""},
                                 f));
  const Eigen::VectorXd U = smooth_field(fv, 0.05);
  const int saved = omp_get_max_threads();
  Eigen::VectorXd R1, R2, R1b;
  linalg::BlockSparseMatrix J1 = fv.pattern(), J2 = fv.pattern();
  omp_set_num_threads(1);
  fv.residual(U, R1);
  fv.residual(U, R1b);
  fv.jacobian(U, J1);
  omp_set_num_threads(2);
  fv.residual(U, R2);
  fv.jacobian(U, J2);
  omp_set_num_threads(saved);
  EXPECT_EQ(std::memcmp(R1.data(), R1b.data(), sizeof(double) * R1.size()), 0);
  EXPECT_EQ(std::memcmp(R1.data(), R2.data(), sizeof(double) * R1.size()), 0);
  EXPECT_EQ(
      std::memcmp(J1.values().data(), J2.values().data(), sizeof(double) * J1.values().size()), 0);
  EXPECT_GT(R1.norm(), 0.0);
#endif
}

// ---------------------------------------------------------------------------------------------
TEST(WallOutputs, LinearShearGivesExactSkinFrictionAndDrag) {
  // u = a y above a no-slip wall y = 0, constant rho, p (hence T), constant viscosity: the
  // corrected one-sided wall gradient is exact, tau_w = mu a, Cf = 2 mu a, CD_f = 2 mu a L.
  mesh::RectangleSpec spec;
  spec.x1 = 2.0;
  spec.y1 = 0.5;
  spec.nx = 8;
  spec.ny = 6;
  spec.pattern = mesh::CellPattern::mixed;
  spec.perturbation = 0.2;
  const mesh::Mesh2D m = mesh::rectangle(spec);
  const flow::FlowConfig f = make_flow("laminar", 0.2, 100.0, 0.0, "viscosity = \"constant\"\n");
  flow::FiniteVolume fv(m, f, make_numerics(),
                        make_bcs({"type = \"dirichlet\"", "type = \"dirichlet\"", "type = \"wall\"",
                                  "type = \"dirichlet\""},
                                 f));
  const double a = 0.8, mu = 0.01;
  const double p_inf = f.freestream.p;
  fv.set_exact_state([&](double, double y, double* w) {
    w[0] = 1.0;
    w[1] = a * y;
    w[2] = 0.0;
    w[3] = p_inf;
  });
  Eigen::VectorXd W(fv.n_unknowns());
  for (int c = 0; c < m.n_cells(); ++c) {
    W.segment<4>(c * 4) << 1.0, a * m.cell_centroid[c][1], 0.0, f.freestream.p;
  }
  Eigen::VectorXd U;
  fv.to_conservative_field(W, U);
  const flow::WallOutputs w = fv.wall_outputs(U);
  ASSERT_EQ(static_cast<int>(w.face.size()), 8);
  for (std::size_t i = 0; i < w.face.size(); ++i) {
    EXPECT_NEAR(w.cf[i], 2.0 * mu * a, 1e-13);
    EXPECT_NEAR(w.cp[i], 0.0, 1e-13);
    EXPECT_GT(w.y_plus[i], 0.0);
  }
  const flow::Forces F = flow::integrate_forces(m, w, f.freestream);
  EXPECT_NEAR(F.total.cd_friction, 2.0 * mu * a * 2.0, 1e-13);
  EXPECT_NEAR(F.total.cd_pressure, 0.0, 1e-13);
  EXPECT_NEAR(F.total.cl, 0.0, 1e-13);
  EXPECT_NEAR(F.by_tag.at("bottom").cd, F.total.cd, 1e-15);
  // Friction moment about (0.25, 0): the force acts along the wall (y = 0): no moment.
  EXPECT_NEAR(F.total.cm_friction, 0.0, 1e-13);
}

TEST(WallOutputs, PressureLiftAndMoment) {
  // Uniform p = p_inf + dp (the wall pressure is the adjacent cell pressure): the wall y = 0
  // on [0, 1] (normal (0, -1), into the "body" below) carries the force (0, -dp): CL = -2 dp.
  mesh::RectangleSpec spec;
  spec.nx = 6;
  spec.ny = 3;
  const mesh::Mesh2D m = mesh::rectangle(spec);
  const flow::FlowConfig f = make_flow("euler", 0.2, 1e6, 0.0);
  flow::FiniteVolume fv(m, f, make_numerics(),
                        make_bcs({"type = \"farfield\"", "type = \"farfield\"", "type = \"wall\"",
                                  "type = \"farfield\""},
                                 f));
  const double dp = 0.3;
  Eigen::VectorXd W(fv.n_unknowns());
  for (int c = 0; c < m.n_cells(); ++c) W.segment<4>(c * 4) << 1.0, 1.0, 0.0, f.freestream.p + dp;
  Eigen::VectorXd U;
  fv.to_conservative_field(W, U);
  const flow::Forces F = flow::integrate_forces(m, fv.wall_outputs(U), f.freestream);
  EXPECT_NEAR(F.total.cl, -2.0 * dp, 1e-12);
  // Mz = int (x - 0.25) * (-dp) dx over [0, 1] = -dp (0.5 - 0.25) -> CM = -Mz/q = 0.5 dp.
  EXPECT_NEAR(F.total.cm, 2.0 * dp * 0.25, 1e-12);
  EXPECT_NEAR(F.total.cd, 0.0, 1e-13);
}

// ---------------------------------------------------------------------------------------------
TEST(SpectralRadiusAndAdmissible, UniformFlow) {
  const mesh::Mesh2D m = mesh::box(1.0, 4, mesh::CellPattern::quads);
  const flow::FlowConfig f = make_flow("euler", 0.5, 1e6, 0.0);
  flow::FiniteVolume fv(m, f, make_numerics(), make_bcs({"type = \"farfield\""}, f));
  Eigen::VectorXd U = fv.freestream_field();
  std::vector<double> lam;
  fv.spectral_radius(U, lam);
  const double h = 0.5, c = 1.0 / 0.5;  // cell size, sound speed = 1/M
  // Per quad: two x-faces (|u| + c) h and two y-faces c h.
  for (double l : lam) EXPECT_NEAR(l, 2.0 * (1.0 + c) * h + 2.0 * c * h, 1e-12);
  int worst = -1;
  EXPECT_TRUE(fv.admissible(U, &worst));
  U[5 * 4 + 3] = 0.1;  // energy below the kinetic energy: negative pressure in cell 5
  EXPECT_FALSE(fv.admissible(U, &worst));
  EXPECT_EQ(worst, 5);
}

// ---------------------------------------------------------------------------------------------
// RANS-SA residual and Jacobian on a 21,600-cell perturbed mixed mesh: finite, and the same
// residual on every evaluation. The cost per cell is printed for information only; speed is
// measured by the benchmarks (tests/bench/bench_physics.cpp), not asserted here (a timed bound
// failed under the sanitizers on a loaded machine: 29,000 ns/cell against a bound of 20,000).
TEST(LargeMesh, RansSaResidualAndJacobianAreFiniteAndRepeatable) {
  mesh::Mesh2D m = perturbed_rectangle(120, 120);
  m.compute_wall_distance({"bottom"});
  const flow::FlowConfig f = make_flow("rans_sa", 0.2, 1e5, 4.0);
  flow::FiniteVolume fv(m, f, make_numerics(),
                        make_bcs({"type = \"farfield\"", "type = \"outflow\"", "type = \"wall\"",
                                  "type = \"farfield\""},
                                 f));
  const Eigen::VectorXd U = smooth_field(fv, 0.05);
  Eigen::VectorXd R;
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  fv.residual(U, R);
  const Eigen::VectorXd R_first = R;
  const int reps = 20;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) fv.residual(U, R);
  const auto t1 = std::chrono::steady_clock::now();
  linalg::BlockSparseMatrix J = fv.pattern();
  fv.jacobian(U, J);
  const auto t2 = std::chrono::steady_clock::now();
  fv.jacobian(U, J);
  const auto t3 = std::chrono::steady_clock::now();
#ifdef _OPENMP
  omp_set_num_threads(saved);
#endif
  const double ns_res =
      std::chrono::duration<double, std::nano>(t1 - t0).count() / reps / fv.n_cells();
  const double ns_jac = std::chrono::duration<double, std::nano>(t3 - t2).count() / fv.n_cells();
  std::printf("[perf] rans_sa residual, %d cells, 1 thread: %.0f ns/cell; jacobian %.0f ns/cell\n",
              fv.n_cells(), ns_res, ns_jac);
  EXPECT_TRUE(R.allFinite());
  EXPECT_TRUE(R == R_first);
  for (double v : J.values()) ASSERT_TRUE(std::isfinite(v));
  EXPECT_GT(R.norm(), 0.0);
}

// The residual and the preconditioner matrix commute with a renumbering of the cells
// (mesh/renumber.hpp): the same discrete operator in another order. Faces whose owner and
// neighbour swap evaluate the flux with the states and normal swapped, which agrees to round-off
// only, hence 1e-12 of the largest entry.
TEST(Renumbering, ResidualAndJacobianArePermutedWithTheCells) {
  mesh::Mesh2D m = perturbed_rectangle(24, 18);
  std::vector<int> order = mesh::reverse_cuthill_mckee(m);
  mesh::Mesh2D r = mesh::renumber_cells(m, order);
  m.compute_wall_distance({"bottom"});
  r.compute_wall_distance({"bottom"});
  const flow::FlowConfig f = make_flow("rans_sa", 0.2, 1e5, 4.0);
  const std::vector<std::string> bc{"type = \"farfield\"", "type = \"outflow\"", "type = \"wall\"",
                                    "type = \"farfield\""};
  flow::FiniteVolume a(m, f, make_numerics(), make_bcs(bc, f));
  flow::FiniteVolume b(r, f, make_numerics(), make_bcs(bc, f));
  const Eigen::VectorXd Ua = smooth_field(a, 0.05), Ub = smooth_field(b, 0.05);
  Eigen::VectorXd Ra, Rb;
  a.residual(Ua, Ra);
  b.residual(Ub, Rb);
  linalg::BlockSparseMatrix Ja = a.pattern(), Jb = b.pattern();
  a.jacobian(Ua, Ja);
  b.jacobian(Ub, Jb);
  const int nv = a.n_var();
  const double rscale = Ra.cwiseAbs().maxCoeff();
  double jscale = 0.0;
  for (double v : Ja.values()) jscale = std::max(jscale, std::abs(v));
  for (int c = 0; c < r.n_cells(); ++c) {
    const int o = order[c];
    for (int k = 0; k < nv; ++k) {
      ASSERT_EQ(Ub[c * nv + k], Ua[o * nv + k]);
      EXPECT_NEAR(Rb[c * nv + k], Ra[o * nv + k], 1e-12 * rscale) << "cell " << c << " var " << k;
    }
    const double* db = Jb.block(Jb.diag_slot(c));
    const double* da = Ja.block(Ja.diag_slot(o));
    for (int k = 0; k < nv * nv; ++k) EXPECT_NEAR(db[k], da[k], 1e-12 * jscale);
  }
}

}  // namespace

TEST(FiniteVolumeMessages, CellsAreNamedWithTheirCentroid) {
  // Divergence messages locate the cell: "cell N at (x, y)".
  mesh::RectangleSpec spec;
  spec.nx = 2;
  spec.ny = 1;
  const mesh::Mesh2D m = mesh::rectangle(spec);
  const flow::FlowConfig f = make_flow("euler", 0.3, 1e6, 0.0);
  flow::FiniteVolume fv(m, f, make_numerics(),
                        make_bcs({"type = \"farfield\"", "type = \"farfield\"",
                                  "type = \"farfield\"", "type = \"farfield\""},
                                 f));
  const mesh::Vec2 x = m.cell_centroid[1];
  char expected[96];
  std::snprintf(expected, sizeof expected, "cell 1 at (%.6g, %.6g)", x.x(), x.y());
  EXPECT_EQ(fv.describe_cell(1), expected);
  EXPECT_EQ(fv.describe_cell(7), "cell 7");  // out of range: no location
  // And the Newton solver uses it: an inadmissible initial state names the location.
  Eigen::VectorXd U = fv.freestream_field();
  U[4] = -1.0;  // density of cell 1
  flow::SteadyOptions o;
  try {
    flow::solve_steady(fv, U, o);
    ADD_FAILURE() << "no error";
  } catch (const flow::SteadySolverError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}
