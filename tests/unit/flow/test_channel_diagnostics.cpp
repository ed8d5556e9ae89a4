// Channel diagnostics (solver/numerics/channel_diagnostics.hpp): sections on a two-chamber mesh
// joined by a straight channel (quads, triangles, rotated), exact mass flow, jet velocity, C_mu and
// pressure drop for a manufactured linear field, the conservation identity, mass flow relative to
// moving faces, forces on the two wall pieces, agreement of the sections in a converged steady
// laminar flow through the channel, and the sections and pieces of the generated NACA 4412 +
// bleed-channel mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "mesh/generator.hpp"
#include "mesh/mesh_config.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/channel_diagnostics.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/numerics/forces.hpp"
#include "solver/time/steady.hpp"

namespace {

using mesh::Vec2;

flow::FlowConfig make_flow(const std::string& physics = "euler",
                           const std::string& reynolds = "1e5") {
  core::Config cfg = core::Config::parse(
      "[flow]\nphysics = \"" + physics + "\"\nmach = 0.2\nreynolds = " + reynolds + "\n",
      "test.toml");
  return flow::parse_flow_config(cfg.root().sub("flow", "flow"));
}

flow::NumericsConfig make_numerics() {
  core::Config cfg = core::Config::parse("[numerics]\n", "test.toml");
  return flow::parse_numerics_config(cfg.root().sub("numerics", "numerics"));
}

/// Two chambers [0, 1] x [0, 1] and [2, 3] x [0, 1] joined by the channel [1, 2] x [0.4, 0.6]
/// (h = 0.05: 4 cells across the channel), rotated by `angle` about the origin. Tags: "left"
/// (x = 0), "right" (x = 3), "channel_fore" (y = 0.6), "channel_aft" (y = 0.4), "wall" (the rest).
struct ChannelMesh {
  mesh::Mesh2D mesh;
  flow::ChannelStations stations;
  Eigen::Matrix2d rot;
  Vec2 to_world(const Vec2& p) const { return rot * p; }
  Vec2 to_local(const Vec2& p) const { return rot.transpose() * p; }
};

ChannelMesh channel_mesh(bool triangles, double angle) {
  ChannelMesh cm;
  cm.rot << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  const int nx = 60, ny = 20;
  const double h = 0.05;
  mesh::MeshInput in;
  auto id = [&](int i, int j) { return i * (ny + 1) + j; };
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j) in.nodes.push_back(cm.to_world(Vec2(i * h, j * h)));
  std::map<std::pair<int, int>, int> edge_count;
  auto count = [&](int a, int b) { ++edge_count[{std::min(a, b), std::max(a, b)}]; };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double xc = (i + 0.5) * h, yc = (j + 0.5) * h;
      if (xc > 1.0 && xc < 2.0 && !(yc > 0.4 && yc < 0.6)) continue;
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (triangles) {
        in.add_cell({a, b, c});
        in.add_cell({a, c, d});
        count(a, c);
        count(a, c);
      } else {
        in.add_cell({a, b, c, d});
      }
      count(a, b);
      count(b, c);
      count(c, d);
      count(d, a);
    }
  const int t_left = in.tag_index("left"), t_right = in.tag_index("right");
  const int t_fore = in.tag_index("channel_fore"), t_aft = in.tag_index("channel_aft");
  const int t_wall = in.tag_index("wall");
  for (const auto& [e, n] : edge_count) {
    if (n != 1) continue;
    const Vec2 p = cm.to_local(in.nodes[e.first]), q = cm.to_local(in.nodes[e.second]);
    const Vec2 mid = 0.5 * (p + q);
    int t = t_wall;
    if (mid[0] < 1e-9)
      t = t_left;
    else if (mid[0] > 3.0 - 1e-9)
      t = t_right;
    else if (mid[0] > 1.0 && mid[0] < 2.0 && std::abs(mid[1] - 0.6) < 1e-9)
      t = t_fore;
    else if (mid[0] > 1.0 && mid[0] < 2.0 && std::abs(mid[1] - 0.4) < 1e-9)
      t = t_aft;
    in.add_boundary_edge(e.first, e.second, t);
  }
  cm.mesh = mesh::Mesh2D::build(std::move(in));
  flow::ChannelStations& s = cm.stations;
  s.inlet_fore = cm.to_world(Vec2(1.0, 0.6));
  s.inlet_aft = cm.to_world(Vec2(1.0, 0.4));
  s.outlet_fore = cm.to_world(Vec2(2.0, 0.6));
  s.outlet_aft = cm.to_world(Vec2(2.0, 0.4));
  s.section_fore = cm.to_world(Vec2(1.5, 0.6));
  s.section_aft = cm.to_world(Vec2(1.5, 0.4));
  s.inlet_direction = s.section_direction = s.outlet_direction = cm.to_world(Vec2(1.0, 0.0));
  return cm;
}

