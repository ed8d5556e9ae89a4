#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "mesh/generator.hpp"
#include "mesh/mesh_config.hpp"
#include "solver/app/case.hpp"
#include "solver/app/outputs.hpp"

namespace {

std::filesystem::path temp_file(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("bleedfoil_test_outputs_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

}  // namespace

TEST(OutputRegistry, DeclareSetGetAndDuplicates) {
  app::OutputRegistry reg;
  const int a = reg.add("Cur_Time", "time", "t");
  reg.add("CL", "forces", "lift");
  EXPECT_EQ(reg.find("CL"), 1);
  EXPECT_EQ(reg.find("nope"), -1);
  reg.set(a, 0.5);
  reg.set("CL", 1.25);
  EXPECT_EQ(reg.get("Cur_Time"), 0.5);
  EXPECT_EQ(reg.get(1), 1.25);
  EXPECT_THROW(reg.add("CL", "forces", "again"), std::logic_error);
  EXPECT_THROW(reg.set("CD", 1.0), std::logic_error);
}

TEST(HistoryWriter, FullPrecisionRowsAndRestartDropsLaterRows) {
  const auto f = temp_file("history.csv");
  app::OutputRegistry reg;
  reg.add("Time_Iter", "time", "n");
  reg.add("Cur_Time", "time", "t");
  reg.add("CL", "forces", "lift");
  {
    app::HistoryWriter w(f, reg);
    for (int n = 0; n <= 5; ++n) {
      reg.set("Time_Iter", n);
      reg.set("Cur_Time", 0.03 * n);
      reg.set("CL", 1.0 / 3.0 + n);
      w.write_row(reg);
    }
  }
  auto t = app::read_csv(f);
  ASSERT_EQ(t.rows.size(), 6u);
  EXPECT_EQ(t.header, (std::vector<std::string>{"Time_Iter", "Cur_Time", "CL"}));
  EXPECT_EQ(t.rows[2][2], 1.0 / 3.0 + 2);  // round-trips exactly (17 significant digits)
  // Restart at t = 0.06 (row 2): rows 3..5 are dropped, new rows appended after row 2.
  {
    app::HistoryWriter w(f, reg, 0.06);
    reg.set("Time_Iter", 3);
    reg.set("Cur_Time", 0.09);
    reg.set("CL", 42.0);
    w.write_row(reg);
  }
  t = app::read_csv(f);
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(t.rows[3][2], 42.0);
  EXPECT_EQ(t.rows[2][0], 2.0);
  // A history with other columns cannot be continued.
  app::OutputRegistry other;
  other.add("Time_Iter", "time", "n");
  EXPECT_THROW(app::HistoryWriter(f, other, 0.0), std::runtime_error);
  // A torn last row (killed process) is dropped on restart.
  { std::ofstream(f, std::ios::app) << "4,0.12"; }
  { app::HistoryWriter w(f, reg, 1.0); }
  EXPECT_EQ(app::read_csv(f).rows.size(), 4u);
  std::filesystem::remove_all(f.parent_path());
}

TEST(HistoryWriter, UnwritableDirectoryIsAClearError) {
  app::OutputRegistry reg;
  reg.add("Cur_Time", "time", "t");
  try {
    app::HistoryWriter w("/nonexistent-dir/history.csv", reg);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/history.csv"), std::string::npos);
  }
}

// --- the case loader (app::parse_case) ------------------------------------------------------

namespace {

const char* const k_rectangle_case = R"([case]
name = "t"
mode = "steady"
[mesh]
body = "rectangle"
level = 3
[mesh.structured]
nx = 1024
ny = 1024
[flow]
physics = "euler"
mach = 0.5
[bc.left]
type = "farfield"
[bc.right]
type = "farfield"
[bc.bottom]
type = "symmetry"
[bc.top]
type = "farfield"
)";

}  // namespace

// Found by fuzz_config: `check` built structured meshes at full size to learn their tags (a
// 3000 x 3000 rectangle took over 10 s and 1 GB under the sanitizers; at the limit of 2^24
// cells it takes minutes and gigabytes).
TEST(CaseConfig, StructuredMeshTagsComeWithoutBuildingTheMesh) {
  const auto t0 = std::chrono::steady_clock::now();
  const app::Case c = app::parse_case(core::Config::parse(k_rectangle_case, "rect.toml"));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(c.mesh_tags, (std::vector<std::string>{"left", "right", "bottom", "top"}));
  EXPECT_LT(seconds, 2.0) << "parse_case built the 2^24-cell mesh";
  mesh::MeshConfig fp = c.mesh;
  fp.body = "flat_plate";
  EXPECT_EQ(app::mesh_tag_names(fp),
            (std::vector<std::string>{"inflow", "outflow", "symmetry", "farfield", "wall"}));
  fp.body = "box";
  EXPECT_EQ(app::mesh_tag_names(fp), (std::vector<std::string>{"farfield"}));
}

// The tags a case's [bc] tables are checked against are predicted without building the
// generated airfoil meshes: the prediction must be the built mesh's tags, the channel plug's
// wall included (mesh.channel.plug).
TEST(CaseConfig, PredictedAirfoilTagsAreTheBuiltOnes) {
  for (const bool plug : {false, true}) {
    auto cfg = core::Config::parse(
        std::string("[mesh]\nlevel = 0\n[mesh.channel]\nplug = ") + (plug ? "true" : "false"),
        "mesh.toml");
    const mesh::MeshConfig m = mesh::parse_mesh_config(cfg.root().sub("mesh", "mesh"));
    std::vector<std::string> predicted = app::mesh_tag_names(m);
    std::vector<std::string> built = mesh::build_mesh(m).tags;
    std::sort(predicted.begin(), predicted.end());
    std::sort(built.begin(), built.end());
    EXPECT_EQ(predicted, built) << "plug = " << plug;
  }
}

// Found while reviewing the fuzz_config harness: `control = 1` was read as an absent [control]
// table, i.e. a default PCAC controller was silently added.
TEST(CaseConfig, ControlThatIsNotATableIsRefused) {
  std::string text = std::string("control = 1\n") + k_rectangle_case;
  const std::string steady = "mode = \"steady\"";
  text.replace(text.find(steady), steady.size(), "mode = \"unsteady\"");
  text += "[time]\nscheme = \"bdf2\"\ndt = 0.1\nt_end = 1.0\n[motion]\ntype = \"none\"\n";
  try {
    app::parse_case(core::Config::parse(text, "ctl.toml"));
    FAIL() << "control = 1 accepted";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ctl.toml:1:11: control: expected a table, got a integer"),
              std::string::npos)
        << e.what();
  }
}
