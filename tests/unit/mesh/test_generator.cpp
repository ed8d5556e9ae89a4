// Generated hybrid meshes: structure (check_mesh), quality thresholds, sizes per level, the
// channel tags and geometry, config errors, wall distance against brute force.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "mesh/generator.hpp"
#include "mesh/gmsh_io.hpp"
#include "mesh/mesh_config.hpp"
#include "mesh/naca.hpp"
#include "mesh/quality.hpp"

namespace {

mesh::MeshConfig config(const std::string& toml) {
  auto cfg = core::Config::parse("[mesh]\n" + toml, "test.toml");
  return mesh::parse_mesh_config(cfg.root().sub("mesh", "mesh"));
}

struct Case {
  std::string name, toml;
  int level;
  int min_cells, max_cells;
};

class GeneratedMesh : public ::testing::TestWithParam<Case> {};

// The project acceptance thresholds (mesh/quality.hpp, QualityThresholds{}: triangle angle >= 20
// deg over all triangles, neighbour area ratio <= 5 between cells of the same type, layer jump
// <= 3 over quad/triangle faces, no inverted cell) and check_mesh(), for every built-in mesh.
TEST_P(GeneratedMesh, StructureQualityAndSize) {
  const Case& c = GetParam();
  const auto t0 = std::chrono::steady_clock::now();
  const mesh::BuiltMesh b =
      mesh::generate_mesh(config("level = " + std::to_string(c.level) + "\n" + c.toml));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& e : mesh::check_mesh(b.mesh)) ADD_FAILURE() << "check_mesh: " << e;
  const auto q = mesh::assess(b.mesh, b.wall_tags);
  EXPECT_TRUE(q.all_positive);
  for (const auto& v : mesh::violations(q))
    ADD_FAILURE() << c.name << " level " << c.level << ": " << v;
  std::printf(
      "%s level %d: %d cells (%d layer, %d channel, %d tri), %d surface pts, %d layers, "
      "%.2f s\n%s\n",
      c.name.c_str(), c.level, b.mesh.n_cells(), b.stats.layer_cells, b.stats.channel_cells,
      b.stats.triangles, b.stats.surface_points, b.stats.layers, secs, mesh::format(q).c_str());
  EXPECT_GE(b.mesh.n_cells(), c.min_cells);
  EXPECT_LE(b.mesh.n_cells(), c.max_cells);
  // First-cell height at the walls is the level-scaled value (to within the 1/cos ray factor).
  EXPECT_NEAR(q.first_height_min, b.stats.first_height, 0.35 * b.stats.first_height);
}

INSTANTIATE_TEST_SUITE_P(
    Levels, GeneratedMesh,
    ::testing::Values(
        Case{"naca4412_channel", "", 0, 12000, 15000},
        Case{"naca4412_channel", "", 1, 50000, 60000},
        Case{"naca4412_channel", "", 2, 180000, 260000},
        Case{"naca4412_channel_rect", "farfield = \"rectangle\"\n", 0, 10000, 16000},
        Case{"naca4412_nochannel", "[mesh.channel]\nenabled = false", 0, 6000, 16000},
        Case{"naca4412_nochannel", "[mesh.channel]\nenabled = false", 1, 25000, 60000},
        Case{"naca4412_sharp", "trailing_edge = \"sharp\"\n", 0, 10000, 16000},
        Case{"naca4412_sharp", "trailing_edge = \"sharp\"\n", 1, 45000, 62000},
        Case{"naca0012_tmr_rect", "body = \"naca0012_tmr\"\nfarfield = \"rectangle\"\n", 0, 5000,
             16000},
        Case{"naca0012_tmr", "body = \"naca0012_tmr\"\n", 1, 20000, 60000},
        Case{"circle", "body = \"circle\"\n", 0, 3000, 20000},
        Case{"circle_rect", "body = \"circle\"\nfarfield = \"rectangle\"\n", 0, 3000, 20000}),
    [](const auto& info) { return info.param.name + "_level" + std::to_string(info.param.level); });