/// One BC body per tag name (others: `fallback`).
std::vector<std::unique_ptr<flow::BoundaryCondition>> bcs_for(
    const mesh::Mesh2D& m, const std::map<std::string, std::string>& by_tag,
    const std::string& fallback, const flow::FlowConfig& f) {
  std::vector<std::unique_ptr<flow::BoundaryCondition>> v;
  for (const auto& t : m.tags) {
    const auto it = by_tag.find(t);
    v.push_back(flow::make_boundary_condition(it == by_tag.end() ? fallback : it->second, f));
  }
  return v;
}

struct Geometry {
  std::string name;
  bool triangles;
  double angle;
};
class ChannelSections : public ::testing::TestWithParam<Geometry> {};

TEST_P(ChannelSections, StraightSectionsAndTheChannelCells) {
  const Geometry g = GetParam();
  const ChannelMesh cm = channel_mesh(g.triangles, g.angle);
  const flow::ChannelDiagnostics cd(cm.mesh, cm.stations);
  const double xs[3] = {1.0, 1.5, 2.0};
  const flow::ChannelSection* ss[3] = {&cd.inlet(), &cd.constriction(), &cd.outlet()};
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(ss[k]->faces.size(), 4u) << k;
    for (std::size_t i = 0; i < ss[k]->faces.size(); ++i) {
      const int f = ss[k]->faces[i];
      EXPECT_LT(f, cm.mesh.n_interior_faces);
      EXPECT_NEAR(cm.to_local(cm.mesh.face_centroid[f])[0], xs[k], 1e-12);
      // +1 exactly when the normal points along the channel direction.
      const double along = cm.mesh.face_normal[f].dot(cm.stations.section_direction);
      EXPECT_EQ(ss[k]->sign[i], along > 0 ? 1 : -1);
    }
    EXPECT_NEAR(cd.width(*ss[k]), 0.2, 1e-12);
  }
  EXPECT_EQ(cd.channel_cells().size(), g.triangles ? 160u : 80u);
  for (int c : cd.channel_cells()) {
    const Vec2 x = cm.to_local(cm.mesh.cell_centroid[c]);
    EXPECT_TRUE(x[0] > 1.0 && x[0] < 2.0 && x[1] > 0.4 && x[1] < 0.6);
  }
}

