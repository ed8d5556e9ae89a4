#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "mesh/gmsh_io.hpp"
#include "mesh/quality.hpp"
#include "mesh/structured.hpp"

namespace {

namespace fs = std::filesystem;
using mesh::Mesh2D;

const fs::path kShared = BLEEDFOIL_SHARED_DIR;
const fs::path kSource = BLEEDFOIL_SOURCE_DIR;

/// A 1 x 1 quad with a wall on all four sides, as MSH 2.2 lines (1-based line numbers = index+1).
std::vector<std::string> base_lines() {
  return {"$MeshFormat",
          "2.2 0 8",
          "$EndMeshFormat",
          "$PhysicalNames",
          "2",
          "1 1 \"wall\"",
          "2 2 \"fluid\"",
          "$EndPhysicalNames",
          "$Nodes",
          "4",
          "1 0 0 0",
          "2 1 0 0",
          "3 1 1 0",
          "4 0 1 0",
          "$EndNodes",
          "$Elements",
          "5",
          "1 1 2 1 1 1 2",
          "2 1 2 1 1 2 3",
          "3 1 2 1 1 3 4",
          "4 1 2 1 1 4 1",
          "5 3 2 2 2 1 2 3 4",
          "$EndElements"};
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

/// The error message of reading `text`, or "" when it reads fine.
std::string read_error(const std::string& text) {
  try {
    mesh::read_gmsh_text(text, "bad.msh");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

struct BadCase {
  const char* name;
  std::string text;
  int line;           ///< expected FILE:LINE
  const char* words;  ///< expected part of the message
};

std::vector<BadCase> bad_cases() {
  std::vector<BadCase> c;
  const auto with = [](int line, const std::string& text) {
    auto l = base_lines();
    l[line - 1] = text;
    return join(l);
  };
  const auto without = [](int line) {
    auto l = base_lines();
    l.erase(l.begin() + (line - 1));
    return join(l);
  };
  auto lines = base_lines();
  c.push_back({"truncated", join({lines.begin(), lines.begin() + 12}), 12,
               "unexpected end of file in $Nodes (2 more nodes expected)"});
  const std::string all = join(lines);
  c.push_back({"truncated mid-line", all.substr(0, all.find("3 1 1 0") + 3), 13,
               "expected 4 value(s) (node tag, x, y, z), got 2"});
  c.push_back({"bad count", with(10, "four"), 10, "is not an integer"});
  c.push_back({"negative count", with(10, "-4"), 10, "must not be negative"});
  c.push_back({"huge count", with(17, "100000000"), 17, "larger than the rest of the file"});
  c.push_back({"count too small", with(10, "3"), 14, "expected $EndNodes"});
  c.push_back({"node index out of range", with(22, "5 3 2 2 2 1 2 3 9"), 22,
               "node 9, which is not in $Nodes"});
  c.push_back({"nan coordinate", with(12, "2 nan 0 0"), 12, "x is not finite"});
  c.push_back({"inf coordinate", with(12, "2 1 inf 0"), 12, "y is not finite"});
  c.push_back({"garbage coordinate", with(12, "2 1.0x 0 0"), 12, "is not a number"});
  c.push_back({"missing $EndNodes", without(15), 15, "expected $EndNodes, got '$Elements'"});
  c.push_back(
      {"missing $EndElements", without(23), 22, "unexpected end of file before $EndElements"});
  c.push_back({"unknown element type", with(19, "2 99 2 1 1 2 3"), 19, "unknown element type 99"});
  c.push_back({"second-order element", with(22, "5 9 2 2 2 1 2 3 4 1 2"), 22, "not supported"});
  c.push_back({"3D element", with(22, "5 4 2 2 2 1 2 3 4"), 22, "only 2D meshes"});
  c.push_back({"3D mesh", with(13, "3 1 1 0.5"), 13, "only planar 2D meshes"});
  c.push_back({"wrong node count", with(22, "5 3 2 2 2 1 2 3"), 22, "expected 9 value(s)"});
  c.push_back({"duplicate node tag", with(13, "2 1 1 0"), 13, "node tag 2 appears twice"});
  c.push_back({"version", with(2, "3.0 0 8"), 2, "allowed: 2.2, 4.1"});
  c.push_back({"binary", with(2, "2.2 1 8"), 2, "binary"});
  c.push_back({"unclosed section", join(lines) + "$Comments\nhello\n", 24, "is not closed"});
  c.push_back({"no format first", join({lines.begin() + 8, lines.end()}), 1, "must start with"});
  c.push_back({"empty", "", 0, "empty file"});
  c.push_back({"unquoted name", with(6, "1 1 wall"), 6, "double quotes"});
  // Found by fuzz_gmsh: a carriage return inside a name was read, and the writer then refused
  // the tag (a mesh that reads must write back).
  c.push_back({"control character in a name", with(6, "1 1 \"wa\rll\""), 6,
               "control character 0x0d at column 8"});
  {
    auto l = base_lines();
    l[12] = "3 2 0 0";
    l[13] = "4 3 0 0";
    c.push_back({"zero-area cell", join(l), 22, "zero area"});
  }
  {
    auto l = base_lines();
    l.erase(l.begin() + 20);
    l[16] = "4";
    c.push_back({"untagged boundary edge", join(l), 21, "has no boundary tag"});
  }
  {
    auto l = base_lines();
    l[20] = "4 1 2 1 1 4 2";
    c.push_back({"line element not on a cell edge", join(l), 21, "not an edge of any cell"});
  }
  // MSH 4.1 cases from the small test file.
  const auto v41 = read_file(kSource / "tests/data/square_v41.msh");
  auto v41_lines = [&] {
    std::vector<std::string> l;
    std::istringstream in(v41);
    for (std::string s; std::getline(in, s);) l.push_back(s);
    return l;
  }();
  {
    auto l = v41_lines;
    l[24] = "2 1 0 6";  // block says 6 nodes, header says 7
    c.push_back({"v4 node block count", join(l), 25, "expected 1 value(s) (node tag)"});
  }
  {
    auto l = v41_lines;
    l.resize(30);
    c.push_back({"v4 truncated", join(l), 30, "unexpected end of file in $Nodes"});
  }
  {
    auto l = v41_lines;
    l[15] = "1 0 0 0 2 0 0 2 1 2 2 1 -2";
    c.push_back({"v4 curve in two groups", join(l), 16, "belongs to 2 physical groups"});
  }
  {
    // std::labs of the most negative long is undefined (it stayed negative: the curve's edges
    // lost their tag).
    auto l = v41_lines;
    l[15] = "1 0 0 0 2 0 0 1 -9223372036854775808 2 1 -2";
    c.push_back({"v4 curve physical tag out of range", join(l), 16,
                 "physical tag = -9223372036854775808 is out of range"});
  }
  return c;
}

}  // namespace

TEST(GmshIo, ReadsV41AndDropsUnusedNodes) {
  const Mesh2D m = mesh::read_gmsh(kSource / "tests/data/square_v41.msh");
  EXPECT_EQ(m.n_nodes(), 6);
  EXPECT_EQ(m.n_cells(), 3);
  ASSERT_EQ(m.tags, (std::vector<std::string>{"wall", "farfield"}));
  EXPECT_EQ(m.faces_end(0) - m.faces_begin(0), 2);
  EXPECT_EQ(m.faces_end(1) - m.faces_begin(1), 4);
  EXPECT_NEAR(m.total_area(), 2.0, 1e-15);
  EXPECT_TRUE(mesh::check_mesh(m).empty());
}

TEST(GmshIo, MalformedFilesGiveFileLineMessages) {
  for (const BadCase& c : bad_cases()) {
    const std::string e = read_error(c.text);
    const std::string prefix = "bad.msh:" + std::to_string(c.line) + ": ";
    EXPECT_EQ(e.rfind(prefix, 0), 0u) << c.name << ": " << e;
    EXPECT_NE(e.find(c.words), std::string::npos) << c.name << ": " << e;
  }
  EXPECT_EQ(read_error(join(base_lines())), "");
}

TEST(GmshIo, NegativeCurvePhysicalTagIsItsOrientation) {
  std::string text = read_file(kSource / "tests/data/square_v41.msh");
  const std::string curve = "1 0 0 0 2 0 0 1 1 2 1 -2";
  ASSERT_NE(text.find(curve), std::string::npos);
  text.replace(text.find(curve), curve.size(), "1 0 0 0 2 0 0 1 -1 2 1 -2");
  const Mesh2D m = mesh::read_gmsh_text(text, "negative.msh");
  ASSERT_EQ(m.tags, (std::vector<std::string>{"wall", "farfield"}));
  EXPECT_EQ(m.faces_end(0) - m.faces_begin(0), 2);
}

TEST(GmshIo, RoundTripGivesTheSameMesh) {
  mesh::RectangleSpec s;
  s.nx = 9;
  s.ny = 6;
  s.pattern = mesh::CellPattern::mixed;
  s.perturbation = 0.2;
  s.stretch_y = {mesh::StretchKind::geometric, 1.3};
  s.x0 = 1e5;  // digits must survive the text form
  s.x1 = 1e5 + 1.0 / 3.0;
  const Mesh2D a = mesh::rectangle(s);
  const Mesh2D b = mesh::read_gmsh_text(mesh::gmsh_text(a), "rt.msh");
  EXPECT_EQ(a.hash(), b.hash());
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.tags, b.tags);

  const fs::path tmp = fs::temp_directory_path() / "bleedfoil_test_gmsh_rt.msh";
  const Mesh2D fp = mesh::read_gmsh(kShared / "data/tmr/flatplate_35x25.msh");
  mesh::write_gmsh(fp, tmp);
  const Mesh2D fp2 = mesh::read_gmsh(tmp);
  fs::remove(tmp);
  EXPECT_EQ(fp.hash(), fp2.hash());
  EXPECT_THROW(mesh::write_gmsh(fp, "/nonexistent-dir/x.msh"), std::runtime_error);
}

TEST(GmshIo, AllReferenceMeshesImportAndPassChecks) {
  struct Ref {
    const char* file;
    int cells;
    std::vector<std::string> tags;
  };
  const std::vector<Ref> refs = {
      {"data/tmr/flatplate_35x25.msh", 816, {"farfield", "inflow", "outflow", "symmetry", "wall"}},
      {"data/tmr/flatplate_69x49.msh", 3264, {"farfield", "inflow", "outflow", "symmetry", "wall"}},
      {"data/tmr/flatplate_137x97.msh",
       13056,
       {"farfield", "inflow", "outflow", "symmetry", "wall"}},
      {"data/tmr/naca0012_113x33.msh", 3584, {"farfield", "wall"}},
      {"data/tmr/naca0012_225x65.msh", 14336, {"farfield", "wall"}},
      {"data/tmr/naca4412_113x33.msh", 3584, {"farfield", "wall"}},
      {"data/tmr/naca4412_225x65.msh", 14336, {"farfield", "wall"}},
      {"data/peer/naca4412_small_2d.msh", 20756, {"airfoil", "farfield"}},
  };
  int seen_tmr = 0;
  for (const auto& e : fs::directory_iterator(kShared / "data/tmr")) {
    if (e.path().extension() == ".msh") ++seen_tmr;
  }
  EXPECT_EQ(seen_tmr, 7) << "a TMR mesh was added: list it here";
  for (const Ref& r : refs) {
    const Mesh2D m = mesh::read_gmsh(kShared / r.file);
    EXPECT_EQ(m.n_cells(), r.cells) << r.file;
    EXPECT_EQ(m.tags, r.tags) << r.file;
    const auto v = mesh::check_mesh(m);
    EXPECT_TRUE(v.empty()) << r.file << ": " << (v.empty() ? "" : v.front());
  }
}
