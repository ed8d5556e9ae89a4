// Point probes (solver/numerics/probe.hpp): exact reconstruction of linear fields, point location
// against brute force (random points, nodes and edges of the mesh), mesh following under the
// blended plunge, the default sensor on the generated NACA 4412 + channel mesh, [probes] parsing
// and its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "ale/actuator.hpp"
#include "ale/motion.hpp"
#include "mesh/generator.hpp"
#include "mesh/mesh_config.hpp"
#include "mesh/structured.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/numerics/probe.hpp"

namespace {

using mesh::Vec2;

flow::FlowConfig make_flow(const std::string& physics) {
  core::Config cfg = core::Config::parse(
      "[flow]\nphysics = \"" + physics + "\"\nmach = 0.2\nreynolds = 1e5\nalpha_deg = 3\n",
      "test.toml");
  return flow::parse_flow_config(cfg.root().sub("flow", "flow"));
}

flow::NumericsConfig make_numerics(const std::string& body = "") {
  core::Config cfg = core::Config::parse("[numerics]\n" + body, "test.toml");
  return flow::parse_numerics_config(cfg.root().sub("numerics", "numerics"));
}

/// The same condition on every tag of `m`.
std::vector<std::unique_ptr<flow::BoundaryCondition>> all_bcs(const mesh::Mesh2D& m,
                                                              const std::string& body,
                                                              const flow::FlowConfig& f) {
  std::vector<std::unique_ptr<flow::BoundaryCondition>> v;
  for (int t = 0; t < m.n_tags(); ++t) v.push_back(flow::make_boundary_condition(body, f));
  return v;
}

/// A linear primitive field W(x, y) = W0 + Wx x + Wy y around the freestream.
struct LinearField {
  int nv;
  double p_inf;
  void operator()(double x, double y, double* W) const {
    W[0] = 1.0 + 0.05 * x - 0.03 * y;
    W[1] = 0.9 - 0.2 * x + 0.1 * y;
    W[2] = 0.05 + 0.07 * x + 0.15 * y;
    W[3] = p_inf * (1.0 + 0.01 * x + 0.02 * y);  // p = a + b x + c y
    if (nv == 5) W[4] = 1e-4 * (3.0 + x - 2.0 * y);
  }
};

Eigen::VectorXd sample_field(const flow::FiniteVolume& fv, const LinearField& w) {
  const auto& m = fv.mesh();
  Eigen::VectorXd W(fv.n_unknowns()), U;
  for (int c = 0; c < m.n_cells(); ++c)
    w(m.cell_centroid[c][0], m.cell_centroid[c][1], W.data() + c * fv.n_var());
  fv.to_conservative_field(W, U);
  return U;
}

std::vector<flow::ProbeSpec> random_specs(int n, double x0, double x1, double y0, double y1,
                                          unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1);
  std::vector<flow::ProbeSpec> v;
  for (int i = 0; i < n; ++i) v.push_back({"p" + std::to_string(i), Vec2(ux(rng), uy(rng))});
  return v;
}

mesh::MeshConfig naca_config(const std::string& extra = "") {
  auto cfg = core::Config::parse("[mesh]\nlevel = 0\n" + extra, "test.toml");
  return mesh::parse_mesh_config(cfg.root().sub("mesh", "mesh"));
}

/// Level-0 NACA 4412 mesh with the bleed channel, built once for the tests that need it.
const mesh::BuiltMesh& naca_mesh() {
  static const mesh::BuiltMesh b = mesh::generate_mesh(naca_config());
  return b;
}

flow::ProbeConfig parse_probes(const std::string& body, const mesh::Mesh2D* m = nullptr) {
  core::Config cfg = core::Config::parse(body, "test.toml");
  return flow::ProbeConfig::parse(cfg.root().sub("probes", "probes"), m);
}