// Manufactured field rho = r0 + r1 x, u = a + b y, v = 0, p = p0 (1 + c x) (channel frame),
// with exact (dirichlet) boundary states so that every face state is the field at the face
// centroid. On the vertical section x = X:
//   mdot(X) = (r0 + r1 X) int_0.4^0.6 (a + b y) dy = (r0 + r1 X) (0.2 a + 0.1 b),
// exact under the one-point face rule because the integrand is linear along the face;
//   <rho>_out = r0 + 2 r1,  V_jet = mdot_out / (<rho>_out 0.2) = (0.2 a + 0.1 b) / 0.2,
//   C_mu = mdot_out V_jet / 0.5,  dp = p(1) - p(2) = -p0 c.
// Tolerance: values O(1) (p O(18)) from sums of 4 faces with round-off ~1e-15 each: 1e-12.
TEST_P(ChannelSections, ExactMassFlowJetVelocityMomentumCoefficientAndPressureDrop) {
  const Geometry g = GetParam();
  const ChannelMesh cm = channel_mesh(g.triangles, g.angle);
  const flow::FlowConfig f = make_flow();
  flow::FiniteVolume fv(cm.mesh, f, make_numerics(),
                        bcs_for(cm.mesh, {}, "type = \"dirichlet\"", f));
  const double r0 = 1.0, r1 = 0.1, a = 0.3, b = 0.5, p0 = f.freestream.p, c = -0.02;
  const auto field = [&](double x, double y, double* W) {
    const Vec2 l = cm.to_local(Vec2(x, y));
    const Vec2 vel = cm.rot * Vec2(a + b * l[1], 0.0);
    W[0] = r0 + r1 * l[0];
    W[1] = vel[0];
    W[2] = vel[1];
    W[3] = p0 * (1.0 + c * l[0]);
  };
  fv.set_exact_state(field);
  Eigen::VectorXd W(fv.n_unknowns()), U;
  for (int k = 0; k < cm.mesh.n_cells(); ++k)
    field(cm.mesh.cell_centroid[k][0], cm.mesh.cell_centroid[k][1], W.data() + 4 * k);
  fv.to_conservative_field(W, U);
  flow::ChannelDiagnostics cd(cm.mesh, cm.stations);
  const flow::ChannelFlow r = cd.evaluate(fv, U);
  const double q = 0.2 * a + 0.1 * b;
  EXPECT_NEAR(r.mdot_inlet, (r0 + r1 * 1.0) * q, 1e-12);
  EXPECT_NEAR(r.mdot_constriction, (r0 + r1 * 1.5) * q, 1e-12);
  EXPECT_NEAR(r.mdot_outlet, (r0 + r1 * 2.0) * q, 1e-12);
  EXPECT_EQ(r.mdot, r.mdot_outlet);
  EXPECT_NEAR(r.outlet_width, 0.2, 1e-12);
  EXPECT_NEAR(r.outlet_density, r0 + 2.0 * r1, 1e-12);
  EXPECT_NEAR(r.v_jet, q / 0.2, 1e-12);
  EXPECT_NEAR(r.c_mu, (r0 + 2.0 * r1) * q * (q / 0.2) / 0.5, 1e-12);
  EXPECT_NEAR(r.p_inlet, p0 * (1.0 + c), 1e-12);
  EXPECT_NEAR(r.p_outlet, p0 * (1.0 + 2.0 * c), 1e-12);
  EXPECT_NEAR(r.dp, -p0 * c, 1e-12);
  std::printf("%s: mdot in/constriction/out %.15f %.15f %.15f, V_jet %.15f, C_mu %.15f, dp %.15f\n",
              g.name.c_str(), r.mdot_inlet, r.mdot_constriction, r.mdot_outlet, r.v_jet, r.c_mu,
              r.dp);
}

// For any state, mdot_out - mdot_in equals the summed mass residual of the channel cells
// (telescoping sum of the face fluxes; walls carry no mass flux): the sections are closed cuts.
// The state is made far from steady on purpose: u = 0.5 (1 + 0.4 x) along the channel (plus
// random perturbations of 5 %), so the mass flux grows by d(rho u)/dx = 0.2 over the channel
// length 1 and width 0.2: sum R_rho ~ 0.2 * 0.2 = 0.04 (the perturbations change it by less than
// half of that), eleven orders above the round-off tolerance.
// Round-off: ~500 face fluxes of size < 0.05 with relative error 1e-16: bound 1e-13.
TEST_P(ChannelSections, SectionsDifferByTheChannelMassResidual) {
  const Geometry g = GetParam();
  const ChannelMesh cm = channel_mesh(g.triangles, g.angle);
  const flow::FlowConfig f = make_flow();
  flow::FiniteVolume fv(
      cm.mesh, f, make_numerics(),
      bcs_for(cm.mesh, {{"left", "type = \"farfield\""}, {"right", "type = \"farfield\""}},
              "type = \"wall\"", f));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pert(-0.05, 0.05);
  Eigen::VectorXd W(fv.n_unknowns()), U;
  for (int k = 0; k < cm.mesh.n_cells(); ++k) {
    const double x = cm.to_local(cm.mesh.cell_centroid[k])[0];
    const Vec2 vel = cm.rot * Vec2(0.5 * (1.0 + 0.4 * x) + pert(rng), pert(rng));
    W.segment<4>(4 * k) << 1.0 + pert(rng), vel[0], vel[1], f.freestream.p * (1.0 + pert(rng));
  }
  fv.to_conservative_field(W, U);
  flow::ChannelDiagnostics cd(cm.mesh, cm.stations);
  const flow::ChannelFlow r = cd.evaluate(fv, U);
  std::printf("%s: sum R_rho over the channel %.6f (estimate 0.04)\n", g.name.c_str(),
              r.channel_mass_residual);
  EXPECT_GT(r.channel_mass_residual, 0.02);  // a state far from steady
  EXPECT_NEAR(r.mdot_outlet - r.mdot_inlet, r.channel_mass_residual, 1e-13);
}