// A sharp trailing edge (TMR's NACA 0012: its direction turns by ~164 deg) with one bisector ray
// leaves the first layer cells beside it nearly degenerate (angles 8 and 172 deg at level 0 of
// cases/verification/naca0012_mesher.toml, the cells where that case's alpha = 15 deg solve
// blew up); mesh.fan_angle below the turn gives the corner a fan of rays instead.
TEST(Generator, FanAtASharpTrailingEdgeKeepsTheLayerCellsShapely) {
  const std::string toml =
      "body = \"naca0012_tmr\"\nlevel = 0\nfarfield_radius = 500.0\nfarfield_spacing = 50.0\n"
      "first_cell_height = 2e-6\ngrowth_ratio = 1.06\nlayer_thickness = 0.04\n"
      "leading_edge_spacing = 0.00005\ntrailing_edge_spacing = 0.0005\n";
  const mesh::BuiltMesh bisector = mesh::generate_mesh(config(toml));
  const mesh::BuiltMesh fan = mesh::generate_mesh(config(toml + "fan_angle = 150\n"));
  EXPECT_EQ(bisector.stats.fans, 0);
  EXPECT_EQ(fan.stats.fans, 1);  // the trailing edge only
  for (const auto& e : mesh::check_mesh(fan.mesh)) ADD_FAILURE() << "check_mesh: " << e;
  const auto qb = mesh::assess(bisector.mesh, bisector.wall_tags);
  const auto qf = mesh::assess(fan.mesh, fan.wall_tags);
  EXPECT_GT(qb.quad_max_angle, 170.0);
  EXPECT_LT(qb.quad_min_angle, 10.0);
  EXPECT_LT(qf.quad_max_angle, 150.0);
  EXPECT_GT(qf.quad_min_angle, 30.0);
  EXPECT_TRUE(qf.all_positive);
  // The price: the fan's cells at the corner are as small as the first layer in both directions,
  // beside wall cells as long as the trailing-edge spacing, so the neighbour area ratio exceeds
  // the generator's threshold there (the default, no fan, meets it).
  EXPECT_TRUE(mesh::violations(qb).empty());
  EXPECT_GT(qf.max_area_ratio, 100.0);
  // Every wall face keeps the nominal first-cell height (the bisector ray's length factor is
  // clamped at 2 where the wedge would need 7, so its neighbours were thinner).
  EXPECT_NEAR(qf.first_height_min, 2e-6 * 2.0, 1e-3 * 4e-6);  // level 0 doubles the height
  EXPECT_LT(qb.first_height_min, 0.7 * 4e-6);
}

TEST(GeneratorConfig, FanAngleIsChecked) {
  EXPECT_EQ(config("").fan_angle_deg, 179.0);
  EXPECT_EQ(config("fan_angle = 150\n").fan_angle_deg, 150.0);
  try {
    config("fan_angle = 190\n");
    ADD_FAILURE() << "fan_angle = 190 accepted";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh.fan_angle"), std::string::npos) << e.what();
  }
}

// mesh.split on an imported mesh: the TMR NACA 0012 225x65 C-grid split once has 4x the cells,
// twice the wall faces, and passes check_mesh; without import_body the new wall nodes stay on the
// straight faces, so the area is unchanged.
TEST(Generator, SplitImportedTmrGrid) {
  const std::string file = std::string(BLEEDFOIL_SHARED_DIR) + "/data/tmr/naca0012_225x65.msh";
  const auto base = mesh::generate_mesh(config("body = \"file\"\nfile = \"" + file + "\"\n"));
  const auto b =
      mesh::generate_mesh(config("body = \"file\"\nfile = \"" + file + "\"\nsplit = 1\n"));
  EXPECT_EQ(b.mesh.n_cells(), 4 * base.mesh.n_cells());
  EXPECT_TRUE(mesh::check_mesh(b.mesh).empty());
  const int t = b.mesh.find_tag("wall");
  ASSERT_GE(t, 0);
  EXPECT_EQ(b.mesh.faces_end(t) - b.mesh.faces_begin(t),
            2 * (base.mesh.faces_end(t) - base.mesh.faces_begin(t)));
  EXPECT_NEAR(b.mesh.total_area(), base.mesh.total_area(), 1e-10 * base.mesh.total_area());
}

