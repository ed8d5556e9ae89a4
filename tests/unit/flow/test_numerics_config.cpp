// [flow], [numerics] and [bc.<tag>] parsing: defaults, required keys, allowed values, tag
// mapping errors.
#include <gtest/gtest.h>

#include <string>

#include "mesh/structured.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/flow_config.hpp"

namespace {

flow::FlowConfig parse_flow(const std::string& body) {
  core::Config cfg = core::Config::parse("[flow]\n" + body, "test.toml");
  return flow::parse_flow_config(cfg.root().sub("flow", "flow"));
}

std::string flow_error(const std::string& body) {
  try {
    parse_flow(body);
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FlowConfig, DefaultsAndDerivedFreestream) {
  const flow::FlowConfig f = parse_flow("physics = \"rans_sa\"\nmach = 0.2\nreynolds = 1e5\n");
  EXPECT_EQ(f.physics, flow::Physics::rans_sa);
  EXPECT_EQ(f.n_var(), 5);
  EXPECT_EQ(f.sa_variant, flow::SaVariant::noft2);
  EXPECT_EQ(f.viscosity, flow::ViscosityLaw::Kind::sutherland);
  EXPECT_NEAR(f.freestream.p, 1.0 / (1.4 * 0.04), 1e-12);  // 17.857
  EXPECT_NEAR(f.freestream.mu, 1e-5, 1e-18);
  EXPECT_NEAR(f.freestream.nu_tilde, 3e-5, 1e-17);
  EXPECT_DOUBLE_EQ(f.freestream.gas.prandtl, 0.72);
  EXPECT_DOUBLE_EQ(f.freestream.gas.prandtl_t, 0.9);
}

TEST(FlowConfig, Errors) {
  EXPECT_NE(flow_error("mach = 0.2\nreynolds = 1e5\n").find("physics"), std::string::npos);
  const std::string bad = flow_error("physics = \"rans\"\nmach = 0.2\nreynolds = 1e5\n");
  EXPECT_NE(bad.find("rans_sa"), std::string::npos) << bad;
  EXPECT_NE(flow_error("physics = \"laminar\"\nmach = 0.2\n").find("reynolds"), std::string::npos);
  EXPECT_EQ(flow_error("physics = \"euler\"\nmach = 0.5\n"), "");  // reynolds not needed
  EXPECT_NE(flow_error("physics = \"euler\"\nmach = -1\n").find("mach"), std::string::npos);
  const std::string unk = flow_error("physics = \"euler\"\nmach = 0.5\nprandl = 0.7\n");
  EXPECT_NE(unk.find("prandtl"), std::string::npos) << unk;  // did you mean
}

TEST(NumericsConfig, DefaultsAndChoices) {
  core::Config a = core::Config::parse("[numerics]\n", "t.toml");
  const flow::NumericsConfig d = flow::parse_numerics_config(a.root().sub("numerics", ""));
  EXPECT_EQ(d.flux, flow::InviscidScheme::roe);
  EXPECT_EQ(d.limiter, flow::Limiter::none);
  EXPECT_EQ(d.gradient, flow::GradientKind::weighted_least_squares);
  EXPECT_EQ(d.gradient_stencil, flow::GradientStencil::vertex);
  EXPECT_EQ(d.sa_convection, flow::SaConvection::second);
  EXPECT_DOUBLE_EQ(d.roe.entropy_fix, 0.05);
  core::Config b = core::Config::parse(
      "[numerics]\nflux = \"hllc\"\nlimiter = \"venkatakrishnan\"\nlimiter_k = 2\n"
      "sa_convection = \"first\"\ngradient = \"least_squares\"\nlow_mach_fix = \"rieper\"\n"
      "gradient_stencil = \"face\"\n",
      "t.toml");
  const flow::NumericsConfig e = flow::parse_numerics_config(b.root().sub("numerics", ""));
  EXPECT_EQ(e.flux, flow::InviscidScheme::hllc);
  EXPECT_EQ(e.limiter, flow::Limiter::venkatakrishnan);
  EXPECT_DOUBLE_EQ(e.venkatakrishnan_k, 2.0);
  EXPECT_EQ(e.sa_convection, flow::SaConvection::first);
  EXPECT_EQ(e.gradient, flow::GradientKind::least_squares);
  EXPECT_EQ(e.gradient_stencil, flow::GradientStencil::face);
  EXPECT_EQ(e.roe.low_mach, flow::RoeOptions::LowMach::rieper);
  core::Config c = core::Config::parse("[numerics]\nflux = \"ausm\"\n", "t.toml");
  try {
    flow::parse_numerics_config(c.root().sub("numerics", ""));
    FAIL() << "no error";
  } catch (const core::ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("hllc"), std::string::npos) << err.what();
  }
  core::Config s = core::Config::parse("[numerics]\ngradient_stencil = \"node\"\n", "t.toml");
  try {
    flow::parse_numerics_config(s.root().sub("numerics", ""));
    FAIL() << "no error";
  } catch (const core::ConfigError& err) {
    const std::string w = err.what();
    EXPECT_NE(w.find("gradient_stencil"), std::string::npos) << w;
    EXPECT_NE(w.find("vertex"), std::string::npos) << w;
  }
}

std::string bc_error(const std::string& text, const mesh::Mesh2D& m) {
  const flow::FlowConfig f = parse_flow("physics = \"laminar\"\nmach = 0.2\nreynolds = 100\n");
  core::Config cfg = core::Config::parse(text, "case.toml");
  try {
    auto bcs = flow::parse_boundary_conditions(cfg.root().sub("bc", "bc"), m.tags, f);
    EXPECT_EQ(bcs.size(), m.tags.size());
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(BoundaryConfig, TagMapping) {
  const mesh::Mesh2D m = mesh::rectangle({});  // tags left, right, bottom, top
  const std::string ok =
      "[bc.left]\ntype = \"inflow\"\ntotal_pressure_ratio = 1.02828\n"
      "total_temperature_ratio = 1.008\n[bc.right]\ntype = \"outflow\"\n"
      "[bc.bottom]\ntype = \"wall\"\n[bc.top]\ntype = \"farfield\"\npoint_vortex = true\n";
  EXPECT_EQ(bc_error(ok, m), "");
  // Missing [bc.top]: names the tag and lists the mesh tags.
  const std::string missing = bc_error(
      "[bc.left]\ntype = \"wall\"\n[bc.right]\ntype = \"wall\"\n"
      "[bc.bottom]\ntype = \"wall\"\n",
      m);
  EXPECT_NE(missing.find("'top'"), std::string::npos) << missing;
  EXPECT_NE(missing.find("left, right, bottom, top"), std::string::npos) << missing;
  // A table for a tag the mesh lacks.
  const std::string extra = bc_error(ok + "[bc.channel]\ntype = \"wall\"\n", m);
  EXPECT_NE(extra.find("'channel'"), std::string::npos) << extra;
  // Unknown type lists the registry.
  const std::string type = bc_error(
      "[bc.left]\ntype = \"slip\"\n[bc.right]\ntype = \"wall\"\n[bc.bottom]\ntype = \"wall\"\n"
      "[bc.top]\ntype = \"wall\"\n",
      m);
  EXPECT_NE(type.find("symmetry"), std::string::npos) << type;
  // Parameters belong to their type: point_vortex on a wall is an unknown key.
  const std::string key = bc_error(
      "[bc.left]\ntype = \"wall\"\npoint_vortex = true\n[bc.right]\ntype = \"wall\"\n"
      "[bc.bottom]\ntype = \"wall\"\n[bc.top]\ntype = \"wall\"\n",
      m);
  EXPECT_NE(key.find("point_vortex"), std::string::npos) << key;
  // Required inflow parameter.
  const std::string req = bc_error(
      "[bc.left]\ntype = \"inflow\"\ntotal_pressure_ratio = 1.1\n[bc.right]\ntype = \"wall\"\n"
      "[bc.bottom]\ntype = \"wall\"\n[bc.top]\ntype = \"wall\"\n",
      m);
  EXPECT_NE(req.find("total_temperature_ratio"), std::string::npos) << req;
}

TEST(BoundaryConfig, RegistryAndFlags) {
  const auto types = flow::BcRegistry::global().types();
  for (const char* t : {"wall", "farfield", "inflow", "outflow", "symmetry", "dirichlet"})
    EXPECT_NE(std::find(types.begin(), types.end(), t), types.end()) << t;
  const flow::FlowConfig f = parse_flow("physics = \"laminar\"\nmach = 0.2\nreynolds = 100\n");
  const auto w = flow::make_boundary_condition("type = \"wall\"", f);
  EXPECT_TRUE(w->is_wall());
  EXPECT_TRUE(w->adiabatic());
  EXPECT_EQ(w->flux_kind(), flow::BoundaryFlux::physical);
  const auto d = flow::make_boundary_condition("type = \"dirichlet\"", f);
  EXPECT_FALSE(d->ready());
  d->set_exact_state([](double, double, double* W) { W[0] = W[3] = 1.0; });
  EXPECT_TRUE(d->ready());
}

}  // namespace