// Moving mesh: the mass flows are relative to the moving faces. A uniform state (rho, u) with a
// rigid translation v_g of the grid (face grid speeds v_g.n |f|, as BdfIntegrator sets them) has
// the Roe flux of two equal states, the relative physical flux rho (u - v_g).n exactly, so every
// section carries mdot = rho (u - v_g).e w with e the channel direction, w = 0.2; without the grid
// speeds it would be rho u.e w. Dirichlet boundaries with the same state keep every face state
// equal. Round-off: sums of 4 face fluxes of size 0.01: 1e-14.
TEST_P(ChannelSections, MassFlowIsRelativeToTheMovingFaces) {
  const Geometry g = GetParam();
  const ChannelMesh cm = channel_mesh(g.triangles, g.angle);
  const flow::FlowConfig f = make_flow();
  flow::FiniteVolume fv(cm.mesh, f, make_numerics(),
                        bcs_for(cm.mesh, {}, "type = \"dirichlet\"", f));
  const double rho = 1.1;
  const Vec2 u = cm.rot * Vec2(0.3, 0.1), vg = cm.rot * Vec2(0.1, -0.05);
  fv.set_exact_state([&](double, double, double* W) {
    W[0] = rho;
    W[1] = u[0];
    W[2] = u[1];
    W[3] = f.freestream.p;
  });
  Eigen::VectorXd W(fv.n_unknowns()), U;
  for (int k = 0; k < cm.mesh.n_cells(); ++k)
    W.segment<4>(4 * k) << rho, u[0], u[1], f.freestream.p;
  fv.to_conservative_field(W, U);
  flow::ChannelDiagnostics cd(cm.mesh, cm.stations);
  const double fixed = rho * 0.3 * 0.2, moving = rho * (0.3 - 0.1) * 0.2;
  EXPECT_NEAR(cd.evaluate(fv, U).mdot, fixed, 1e-14);
  std::vector<double> speed(cm.mesh.n_faces());
  for (int k = 0; k < cm.mesh.n_faces(); ++k)
    speed[k] = vg.dot(cm.mesh.face_normal[k]) * cm.mesh.face_length[k];
  fv.set_face_grid_speed(speed);
  const flow::ChannelFlow r = cd.evaluate(fv, U);
  EXPECT_NEAR(r.mdot_inlet, moving, 1e-14);
  EXPECT_NEAR(r.mdot_constriction, moving, 1e-14);
  EXPECT_NEAR(r.mdot_outlet, moving, 1e-14);
  EXPECT_NEAR(r.v_jet, moving / (rho * 0.2), 1e-13);
  EXPECT_NEAR(r.c_mu, moving * moving / (rho * 0.2) / 0.5, 1e-13);
}