// A body that is not the grid's is refused, naming mesh.import_body and the allowed values: the
// TMR NACA 4412 grid has a sharp trailing edge (the default open one is 1.2e-3 off), the flat
// plate is no NACA 0012.
TEST(Generator, SplitRefusesABodyThatIsNotTheGrids) {
  const std::string dir = std::string(BLEEDFOIL_SHARED_DIR) + "/data/tmr/";
  for (const std::string& toml :
       {"file = \"" + dir + "naca4412_113x33.msh\"\nimport_body = \"naca\"\n",
        "file = \"" + dir + "flatplate_35x25.msh\"\nimport_body = \"naca0012_tmr\"\n"}) {
    try {
      mesh::generate_mesh(config("body = \"file\"\nsplit = 1\n" + toml));
      ADD_FAILURE() << "should be refused: " << toml;
    } catch (const std::invalid_argument& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find("mesh.import_body"), std::string::npos) << w;
      EXPECT_NE(w.find("\"none\""), std::string::npos) << w;
    }
  }
  // The plate itself splits without a body.
  const auto p = mesh::generate_mesh(
      config("body = \"file\"\nsplit = 1\nfile = \"" + dir + "flatplate_35x25.msh\"\n"));
  EXPECT_TRUE(mesh::check_mesh(p.mesh).empty());
}

struct SplitCase {
  std::string grid, import_body, toml;
  int split;
  friend void PrintTo(const SplitCase& c, std::ostream* os) {
    *os << c.grid << " import_body " << c.import_body << " split " << c.split;
  }
};

class SplitOntoBody : public ::testing::TestWithParam<SplitCase> {};