std::string parse_error(const std::string& body, const mesh::Mesh2D* m = nullptr) {
  try {
    parse_probes(body, m);
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// ---------------------------------------------------------------------------------------------
// Reconstruction

struct LinearCase {
  std::string name;
  mesh::CellPattern pattern;
  std::string physics;
};
class LinearReconstruction : public ::testing::TestWithParam<LinearCase> {};

// With exact (dirichlet) boundary values the least-squares gradients are exact for a linear
// field in every cell, so W_c + grad W_c . (x_p - x_c) is the field at x_p to round-off. The
// values are O(18) (p_inf = 1/(1.4 * 0.04) = 17.86) and a gradient sums ~8 terms of relative
// round-off 1e-16 divided by the cell size 1/16: the error is ~1e-13, so 1e-12 is the bound.
TEST_P(LinearReconstruction, ReproducedAtArbitraryPoints) {
  const LinearCase lc = GetParam();
  mesh::RectangleSpec rs;
  rs.x0 = -0.5;
  rs.x1 = 1.5;
  rs.y0 = -0.7;
  rs.y1 = 0.9;
  rs.nx = 16;
  rs.ny = 13;
  rs.pattern = lc.pattern;
  rs.perturbation = 0.25;
  const mesh::Mesh2D m = mesh::rectangle(rs);
  const flow::FlowConfig f = make_flow(lc.physics);
  flow::FiniteVolume fv(m, f, make_numerics(), all_bcs(m, "type = \"dirichlet\"", f));
  const LinearField w{fv.n_var(), f.freestream.p};
  fv.set_exact_state(w);
  const Eigen::VectorXd U = sample_field(fv, w);

  flow::ProbeSet probes(m, random_specs(300, rs.x0, rs.x1, rs.y0, rs.y1, 7));
  const auto Wp = probes.sample_primitive(fv, U);
  std::vector<std::vector<double>> q;
  for (int k = 0; k <= static_cast<int>(flow::ProbeQuantity::mach); ++k)
    q.push_back(probes.sample(fv, U, static_cast<flow::ProbeQuantity>(k)));
  const flow::Freestream& fs = f.freestream;
  double worst = 0.0;
  for (int i = 0; i < probes.size(); ++i) {
    double We[5];
    w(probes.position(i)[0], probes.position(i)[1], We);
    for (int k = 0; k < fv.n_var(); ++k) worst = std::max(worst, std::abs(Wp[i][k] - We[k]));
    EXPECT_NEAR(q[0][i], We[3], 1e-12);  // pressure
    EXPECT_NEAR(q[1][i], We[0], 1e-12);  // density
    EXPECT_NEAR(q[2][i], We[1], 1e-12);  // u
    EXPECT_NEAR(q[3][i], We[2], 1e-12);  // v
    const double q_inf = 0.5 * (fs.u * fs.u + fs.v * fs.v);
    EXPECT_NEAR(q[4][i], (We[3] - fs.p) / q_inf, 1e-12 / q_inf);  // Cp
    const double mach = std::hypot(We[1], We[2]) / std::sqrt(1.4 * We[3] / We[0]);
    EXPECT_NEAR(q[5][i], mach, 1e-12);
  }
  EXPECT_LT(worst, 1e-12);
  std::printf("%s: max |W_probe - W_exact| = %.3e over %d probes\n", lc.name.c_str(), worst,
              probes.size());
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, LinearReconstruction,
    ::testing::Values(LinearCase{"tri_euler", mesh::CellPattern::triangles, "euler"},
                      LinearCase{"mixed_euler", mesh::CellPattern::mixed, "euler"},
                      LinearCase{"mixed_rans", mesh::CellPattern::mixed, "rans_sa"}),
    [](const auto& info) { return info.param.name; });

// Without exact boundary values (far field) the reconstruction is still exact in the interior
// cells, whose stencils contain cell values only.
TEST(ProbeReconstruction, ExactInInteriorCellsWithFarfield) {
  const mesh::Mesh2D m = mesh::box(1.0, 14, mesh::CellPattern::mixed, 0.2);
  const flow::FlowConfig f = make_flow("euler");
  flow::FiniteVolume fv(m, f, make_numerics("gradient = \"least_squares\""),
                        all_bcs(m, "type = \"farfield\"", f));
  const LinearField w{4, f.freestream.p};
  const Eigen::VectorXd U = sample_field(fv, w);
  flow::ProbeSet probes(m, random_specs(400, -1.0, 1.0, -1.0, 1.0, 11));
  const auto p = probes.sample(fv, U, flow::ProbeQuantity::pressure);
  int interior = 0, boundary_off = 0;
  for (int i = 0; i < probes.size(); ++i) {
    const int c = probes.cell(i);
    bool touches = false;
    for (int k = m.cell_offsets[c]; k < m.cell_offsets[c + 1]; ++k)
      touches = touches || m.faces[m.cell_faces[k]].neighbour < 0;
    double We[4];
    w(probes.position(i)[0], probes.position(i)[1], We);
    if (!touches) {
      ++interior;
      EXPECT_NEAR(p[i], We[3], 1e-12) << "probe " << i << " cell " << c;
    } else if (std::abs(p[i] - We[3]) > 1e-9) {
      ++boundary_off;
    }
  }
  EXPECT_GT(interior, 300);
  // The far-field state is not the linear field, so cells on the boundary are not exact: the
  // test would not see a reconstruction that ignores boundary faces.
  EXPECT_GT(boundary_off, 0);
}

// ---------------------------------------------------------------------------------------------
// Location

TEST(CellLocator, AgreesWithBruteForceOnRandomPoints) {
  const mesh::BuiltMesh& b = naca_mesh();
  const mesh::Mesh2D& m = b.mesh;
  flow::CellLocator loc(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> near_x(-0.1, 1.1), near_y(-0.15, 0.2), far(-110, 110);
  int inside = 0, outside = 0;
  for (int i = 0; i < 1000; ++i) {
    // Most points around the airfoil (some inside the body and the channel walls), some far.
    const Vec2 p = i % 10 == 0 ? Vec2(far(rng), far(rng)) : Vec2(near_x(rng), near_y(rng));
    const int c = loc.find(p);
    ASSERT_EQ(c, loc.find_brute_force(p)) << "point " << p.transpose();
    (c >= 0 ? inside : outside)++;
  }
  EXPECT_GT(inside, 500);
  EXPECT_GT(outside, 20);  // inside the airfoil or beyond the far-field circle
  std::printf("1000 random points on %d cells: %d inside, %d outside the mesh\n", m.n_cells(),
              inside, outside);
}

// Points on nodes and on the midpoints of edges belong to several cells: every search path
// returns the lowest index among them.
TEST(CellLocator, SharedNodesAndEdgesPickTheLowestCell) {
  const mesh::Mesh2D m = mesh::box(1.0, 8, mesh::CellPattern::mixed, 0.2);
  flow::CellLocator loc(m);
  std::vector<Vec2> pts(m.nodes.begin(), m.nodes.end());
  for (int f = 0; f < m.n_faces(); ++f) pts.push_back(m.face_centroid[f]);
  for (const Vec2& p : pts) {
    const int ref = loc.find_brute_force(p);
    ASSERT_GE(ref, 0);
    EXPECT_EQ(loc.find(p), ref);
    // Walking from any other cell lands on the same cell.
    for (int start : {0, m.n_cells() / 2, m.n_cells() - 1}) EXPECT_EQ(loc.walk(start, p), ref);
  }
  // An interior face: its midpoint is in both cells, the lower index wins.
  const mesh::Face& f0 = m.faces[0];
  EXPECT_EQ(loc.find(m.face_centroid[0]), std::min(f0.owner, f0.neighbour));
}

// ---------------------------------------------------------------------------------------------
// Mesh following

TEST(ProbeSet, FollowsTheBlendedPlungeAndStaysInside) {
  mesh::RectangleSpec rs;
  rs.nx = rs.ny = 24;
  rs.pattern = mesh::CellPattern::mixed;
  mesh::Mesh2D m = mesh::rectangle(rs);
  ale::PlungeSpec ps;
  ps.centre = Vec2(0.5, 0.5);
  ps.direction = Vec2(0.3, -1.0);
  ps.r_in = 0.1;
  ps.r_out = 0.4;
  const ale::BlendedPlunge plunge(ps, m.nodes);
  const Vec2 d = plunge.spec().direction;
  // Probes in the rigid core, across the blend and outside it.
  std::vector<flow::ProbeSpec> specs = {{"core", Vec2(0.52, 0.47)},
                                        {"blend1", Vec2(0.66, 0.5)},
                                        {"blend2", Vec2(0.5, 0.24)},
                                        {"blend3", Vec2(0.31, 0.7)},
                                        {"out", Vec2(0.93, 0.08)}};
  flow::ProbeSet moving(m, specs, true), fixed(m, specs, false);
  std::vector<int> cell0(specs.size());
  for (int i = 0; i < moving.size(); ++i) cell0[i] = moving.cell(i);
  std::vector<Vec2> x;
  int fixed_cell_changes = 0;
  for (int step = 1; step <= 12; ++step) {
    const double h = 0.012 * step;  // up to 0.144 = 3.5 cell widths
    plunge.positions(h, x);
    m.nodes = x;
    m.update_geometry();
    auto field = [&](Vec2 x0) {
      return Vec2(x0 + h * ale::cubic_blend((x0 - ps.centre).norm(), ps.r_in, ps.r_out) * d);
    };
    moving.move(field);
    fixed.move(field);
    for (int i = 0; i < moving.size(); ++i) {
      const Vec2 expect = field(specs[i].position);
      EXPECT_NEAR((moving.position(i) - expect).norm(), 0.0, 1e-15);
      EXPECT_EQ(moving.cell(i), moving.locator().find_brute_force(moving.position(i)))
          << specs[i].name << " h = " << h;
      EXPECT_EQ(fixed.position(i), specs[i].position);
      EXPECT_EQ(fixed.cell(i), fixed.locator().find_brute_force(fixed.position(i)))
          << specs[i].name << " h = " << h;
      if (fixed.cell(i) != cell0[i]) ++fixed_cell_changes;
    }
    // Rigid core and the region outside the blend: the probe keeps its cell.
    EXPECT_EQ(moving.cell(0), cell0[0]);
    EXPECT_EQ(moving.cell(4), cell0[4]);
  }
  // The mesh moved several cells under the fixed probes: the walk had work to do.
  EXPECT_GT(fixed_cell_changes, 10);
  std::printf("walk fallbacks to the tree search: moving %d, fixed %d (of %d relocations)\n",
              moving.locator().fallbacks(), fixed.locator().fallbacks(), 12 * 5);
}

// ---------------------------------------------------------------------------------------------
// Default sensor

TEST(DefaultSensor, FirstCellOfTheUpperSurfaceUpstreamOfTheOutlet) {
  const mesh::BuiltMesh& b = naca_mesh();
  const mesh::Mesh2D& m = b.mesh;
  const Vec2 s = flow::default_sensor_position(b);
  const double xs = flow::kSensorOutletFraction * b.channel->params().outlet_x;
  EXPECT_NEAR(xs, 0.10, 1e-15);
  EXPECT_NEAR(s[0], xs, 2e-3);
  EXPECT_GT(s[1], 0.0);
  EXPECT_LT(s[0], b.channel->fore_wall(b.channel->fore_s1())[0]);  // upstream of the outlet
  flow::ProbeSet ps(m, {{"sensor", s}});
  const int c = ps.cell(0);
  int wall_face = -1;
  for (int k = m.cell_offsets[c]; k < m.cell_offsets[c + 1]; ++k) {
    const int f = m.cell_faces[k];
    if (m.faces[f].neighbour < 0 && m.tags[m.faces[f].tag] == "wall") wall_face = f;
  }
  ASSERT_GE(wall_face, 0) << "the sensor cell is not in the first layer";
  // Half the cell height from the wall face.
  const double dist = mesh::point_segment_distance(s, m.nodes[m.faces[wall_face].n0],
                                                   m.nodes[m.faces[wall_face].n1]);
  const double height = m.cell_area[c] / m.face_length[wall_face];
  EXPECT_NEAR(dist, 0.5 * height, 1e-3 * height);
  EXPECT_NEAR(height, b.stats.first_height, 0.2 * b.stats.first_height);

  // The freestream is sampled exactly (zero gradients: walls copy p from the interior).
  const flow::FlowConfig f = make_flow("rans_sa");
  mesh::Mesh2D mw = m;
  mw.compute_wall_distance(b.wall_tags);
  std::vector<std::unique_ptr<flow::BoundaryCondition>> bcs;
  for (const auto& t : mw.tags)
    bcs.push_back(flow::make_boundary_condition(
        t == "farfield" ? "type = \"farfield\"" : "type = \"wall\"", f));
  flow::FiniteVolume fv(mw, f, make_numerics(), std::move(bcs));
  flow::ProbeSet sensor(mw, {{"sensor", s}});
  const double p = sensor.sample(fv, fv.freestream_field(), flow::ProbeQuantity::pressure)[0];
  EXPECT_NEAR(p, 1.0 / (1.4 * 0.04), 1e-12);
  EXPECT_NEAR(sensor.sample(fv, fv.freestream_field(), flow::ProbeQuantity::cp)[0], 0.0, 1e-12);
}

TEST(DefaultSensor, WithoutChannelAndWithoutBody) {
  const mesh::BuiltMesh b = mesh::generate_mesh(naca_config("[mesh.channel]\nenabled = false\n"));
  const Vec2 s = flow::default_sensor_position(b);
  EXPECT_NEAR(s[0], flow::kSensorStationNoChannel, 2e-3);
  EXPECT_GT(s[1], 0.0);

  mesh::BuiltMesh rect;
  rect.mesh = mesh::box(1.0, 4);
  EXPECT_THROW(flow::default_sensor_position(rect), std::invalid_argument);
  try {
    flow::make_probe_set(rect, parse_probes("[probes]\nfollow_mesh = true\n"));
    ADD_FAILURE() << "no error";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("probes.x"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("airfoil"), std::string::npos) << e.what();
  }
}

// The sensor under the channel plunge of the headline case, over the whole input range: it
// moves with the mesh and stays in a first-layer cell of the upper surface.
TEST(DefaultSensor, StaysInTheFirstLayerUnderTheChannelPlunge) {
  mesh::BuiltMesh b = mesh::generate_mesh(naca_config());
  mesh::Mesh2D& m = b.mesh;
  const auto& ch = *b.channel;
  ale::PlungeSpec ps;
  ps.centre = ch.constriction_aft();
  ps.direction = ch.constriction_fore() - ch.constriction_aft();
  ps.r_in = 0.004;
  ps.r_out = 0.04;
  const ale::BlendedPlunge plunge(ps, m.nodes);
  const ale::ChannelActuator act(m, plunge, "channel_fore", "channel_aft");
  flow::ProbeSet sensor = flow::make_probe_set(b, flow::ProbeConfig{});
  ASSERT_EQ(sensor.size(), 1);
  EXPECT_EQ(sensor.spec(0).name, "sensor");
  std::vector<Vec2> x;
  for (double u : {0.1, 0.25, 0.5}) {
    const double h = act.amplitude(u);
    plunge.positions(h, x);
    m.nodes = x;
    m.update_geometry();
    sensor.move([&](Vec2 x0) {
      return Vec2(x0 + h * ale::cubic_blend((x0 - ps.centre).norm(), ps.r_in, ps.r_out) *
                           plunge.spec().direction);
    });
    const int c = sensor.cell(0);
    EXPECT_EQ(c, sensor.locator().find_brute_force(sensor.position(0)));
    bool wall = false;
    for (int k = m.cell_offsets[c]; k < m.cell_offsets[c + 1]; ++k) {
      const mesh::Face& f = m.faces[m.cell_faces[k]];
      wall = wall || (f.neighbour < 0 && m.tags[f.tag] == "wall");
    }
    EXPECT_TRUE(wall) << "u = " << u;
  }
}

// ---------------------------------------------------------------------------------------------
// [probes]

TEST(ProbeConfig, ParsesNamesPositionsAndDefaults) {
  auto pc = parse_probes(
      "[probes]\nnames = [\"up\", \"down\"]\nx = [0.1, 0.5]\ny = [0.06, -0.04]\n"
      "follow_mesh = false\n");
  ASSERT_EQ(pc.probes.size(), 2u);
  EXPECT_EQ(pc.probes[0].name, "up");
  EXPECT_EQ(pc.probes[1].name, "down");
  EXPECT_EQ(pc.probes[1].position, Vec2(0.5, -0.04));
  EXPECT_FALSE(pc.follow_mesh);
  EXPECT_EQ(pc.key_path, "probes.x");
  EXPECT_EQ(pc.where.line, 3);

  pc = parse_probes("[probes]\nx = [1, 2, 3]\ny = [0, 0, 1]\n");
  ASSERT_EQ(pc.probes.size(), 3u);
  EXPECT_EQ(pc.probes[2].name, "probe2");
  EXPECT_TRUE(pc.follow_mesh);

  pc = parse_probes("[case]\nname = \"x\"\n");  // absent section: the default sensor
  EXPECT_TRUE(pc.probes.empty());
  EXPECT_TRUE(pc.follow_mesh);
}

TEST(ProbeConfig, ErrorsNameTheKeyTheProbeAndTheAllowedValues) {
  const std::regex where("^test\\.toml:[0-9]+:[0-9]+: probes\\.([a-z_]+): ");
  struct Bad {
    std::string body, key, needle;
  };
  const std::vector<Bad> bad = {
      {"x = [0.1, 0.2, 0.3]\ny = [0.0, 0.1]", "y", "probe 'probe2' has no y"},
      {"names = [\"a\", \"b\"]\nx = [0.1]\ny = [0.0, 0.1]", "x", "probe 'b' has no x"},
      {"names = [\"a\"]\nx = [0.1, 0.2]\ny = [0.0, 0.1]", "names", "1 names for 2 probes"},
      {"names = [\"a\", \"a\"]\nx = [0.1, 0.2]\ny = [0.0, 0.1]", "names", "'a' is used by"},
      {"names = [\"a b\"]\nx = [0.1]\ny = [0.0]", "names", "name 'a b' of probe 0"},
      {"names = [\"a\", 3]\nx = [0.1, 0.2]\ny = [0.0, 0.1]", "names", "element 1 is not"},
      {"names = \"a\"\nx = [0.1]\ny = [0.0]", "names", "array of strings"},
      {"x = [0.1]\ny = [0.0]\nfolow_mesh = true", "folow_mesh", "did you mean 'follow_mesh'"},
      {"x = 0.1\ny = [0.0]", "x", "expected an array"},
      {"x = [0.1]\ny = [0.0]\nfollow_mesh = 1", "follow_mesh", "expected a boolean"},
  };
  for (const Bad& b : bad) {
    const std::string msg = parse_error("[probes]\n" + b.body + "\n");
    std::smatch mt;
    ASSERT_TRUE(std::regex_search(msg, mt, where)) << msg;
    EXPECT_EQ(mt[1].str(), b.key) << msg;
    EXPECT_NE(msg.find(b.needle), std::string::npos) << msg;
    EXPECT_NE(msg.find("; allowed: "), std::string::npos) << msg;
  }
}

TEST(ProbeConfig, PointsOutsideTheMeshAreErrorsNamingTheProbe) {
  const mesh::Mesh2D m = mesh::box(1.0, 6);
  const std::string body = "[probes]\nnames = [\"in\", \"far\"]\nx = [0.2, 3.0]\ny = [0.1, 0.0]\n";
  const std::string msg = parse_error(body, &m);
  EXPECT_NE(msg.find("test.toml:3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("probes.x: probe 'far' at (3, 0) lies outside the mesh"), std::string::npos)
      << msg;
  // Found after meshing (parsed without the mesh): the same position and key.
  const flow::ProbeConfig pc = parse_probes(body);
  mesh::BuiltMesh bm;
  bm.mesh = m;
  try {
    flow::make_probe_set(bm, pc);
    ADD_FAILURE() << "no error";
  } catch (const core::ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("test.toml:3:"), std::string::npos) << w;
    EXPECT_NE(w.find("probes.x: probe 'far' at (3, 0) lies outside the mesh"), std::string::npos)
        << w;
  }
  EXPECT_THROW(flow::ProbeSet(m, {{"a", Vec2(0, 0)}, {"a", Vec2(0.1, 0)}}), std::invalid_argument);
  EXPECT_THROW(flow::parse_probe_quantity("presure"), std::invalid_argument);
  EXPECT_EQ(flow::parse_probe_quantity("mach"), flow::ProbeQuantity::mach);
}

}  // namespace