// Wall pieces on the two-chamber mesh (Euler, slip walls, no friction): the upper walls
// (left-chamber top and right side, channel_fore, right-chamber left side and top) form the fore
// piece, the lower ones the aft piece. At rest with uniform p = p_inf + dp the force on an open
// wall chain is dp times the rotated chord of the chain, F = dp int n ds = dp R_90 (end - start)
// with n out of the fluid: for the fore chain from (0, 1) to (3, 1), F = (0, 3 dp) in the channel
// frame, for the aft chain (0, -3 dp); CL, CD = F.(e_l, e_d) / q_inf, q_inf = 0.5. Round-off:
// sums of ~100 terms of size dp |f| / q ~ 0.1: 1e-12.
TEST_P(ChannelSections, ForcesOnTheTwoWallPieces) {
  const Geometry g = GetParam();
  const ChannelMesh cm = channel_mesh(g.triangles, g.angle);
  const flow::FlowConfig f = make_flow();
  flow::FiniteVolume fv(
      cm.mesh, f, make_numerics(),
      bcs_for(cm.mesh, {{"left", "type = \"farfield\""}, {"right", "type = \"farfield\""}},
              "type = \"wall\"", f));
  const double dp = 0.7;
  Eigen::VectorXd W(fv.n_unknowns()), U;
  for (int k = 0; k < cm.mesh.n_cells(); ++k)
    W.segment<4>(4 * k) << 1.0, 0.0, 0.0, f.freestream.p + dp;
  fv.to_conservative_field(W, U);
  flow::ChannelDiagnostics cd(cm.mesh, cm.stations);
  const flow::ChannelFlow r = cd.evaluate(fv, U);
  int n_wall = 0;
  for (const char* t : {"wall", "channel_fore", "channel_aft"})
    n_wall += cm.mesh.faces_end(cm.mesh.find_tag(t)) - cm.mesh.faces_begin(cm.mesh.find_tag(t));
  EXPECT_EQ(static_cast<int>(cd.fore_piece().size() + cd.aft_piece().size()), n_wall);
  for (int fi : cd.fore_piece()) EXPECT_GT(cm.to_local(cm.mesh.face_centroid[fi])[1], 0.5);
  for (int fi : cd.aft_piece()) EXPECT_LT(cm.to_local(cm.mesh.face_centroid[fi])[1], 0.5);
  const Vec2 fore = cm.rot * Vec2(0.0, 3.0 * dp) / 0.5, aft = -fore;
  EXPECT_NEAR(r.fore_piece.cd, fore[0], 1e-12);
  EXPECT_NEAR(r.fore_piece.cl, fore[1], 1e-12);
  EXPECT_NEAR(r.aft_piece.cd, aft[0], 1e-12);
  EXPECT_NEAR(r.aft_piece.cl, aft[1], 1e-12);
  EXPECT_NEAR(r.fore_piece.cl_friction, 0.0, 1e-15);
  const flow::Forces all = flow::integrate_forces(cm.mesh, fv.wall_outputs(U), f.freestream);
  EXPECT_NEAR(r.fore_piece.cl + r.aft_piece.cl, all.total.cl, 1e-12);
  EXPECT_NEAR(r.fore_piece.cm + r.aft_piece.cm, all.total.cm, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Meshes, ChannelSections,
                         ::testing::Values(Geometry{"quads", false, 0.0},
                                           Geometry{"triangles", true, 0.0},
                                           Geometry{"quads_rotated", false, 0.6},
                                           Geometry{"triangles_rotated", true, -2.2}),
                         [](const auto& info) { return info.param.name; });

// A converged steady laminar flow (Re = 1000 per chord) from a reservoir on the left (a Riemann
// flux against the state at rest with p0 = 1.01 p_inf, isentropic density) through the channel
// into the right chamber (static back pressure p_inf). Laminar, so that a steady state exists:
// the Euler free jet of the same set-up stalls near a 7e-7 drop (shear-layer unsteadiness), and
// the total-pressure "inflow" condition cannot be used from rest: where the interior pressure
// exceeds p0 its Jacobian is not finite (sqrt of the clipped M^2 = 0 in inflow_state_t), a
// singular preconditioner.
// Error estimate: mdot_out - mdot_in is the sum of R_rho over the channel cells (identity), and
// mdot_constriction - mdot_in the sum over a subset of them, so both are bounded by
// sum_ch |R_rho| <= sqrt(N_ch) ||R_rho||_2 <= sqrt(N_ch) max(10^-orders ||R_rho||_ref,
// sqrt(N) floor) (stop rule: the drop or the rms floor), ~ 9 * 1e-11 * 0.1 ~ 1e-10 here, i.e.
// below 1e-8 of mdot ~ 0.025.
// Physics: 0 < mdot < the ideal (Bernoulli) value w sqrt(2 rho (p0 - p_inf)) = 0.1195 (viscous
// losses reduce it), and the pressure falls along the channel, dp > 0.
TEST(ChannelDiagnostics, SectionsAgreeInAConvergedSteadyFlow) {
  const ChannelMesh cm = channel_mesh(false, 0.0);
  const flow::FlowConfig f = make_flow("laminar", "1000");
  flow::FiniteVolume fv(cm.mesh, f, make_numerics(),
                        bcs_for(cm.mesh,
                                {{"left", "type = \"dirichlet\""},
                                 {"right", "type = \"outflow\"\npressure_ratio = 1.0"}},
                                "type = \"wall\"", f));
  const double p0 = 1.01 * f.freestream.p;
  fv.set_exact_state([&](double, double, double* w) {
    w[0] = std::pow(1.01, 1.0 / f.freestream.gas.gamma);
    w[1] = 0.0;
    w[2] = 0.0;
    w[3] = p0;
  });
  Eigen::VectorXd W(fv.n_unknowns()), U;
  for (int k = 0; k < cm.mesh.n_cells(); ++k) W.segment<4>(4 * k) << 1.0, 0.0, 0.0, f.freestream.p;
  fv.to_conservative_field(W, U);
  flow::SteadyOptions o;
  o.cfl_initial = 5.0;
  o.orders = 11.0;
  o.max_iterations = 100;
  const flow::SteadyResult res = flow::solve_steady(fv, U, o);
  ASSERT_TRUE(res.converged) << "rms[Rho] " << res.rms[0] << " after " << res.iterations;
  flow::ChannelDiagnostics cd(cm.mesh, cm.stations);
  const flow::ChannelFlow r = cd.evaluate(fv, U);
  Eigen::VectorXd R;
  fv.residual(U, R);
  double sum_abs = 0.0;
  for (int c : cd.channel_cells()) sum_abs += std::abs(R[4 * c]);
  double rms_max = 0.0;
  for (const auto& it : res.history) rms_max = std::max(rms_max, it.rms[0]);
  const double n_cells = cm.mesh.n_cells(), n_ch = static_cast<double>(cd.channel_cells().size());
  const double bound = std::sqrt(n_ch) * std::sqrt(n_cells) *
                       std::max(std::pow(10.0, -o.orders) * rms_max, o.residual_floor);
  std::printf(
      "steady channel flow after %d iterations: mdot in %.12f constriction %.12f out %.12f; "
      "|out - in| %.3e, sum |R_rho| over the channel %.3e (stop-rule bound %.3e); V_jet %.6f, "
      "C_mu %.6f, dp %.6f\n",
      res.iterations, r.mdot_inlet, r.mdot_constriction, r.mdot_outlet,
      std::abs(r.mdot_outlet - r.mdot_inlet), sum_abs, bound, r.v_jet, r.c_mu, r.dp);
  const double ideal = 0.2 * std::sqrt(2.0 * (p0 - f.freestream.p));
  EXPECT_GT(r.mdot, 0.0);
  EXPECT_LT(r.mdot, ideal);
  EXPECT_GT(r.dp, 0.0);
  EXPECT_NEAR(r.mdot_outlet - r.mdot_inlet, r.channel_mass_residual, 1e-15);
  EXPECT_LE(sum_abs, bound);
  EXPECT_LE(std::abs(r.mdot_outlet - r.mdot_inlet), sum_abs + 1e-15);
  EXPECT_LE(std::abs(r.mdot_constriction - r.mdot_inlet), sum_abs + 1e-15);
  EXPECT_LE(std::abs(r.mdot_constriction - r.mdot_inlet), 1e-8 * r.mdot);
  EXPECT_LE(std::abs(r.mdot_outlet - r.mdot_inlet), 1e-8 * r.mdot);
}

// The generated NACA 4412 mesh: the mouths are the first and last grid lines of the channel
// block (straight, as long as the distance between the mouth corners), the cells between them
// are the channel block, and the conservation identity holds with the real boundary conditions.
// Mass flow: gas at rest (p_inf) with a jet of speed V = 0.3 along the local centreline tangent
// in the channel cells; each mouth face state is the average of the reconstructions of a step
// from V to 0, about V/2 (the Roe dissipation of the normal-velocity jump is O(V/c) ~ 6 % of
// that), so mdot ~ rho V w / 2 = 1.5e-3, checked within [0.25, 0.75] rho V w.
// Wall pieces: the nose piece (outer "wall" faces of the leading-edge side plus channel_fore)
// and the main body (the rest of "wall" plus channel_aft) are closed contours, so a uniform
// pressure gives them zero force and moment (sum of n |f| and of the midpoint moments telescope
// over a closed polygon; round-off of ~600 terms of size < 0.4: 1e-12), and together they hold
// every wall face.
TEST(ChannelDiagnostics, GeneratedNacaChannel) {
  auto cfg = core::Config::parse("[mesh]\nlevel = 0\n", "test.toml");
  mesh::BuiltMesh b = mesh::generate_mesh(mesh::parse_mesh_config(cfg.root().sub("mesh", "mesh")));
  ASSERT_TRUE(b.channel.has_value());
  const auto& ch = *b.channel;
  flow::ChannelDiagnostics cd(b.mesh, ch);
  EXPECT_EQ(static_cast<int>(cd.channel_cells().size()), b.stats.channel_cells);
  EXPECT_EQ(cd.inlet().faces.size(), cd.outlet().faces.size());
  EXPECT_NEAR(cd.width(cd.inlet()), (ch.fore_wall(ch.fore_s0()) - ch.aft_wall(ch.aft_s0())).norm(),
              1e-12);
  EXPECT_NEAR(cd.width(cd.outlet()), (ch.fore_wall(ch.fore_s1()) - ch.aft_wall(ch.aft_s1())).norm(),
              1e-12);
  EXPECT_NEAR(cd.width(cd.constriction()), ch.width(), 0.1 * ch.width());
  // The outlet faces' normals point out of the airfoil surface where the sign is +1.
  for (std::size_t i = 0; i < cd.outlet().faces.size(); ++i) {
    const int fi = cd.outlet().faces[i];
    EXPECT_GT(cd.outlet().sign[i] * b.mesh.face_normal[fi].dot(ch.tangent(1.0)), 0.5);
  }
  // The inlet faces' normals point into the channel (along the inlet tangent) where it is +1.
  for (std::size_t i = 0; i < cd.inlet().faces.size(); ++i) {
    const int fi = cd.inlet().faces[i];
    EXPECT_GT(cd.inlet().sign[i] * b.mesh.face_normal[fi].dot(ch.tangent(0.0)), 0.5);
  }

  const flow::FlowConfig f = make_flow("rans_sa");
  b.mesh.compute_wall_distance(b.wall_tags);
  flow::FiniteVolume fv(
      b.mesh, f, make_numerics(),
      bcs_for(b.mesh, {{"farfield", "type = \"farfield\""}}, "type = \"wall\"", f));
  // Gas at rest with a jet along the local centreline tangent (nearest of 201 stations).
  const double V = 0.3, w = cd.width(cd.outlet());
  Eigen::VectorXd W(fv.n_unknowns()), U;
  for (int c = 0; c < b.mesh.n_cells(); ++c)
    W.segment<5>(5 * c) << 1.0, 0.0, 0.0, f.freestream.p, f.freestream.nu_tilde;
  for (int c : cd.channel_cells()) {
    double best = 1e300, s_best = 0.0;
    for (int k = 0; k <= 200; ++k) {
      const double d = (ch.centre(k / 200.0) - b.mesh.cell_centroid[c]).norm();
      if (d < best) {
        best = d;
        s_best = k / 200.0;
      }
    }
    W[5 * c + 1] = V * ch.tangent(s_best)[0];
    W[5 * c + 2] = V * ch.tangent(s_best)[1];
  }
  fv.to_conservative_field(W, U);
  const flow::ChannelFlow r = cd.evaluate(fv, U);
  std::printf(
      "NACA channel: %zu channel cells, %zu faces per mouth, widths %.6f / %.6f / %.6f; "
      "mdot in %.6e out %.6e (estimate %.6e), V_jet %.6f, C_mu %.3e, dp %.3e; "
      "pieces %zu + %zu faces\n",
      cd.channel_cells().size(), cd.outlet().faces.size(), cd.width(cd.inlet()),
      cd.width(cd.constriction()), w, r.mdot_inlet, r.mdot, 0.5 * V * w, r.v_jet, r.c_mu, r.dp,
      cd.fore_piece().size(), cd.aft_piece().size());
  EXPECT_NEAR(r.mdot_outlet - r.mdot_inlet, r.channel_mass_residual, 1e-14);
  for (double m : {r.mdot_inlet, r.mdot_outlet}) {
    EXPECT_GT(m, 0.25 * V * w);
    EXPECT_LT(m, 0.75 * V * w);
  }
  EXPECT_NEAR(r.c_mu, r.mdot * r.mdot / (r.outlet_density * w) / 0.5, 1e-15);

  // Wall pieces.
  int n_wall = 0, le = -1, te = -1;
  for (const std::string& t : b.wall_tags) {
    const int k = b.mesh.find_tag(t);
    n_wall += b.mesh.faces_end(k) - b.mesh.faces_begin(k);
  }
  const int t_wall = b.mesh.find_tag("wall");
  for (int fi = b.mesh.faces_begin(t_wall); fi < b.mesh.faces_end(t_wall); ++fi) {
    if (le < 0 || b.mesh.face_centroid[fi][0] < b.mesh.face_centroid[le][0]) le = fi;
    if (te < 0 || b.mesh.face_centroid[fi][0] > b.mesh.face_centroid[te][0]) te = fi;
  }
  EXPECT_EQ(static_cast<int>(cd.fore_piece().size() + cd.aft_piece().size()), n_wall);
  const auto in = [](const std::vector<int>& v, int x) {
    return std::binary_search(v.begin(), v.end(), x);
  };
  EXPECT_TRUE(in(cd.fore_piece(), le));
  EXPECT_TRUE(in(cd.aft_piece(), te));
  for (const auto& [tag, piece] :
       {std::pair{"channel_fore", &cd.fore_piece()}, std::pair{"channel_aft", &cd.aft_piece()}}) {
    const int k = b.mesh.find_tag(tag);
    for (int fi = b.mesh.faces_begin(k); fi < b.mesh.faces_end(k); ++fi)
      EXPECT_TRUE(in(*piece, fi)) << tag << " face " << fi;
  }
  const flow::Forces all = flow::integrate_forces(b.mesh, fv.wall_outputs(U), f.freestream);
  EXPECT_NEAR(r.fore_piece.cl + r.aft_piece.cl, all.total.cl, 1e-12);
  EXPECT_NEAR(r.fore_piece.cd + r.aft_piece.cd, all.total.cd, 1e-12);
  EXPECT_NEAR(r.fore_piece.cm + r.aft_piece.cm, all.total.cm, 1e-12);
  for (int c = 0; c < b.mesh.n_cells(); ++c)
    W.segment<5>(5 * c) << 1.0, 0.0, 0.0, 2.0 * f.freestream.p, f.freestream.nu_tilde;
  fv.to_conservative_field(W, U);
  const flow::ChannelFlow u = cd.evaluate(fv, U);
  for (const flow::ForceCoefficients* k : {&u.fore_piece, &u.aft_piece}) {
    EXPECT_NEAR(k->cl, 0.0, 1e-12);
    EXPECT_NEAR(k->cd, 0.0, 1e-12);
    EXPECT_NEAR(k->cm, 0.0, 1e-12);
  }
  // The channel walls alone are open: a uniform pressure pushes them apart.
  const flow::Forces open = flow::integrate_forces(b.mesh, fv.wall_outputs(U), f.freestream);
  EXPECT_GT(std::abs(open.by_tag.at("channel_fore").cl), 1.0);
}

TEST(ChannelDiagnostics, MissingOrBrokenTagsAreErrors) {
  ChannelMesh cm = channel_mesh(false, 0.0);
  flow::ChannelStations st = cm.stations;
  st.fore_tag = "channel_top";
  try {
    flow::ChannelDiagnostics cd(cm.mesh, st);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'channel_top'"), std::string::npos) << e.what();
  }
  st = cm.stations;
  st.fore_tag = "wall";  // the chamber walls: several pieces, not one open polyline
  EXPECT_THROW(flow::ChannelDiagnostics(cm.mesh, st), std::invalid_argument);

  // Wall pieces: a channel wall without a wall condition leaves them undefined (NaN); walls
  // joined into one piece are an error.
  const flow::FlowConfig f = make_flow();
  {
    flow::FiniteVolume fv(cm.mesh, f, make_numerics(),
                          bcs_for(cm.mesh,
                                  {{"left", "type = \"farfield\""},
                                   {"right", "type = \"farfield\""},
                                   {"channel_fore", "type = \"symmetry\""}},
                                  "type = \"wall\"", f));
    flow::ChannelDiagnostics cd(cm.mesh, cm.stations);
    const flow::ChannelFlow r = cd.evaluate(fv, fv.freestream_field());
    EXPECT_FALSE(cd.wall_pieces_defined());
    EXPECT_TRUE(cd.fore_piece().empty());
    EXPECT_TRUE(std::isnan(r.fore_piece.cl) && std::isnan(r.aft_piece.cm));
    EXPECT_TRUE(std::isfinite(r.mdot));
  }
  {
    // "left" as a wall joins the upper and lower chamber walls; the error repeats on every call
    // (no silent NaN after the first).
    flow::FiniteVolume fv(
        cm.mesh, f, make_numerics(),
        bcs_for(cm.mesh, {{"right", "type = \"farfield\""}}, "type = \"wall\"", f));
    flow::ChannelDiagnostics cd(cm.mesh, cm.stations);
    for (int k = 0; k < 2; ++k) {
      try {
        cd.evaluate(fv, fv.freestream_field());
        ADD_FAILURE() << "no error, call " << k;
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("'channel_fore' and 'channel_aft' belong to one "
                                             "connected wall piece"),
                  std::string::npos)
            << e.what();
      }
    }
  }
}

}  // namespace