// mesh.split with import_body: every new wall node lies on the true body, the coarse nodes stay,
// the wall is no longer the faceted coarse one (each new wall node sits at the body's distance
// from the coarse face, 35 to 300 first-cell heights), check_mesh is clean and the quality is
// that of the split without projection (split_onto_body in mesh/generator.cpp, docs/mesh.md).
TEST_P(SplitOntoBody, WallNodesOnTheBodyAndNoCellInverts) {
  const SplitCase& c = GetParam();
  const std::string head = "body = \"file\"\nfile = \"" + std::string(BLEEDFOIL_SHARED_DIR) +
                           "/data/tmr/" + c.grid + ".msh\"\n" + c.toml;
  const auto base = mesh::generate_mesh(config(head));
  const std::string split = "split = " + std::to_string(c.split) + "\n";
  auto t0 = std::chrono::steady_clock::now();
  const auto flat =
      mesh::generate_mesh(config(head + split + "import_body = \"none\"\n"));  // straight faces
  const double secs0 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t0 = std::chrono::steady_clock::now();
  const auto b =
      mesh::generate_mesh(config(head + split + "import_body = \"" + c.import_body + "\"\n"));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(b.body);
  const mesh::Mesh2D& m = b.mesh;
  const int nsub = 1 << c.split;
  ASSERT_EQ(m.n_cells(), nsub * nsub * base.mesh.n_cells());
  ASSERT_EQ(m.n_nodes(), flat.mesh.n_nodes());
  for (const auto& e : mesh::check_mesh(m)) ADD_FAILURE() << "check_mesh: " << e;
  const auto q = mesh::assess(m, b.wall_tags), q0 = mesh::assess(flat.mesh, flat.wall_tags),
             qb = mesh::assess(base.mesh, base.wall_tags);
  EXPECT_TRUE(q.all_positive);
  EXPECT_GT(q.min_area, 0.0);

  // New wall nodes of base face f are base.n_nodes() + f (nsub - 1) + k - 1 (split.hpp order).
  const int tw = base.mesh.find_tag("wall");
  double on_body = 0.0, offset_max = 0.0, sag_max = 0.0, sag_err = 0.0;
  int faces_checked = 0;
  for (int f = base.mesh.faces_begin(tw); f < base.mesh.faces_end(tw); ++f) {
    const mesh::Vec2 a = base.mesh.nodes[base.mesh.faces[f].n0];
    const mesh::Vec2 z = base.mesh.nodes[base.mesh.faces[f].n1];
    EXPECT_EQ(m.nodes[base.mesh.faces[f].n0], a);  // coarse nodes stay
    const mesh::Vec2 u = (z - a).normalized();
    const auto off = [&](const mesh::Vec2& p) {
      return std::abs((p - a).x() * u.y() - (p - a).y() * u.x());
    };
    // Sagitta of the body arc over this face, sampled between the end nodes' parameters.
    // (A sharp trailing edge is both t = 0 and t = 1 of piece 0: its two faces are skipped.)
    const auto la = b.body->locate(a), lz = b.body->locate(z);
    const bool arc = la.piece == lz.piece && std::abs(lz.t - la.t) < 0.25;
    double sag = 0.0;
    if (arc) {
      for (int i = 1; i < 200; ++i)
        sag = std::max(sag, off(b.body->point(la.piece, la.t + (lz.t - la.t) * i / 200.0)));
    }
    for (int k = 1; k < nsub; ++k) {
      const mesh::Vec2& p = m.nodes[base.mesh.n_nodes() + f * (nsub - 1) + k - 1];
      EXPECT_NEAR((p - (a + (static_cast<double>(k) / nsub) * (z - a))).dot(u), 0.0,
                  1e-2 * (z - a).norm());  // still spread along the face
      on_body = std::max(on_body, (b.body->project(p) - p).norm());
      offset_max = std::max(offset_max, off(p));
      if (2 * k == nsub && arc) {  // mid node: at the arc's sagitta (of the largest, see below)
        sag_err = std::max(sag_err, std::abs(off(p) - sag));
        ++faces_checked;
      }
    }
    sag_max = std::max(sag_max, sag);
  }
  EXPECT_LT(on_body, 1e-12);
  EXPECT_GT(faces_checked, 50);
  // (to 2% of the largest: the mid node of an arc with varying curvature, e.g. around the 4412's
  // inflection, is not the arc's farthest point from the chord; 0.4% on the 0012 grids)
  EXPECT_LT(sag_err, 0.02 * sag_max);
  EXPECT_NEAR(offset_max, sag_max, 0.05 * sag_max);
  EXPECT_GT(offset_max, 10.0 * q.first_height_min);  // the faceting error was the larger one

  // Quality: that of the unprojected split (same topology), cell by cell within a few percent.
  EXPECT_GE(q.quad_min_angle, q0.quad_min_angle - 0.5);
  EXPECT_LE(q.quad_max_angle, q0.quad_max_angle + 0.5);
  EXPECT_LE(q.max_area_ratio, 1.05 * q0.max_area_ratio);
  EXPECT_GE(q.first_height_min, 0.9 * q0.first_height_min);
  EXPECT_GE(q.min_area, 0.9 * q0.min_area);
  double r_lo = 1e300, r_hi = 0.0;
  for (int i = 0; i < m.n_cells(); ++i) {
    r_lo = std::min(r_lo, m.cell_area[i] / flat.mesh.cell_area[i]);
    r_hi = std::max(r_hi, m.cell_area[i] / flat.mesh.cell_area[i]);
  }
  EXPECT_GT(r_lo, 0.9);
  EXPECT_LT(r_hi, 1.1);
  std::printf(
      "%s split %d: %d cells, %.2f s (unprojected %.2f s); new wall nodes off the body <= %.1e, "
      "off the coarse faces "
      "<= %.3e (sagitta %.3e, mid-node error <= %.2f%% of it); first-cell h %.3e (base %.3e, "
      "unprojected "
      "%.3e); min area %.3e (unprojected %.3e); quad angles %.2f..%.2f (unprojected %.2f..%.2f); "
      "area ratio %.3f (unprojected %.3f); cell area / unprojected %.4f..%.4f\n",
      c.grid.c_str(), c.split, m.n_cells(), secs, secs0, on_body, offset_max, sag_max,
      100 * sag_err / sag_max, q.first_height_min, qb.first_height_min, q0.first_height_min,
      q.min_area, q0.min_area, q.quad_min_angle, q.quad_max_angle, q0.quad_min_angle,
      q0.quad_max_angle, q.max_area_ratio, q0.max_area_ratio, r_lo, r_hi);
}

// The TMR NACA 4412 grids fit the closed-trailing-edge 4412 to 4e-8.
const char* const kSharp4412 = "naca = \"4412\"\ntrailing_edge = \"sharp\"\n";

INSTANTIATE_TEST_SUITE_P(Generator, SplitOntoBody,
                         ::testing::Values(SplitCase{"naca0012_225x65", "naca0012_tmr", "", 1},
                                           SplitCase{"naca0012_225x65", "naca0012_tmr", "", 2},
                                           SplitCase{"naca0012_113x33", "naca0012_tmr", "", 1},
                                           SplitCase{"naca0012_113x33", "naca0012_tmr", "", 2},
                                           SplitCase{"naca4412_225x65", "naca", kSharp4412, 1},
                                           SplitCase{"naca4412_225x65", "naca", kSharp4412, 2},
                                           SplitCase{"naca4412_113x33", "naca", kSharp4412, 2}),
                         [](const auto& info) {
                           return "SplitImportedTmrGridProjectsWallNodes_" + info.param.grid +
                                  "_split" + std::to_string(info.param.split);
                         });

TEST(Generator, ChannelTagsAndGeometry) {
  const auto b = mesh::generate_mesh(config("level = 0"));
  ASSERT_TRUE(b.channel.has_value());
  for (const char* t : {"wall", "channel_fore", "channel_aft", "farfield"}) {
    EXPECT_GE(b.mesh.find_tag(t), 0) << t;
    EXPECT_GT(b.mesh.faces_end(b.mesh.find_tag(t)) - b.mesh.faces_begin(b.mesh.find_tag(t)), 0);
  }
  EXPECT_EQ(b.wall_tags, (std::vector<std::string>{"wall", "channel_fore", "channel_aft"}));
  // The constriction wall points are w0 apart, normal to the channel direction.
  const auto& ch = *b.channel;
  EXPECT_NEAR((ch.constriction_fore() - ch.constriction_aft()).norm(), 0.01, 1e-12);
  EXPECT_NEAR((ch.constriction_fore() - ch.constriction_aft()).dot(ch.constriction_direction()),
              0.0, 1e-12);
  // The fore wall faces lie on the fore wall of the geometry: nodes within w0 of the centreline.
  const int tf = b.mesh.find_tag("channel_fore");
  for (int f = b.mesh.faces_begin(tf); f < b.mesh.faces_end(tf); ++f) {
    const mesh::Vec2 p = b.mesh.face_centroid[f];
    EXPECT_TRUE(b.body->inside(p) || b.body->locate(p).distance < 1e-6);
  }
}

// mesh.channel.plug: the channel grid columns around plug_station are left out and the two grid
// lines that bound the gap become the wall "channel_plug"; the rest of the mesh is the unplugged
// one (same cells otherwise, same tags), so the plugged case differs only by the blocked channel.
TEST(Generator, ChannelPlugBlocksTheChannel) {
  const auto open = mesh::generate_mesh(config("level = 0"));
  const auto b = mesh::generate_mesh(config("level = 0\n[mesh.channel]\nplug = true"));
  EXPECT_EQ(b.wall_tags,
            (std::vector<std::string>{"wall", "channel_fore", "channel_aft", "channel_plug"}));
  ASSERT_GE(b.stats.plug_columns, 1);
  EXPECT_EQ(open.stats.plug_columns, 0);
  EXPECT_EQ(b.mesh.find_tag("channel_plug") >= 0, true);
  EXPECT_EQ(open.mesh.find_tag("channel_plug"), -1);
  const int J = (open.stats.channel_cells - b.stats.channel_cells) / b.stats.plug_columns;
  ASSERT_GT(J, 0);
  EXPECT_EQ(open.mesh.n_cells() - b.mesh.n_cells(), b.stats.plug_columns * J);
  const int tp = b.mesh.find_tag("channel_plug");
  ASSERT_EQ(b.mesh.faces_end(tp) - b.mesh.faces_begin(tp), 2 * J);
  // Two grid lines across the channel, each about one width w0 long (the walls are offsets of
  // the centreline by w0/2; a grid line is straight between them, so it is w0 long up to the
  // centreline's turning over the line), one on each side of the gap.
  const auto& ch = *b.channel;
  const double w0 = ch.width();
  double length = 0.0;
  mesh::Vec2 mid = mesh::Vec2::Zero();
  for (int f = b.mesh.faces_begin(tp); f < b.mesh.faces_end(tp); ++f) {
    length += b.mesh.face_length[f];
    mid += b.mesh.face_centroid[f] / (2.0 * J);
  }
  EXPECT_NEAR(length, 2.0 * w0, 0.02 * w0);
  // Where: near the centreline at the fraction plug_station of the wall stations (the grid
  // columns run from fore_s0 to fore_s1 on the fore wall), within one width.
  const double s = 0.5 * (ch.fore_s0() + ch.aft_s0()) +
                   0.15 * (0.5 * (ch.fore_s1() + ch.aft_s1()) - 0.5 * (ch.fore_s0() + ch.aft_s0()));
  EXPECT_LT((mid - ch.centre(s)).norm(), w0);
  // The area left out is the plug: w0 times the gap between the two lines.
  mesh::Vec2 c0 = mesh::Vec2::Zero(), c1 = mesh::Vec2::Zero();
  for (int k = 0; k < J; ++k) {
    c0 += b.mesh.face_centroid[b.mesh.faces_begin(tp) + k] / J;
    c1 += b.mesh.face_centroid[b.mesh.faces_begin(tp) + J + k] / J;
  }
  const double gap = (c1 - c0).norm();
  EXPECT_GT(gap, 0.5 * w0);
  EXPECT_NEAR(open.mesh.total_area() - b.mesh.total_area(), w0 * gap, 0.05 * w0 * gap);
  // Every plug face has its cell on the far side of the gap: the gap holds no cell.
  for (int f = b.mesh.faces_begin(tp); f < b.mesh.faces_end(tp); ++f) {
    const mesh::Vec2 out = b.mesh.face_centroid[f] + 0.25 * gap * b.mesh.face_normal[f];
    EXPECT_LT((out - mid).norm(), (b.mesh.face_centroid[f] - mid).norm()) << "face " << f;
  }
  // A plug that would reach a mouth is refused, naming the key.
  for (const char* at : {"0.01", "0.99"}) {
    try {
      mesh::generate_mesh(
          config(std::string("level = 0\n[mesh.channel]\nplug = true\n") + "plug_station = " + at));
      ADD_FAILURE() << "plug_station " << at << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("mesh.channel.plug_station"), std::string::npos)
          << e.what();
    }
  }
}

TEST(Generator, RectangleFarfieldTags) {
  const auto b = mesh::generate_mesh(config("level = 0\nfarfield = \"rectangle\""));
  for (const char* t : {"inlet", "outlet", "top", "bottom"}) EXPECT_GE(b.mesh.find_tag(t), 0) << t;
  EXPECT_LT(b.mesh.find_tag("farfield"), 0);
}

TEST(Generator, WallDistanceMatchesBruteForce) {
  auto b = mesh::generate_mesh(config("level = 0"));
  b.mesh.compute_wall_distance(b.wall_tags);
  std::vector<int> wall_faces;
  for (const auto& t : b.wall_tags) {
    const int k = b.mesh.find_tag(t);
    for (int f = b.mesh.faces_begin(k); f < b.mesh.faces_end(k); ++f) wall_faces.push_back(f);
  }
  for (int c = 0; c < b.mesh.n_cells(); c += 37) {
    double d = 1e300;
    for (int f : wall_faces) {
      const auto& fc = b.mesh.faces[f];
      d = std::min(d, mesh::point_segment_distance(b.mesh.cell_centroid[c], b.mesh.nodes[fc.n0],
                                                   b.mesh.nodes[fc.n1]));
    }
    ASSERT_NEAR(b.mesh.wall_distance[c], d, 1e-14 * (1.0 + d)) << "cell " << c;
  }
}

TEST(Generator, WritesGmshThatReadsBack) {
  const auto b = mesh::generate_mesh(config("level = 0"));
  const auto file = std::filesystem::temp_directory_path() / "bf_test_generator.msh";
  mesh::write_gmsh(b.mesh, file);
  const auto back = mesh::read_gmsh(file);
  EXPECT_EQ(back.n_cells(), b.mesh.n_cells());
  std::filesystem::remove(file);
}

TEST(Generator, Deterministic) {
  const auto a = mesh::build_mesh(config("level = 0"));
  const auto b = mesh::build_mesh(config("level = 0"));
  EXPECT_EQ(a.hash(), b.hash());
}

TEST(GeneratorConfig, BadGeometryFailsBeforeMeshing) {
  EXPECT_THROW(mesh::generate_mesh(config("[mesh.channel]\nwidth = 0.05")), std::invalid_argument);
  EXPECT_THROW(mesh::generate_mesh(config("[mesh.channel]\noutlet_x = 0.999")),
               std::invalid_argument);
  EXPECT_THROW(config("[mesh.channel]\ninlet_x = 1.5"), core::ConfigError);
  EXPECT_THROW(config("first_cell_height = 0.05\nlayer_thickness = 0.01"), core::ConfigError);
  EXPECT_THROW(config("body = \"sphere\""), core::ConfigError);
  EXPECT_THROW(config("naca = \"44x2\""), core::ConfigError);
  EXPECT_THROW(config("levle = 1"), core::ConfigError);
  EXPECT_THROW(config("layers = 10\nlayer_thickness = 0.02"), core::ConfigError);
  try {
    mesh::generate_mesh(config("[mesh.channel]\nwidth = 0.05"));
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mesh.channel"), std::string::npos) << e.what();
  }
}

/// The resolved [mesh] table of `toml` (the [mesh] body) as TOML text.
std::string resolved_mesh(const std::string& toml) {
  auto cfg = core::Config::parse("[mesh]\n" + toml, "test.toml");
  (void)mesh::parse_mesh_config(cfg.root().sub("mesh", "mesh"));
  std::ostringstream s;
  s << toml::toml_formatter{cfg.resolved()};
  return s.str();
}

// Found by fuzz_config: the resolved configuration held both layers and layer_thickness, which
// parse_mesh_config refused when it read it back ("give either layers or layer_thickness").
TEST(GeneratorConfig, ResolvedLayersChoiceIsValidInput) {
  for (const char* toml :
       {"", "layers = 12", "layer_thickness = 0.02", "layers = 0\nlayer_thickness = 0.02"}) {
    const std::string first = resolved_mesh(toml);
    const auto body = first.substr(first.find("[mesh]\n") + 7);
    std::string again;
    ASSERT_NO_THROW(again = resolved_mesh(body)) << toml << "\n" << first;
    EXPECT_EQ(again, first) << toml;
  }
  EXPECT_EQ(resolved_mesh("layers = 12").find("layer_thickness"), std::string::npos);
  EXPECT_EQ(config("layers = 0\nlayer_thickness = 0.02").layer_thickness, 0.02);
  try {
    config("layers = 10\nlayer_thickness = 0.02");
    ADD_FAILURE() << "layers > 0 with layer_thickness accepted";
  } catch (const core::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("test.toml:3:", 0), 0u) << m;
    EXPECT_NE(m.find("mesh.layer_thickness: give either layers > 0 or layer_thickness"),
              std::string::npos)
        << m;
  }
}

TEST(GeneratorConfig, StructuredCellCountMatchesTheBuiltMesh) {
  for (const char* body : {"rectangle", "box", "flat_plate"})
    for (const char* variant : {"quad", "tri", "mixed", "perturbed"})
      for (int level : {0, 1, 2}) {
        const std::string toml = fmt::format(
            "body = \"{}\"\nlevel = {}\n[mesh.structured]\nnx = 5\nny = 3\nupstream_cells = 2\n"
            "variant = \"{}\"",
            body, level, variant);
        const mesh::MeshConfig c = config(toml);
        EXPECT_EQ(mesh::structured_cells(c), mesh::build_mesh(c).n_cells()) << toml;
      }
  EXPECT_EQ(mesh::structured_cells(config("body = \"naca\"")), 0);
}

// Found by fuzz_config: nx = ny = 100000 passed the [mesh.structured] ranges and overflowed
// int in the rectangle builder ((nx + 1) * (ny + 1) nodes; UBSan: signed integer overflow).
TEST(GeneratorConfig, StructuredMeshSizeIsLimited) {
  const auto rect = [](int level, int n, const char* variant) {
    return fmt::format(
        "body = \"rectangle\"\nlevel = {}\n[mesh.structured]\nnx = {}\nny = {}\nvariant = "
        "\"{}\"",
        level, n, n, variant);
  };
  // 4096 x 4096 = 2^24 quads at level 3 is the largest accepted; as triangles it is twice that.
  EXPECT_EQ(mesh::structured_cells(config(rect(3, 1024, "quad"))), mesh::max_structured_cells);
  EXPECT_THROW(config(rect(3, 1024, "tri")), core::ConfigError);
  try {
    config(rect(1, 100000, "quad"));
    ADD_FAILURE() << "100000 x 100000 cells accepted";
  } catch (const core::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mesh.structured.nx: body = rectangle at level 1 has 10000000000 cells"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("allowed: at most 16777216 cells"), std::string::npos) << m;
  }
  EXPECT_THROW(config("body = \"flat_plate\"\nlevel = 3\n[mesh.structured]\nnx = 100000\n"
                      "ny = 100000"),
               core::ConfigError);
  EXPECT_THROW(config("body = \"box\"\nlevel = 3\n[mesh.structured]\nnx = 100000"),
               core::ConfigError);
}

TEST(GeneratorConfig, FactoriesListed) {
  const auto names = mesh::mesh_factories();
  for (const char* n :
       {"naca", "naca0012_tmr", "circle", "points", "file", "rectangle", "flat_plate", "box"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  EXPECT_EQ(mesh::build_mesh(config("body = \"box\"\n[mesh.structured]\nnx = 4")).n_cells(), 16);
}

}  // namespace
