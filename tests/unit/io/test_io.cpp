// Tests of solver/io: HDF5 helpers, atomic writes, mesh and field-series XDMF output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "mesh/mesh2d.hpp"
#include "mesh/structured.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/io/hdf5.hpp"
#include "solver/io/xdmf.hpp"
#include "tests/unit/io/failing_writes.hpp"
#include "tests/unit/io/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

/// Fresh directory per test under the system temp dir, removed at the end of the test.
/// The io tests' scratch directory (tests/unit/io/temp_dir.hpp) with this file's prefix.
struct TempDir : io_test::TempDir {
  explicit TempDir(const std::string& name) : io_test::TempDir("io", name) {}
};

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool has_tmp_file(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
  return false;
}

template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no exception>";
}

// --- a minimal XML reader (elements, attributes, text) for checking the XDMF output -------

struct XmlNode {
  std::string name;
  std::map<std::string, std::string> attr;
  std::string text;
  std::vector<std::unique_ptr<XmlNode>> children;
  std::vector<const XmlNode*> all(const std::string& n) const {
    std::vector<const XmlNode*> out;
    for (const auto& c : children)
      if (c->name == n) out.push_back(c.get());
    return out;
  }
  const XmlNode& one(const std::string& n) const {
    auto v = all(n);
    if (v.size() != 1) throw std::runtime_error("expected one <" + n + "> in <" + name + ">");
    return *v[0];
  }
};

/// Parses a well-formed document (throws on any mismatch); returns the root element.
std::unique_ptr<XmlNode> parse_xml(const std::string& s) {
  std::size_t i = 0;
  auto skip_ws = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  auto name = [&] {
    const std::size_t b = i;
    while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_' ||
                            s[i] == ':' || s[i] == '-' || s[i] == '.'))
      ++i;
    if (i == b) throw std::runtime_error("name expected at " + std::to_string(b));
    return s.substr(b, i - b);
  };
  std::unique_ptr<XmlNode> root;
  std::vector<XmlNode*> stack;
  while (true) {
    skip_ws();
    if (i >= s.size()) break;
    if (s[i] != '<') {
      const std::size_t e = s.find('<', i);
      if (stack.empty()) throw std::runtime_error("text outside the root");
      stack.back()->text += s.substr(i, e - i);
      i = e;
      continue;
    }
    if (s.compare(i, 2, "<?") == 0 || s.compare(i, 2, "<!") == 0) {
      const std::size_t e = s.find('>', i);
      if (e == std::string::npos) throw std::runtime_error("unterminated declaration");
      i = e + 1;
      continue;
    }
    if (s.compare(i, 2, "</") == 0) {
      i += 2;
      const std::string n = name();
      skip_ws();
      if (stack.empty() || stack.back()->name != n || s[i] != '>')
        throw std::runtime_error("mismatched </" + n + ">");
      ++i;
      stack.pop_back();
      continue;
    }
    ++i;
    auto node = std::make_unique<XmlNode>();
    node->name = name();
    while (true) {
      skip_ws();
      if (s[i] == '/' || s[i] == '>') break;
      const std::string a = name();
      skip_ws();
      if (s[i] != '=') throw std::runtime_error("= expected after " + a);
      ++i;
      skip_ws();
      if (s[i] != '"') throw std::runtime_error("quote expected for " + a);
      const std::size_t e = s.find('"', i + 1);
      if (e == std::string::npos) throw std::runtime_error("unterminated attribute " + a);
      if (!node->attr.emplace(a, s.substr(i + 1, e - i - 1)).second)
        throw std::runtime_error("duplicate attribute " + a);
      i = e + 1;
    }
    const bool empty = s[i] == '/';
    i += empty ? 2 : 1;
    XmlNode* raw = node.get();
    if (stack.empty()) {
      if (root) throw std::runtime_error("two root elements");
      root = std::move(node);
    } else {
      stack.back()->children.push_back(std::move(node));
    }
    if (!empty) stack.push_back(raw);
  }
  if (!root || !stack.empty()) throw std::runtime_error("unbalanced document");
  return root;
}

/// Checks that a DataItem's "file:/path" reference exists with the declared dimensions.
void check_data_item(const XmlNode& item, const fs::path& dir) {
  ASSERT_EQ(item.name, "DataItem");
  EXPECT_EQ(item.attr.at("Format"), "HDF");
  std::string ref = item.text;
  ref.erase(0, ref.find_first_not_of(" \n"));
  ref.erase(ref.find_last_not_of(" \n") + 1);
  const auto colon = ref.find(':');
  ASSERT_NE(colon, std::string::npos) << ref;
  const std::string file = ref.substr(0, colon), path = ref.substr(colon + 1);
  EXPECT_EQ(fs::path(file).is_relative(), true) << ref;
  io::File h5(dir / file, io::File::Mode::read);
  ASSERT_TRUE(h5.exists(path)) << ref;
  std::vector<long> dims;
  std::stringstream ss(item.attr.at("Dimensions"));
  for (long d; ss >> d;) dims.push_back(d);
  const std::string type = item.attr.at("NumberType");
  const std::string prec = item.attr.at("Precision");
  // Reading with the exact expected shape validates both the type and the extents.
  if (type == "Float" && prec == "8")
    EXPECT_NO_THROW(h5.read<double>(path, dims, false)) << ref;
  else if (type == "Int" && prec == "8")
    EXPECT_NO_THROW(h5.read<std::int64_t>(path, dims)) << ref;
  else if (type == "UChar" && prec == "1")
    EXPECT_NO_THROW(h5.read<std::uint8_t>(path, dims)) << ref;
  else
    ADD_FAILURE() << "unexpected NumberType " << type << " Precision " << prec;
}

/// 4 x 3 nodes: bottom row 3 quads, top row 3 squares split into 6 triangles.
mesh::Mesh2D small_mixed_mesh() {
  mesh::MeshInput in;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) in.nodes.emplace_back(1.0 * i, 0.5 * j);
  auto id = [](int i, int j) { return j * 4 + i; };
  for (int i = 0; i < 3; ++i) in.add_cell({id(i, 0), id(i + 1, 0), id(i + 1, 1), id(i, 1)});
  for (int i = 0; i < 3; ++i) {
    in.add_cell({id(i, 1), id(i + 1, 1), id(i + 1, 2)});
    in.add_cell({id(i, 1), id(i + 1, 2), id(i, 2)});
  }
  const int wall = in.tag_index("wall"), far = in.tag_index("farfield");
  for (int i = 0; i < 3; ++i) {
    in.add_boundary_edge(id(i, 0), id(i + 1, 0), wall);
    in.add_boundary_edge(id(i, 2), id(i + 1, 2), far);
  }
  for (int j = 0; j < 2; ++j) {
    in.add_boundary_edge(id(0, j), id(0, j + 1), far);
    in.add_boundary_edge(id(3, j), id(3, j + 1), far);
  }
  auto m = mesh::Mesh2D::build(in);
  m.compute_wall_distance({"wall"});
  return m;
}

// --- HDF5 ------------------------------------------------------------------------------------

TEST(Hdf5, WriteReadRoundTripAllTypes) {
  const TempDir td("roundtrip");
  const fs::path& d = td.path;
  const fs::path f = d / "a.h5";
  const std::vector<double> dv{1.5, -2.25, 3e300, 4.0, 5.0, 6.0};
  const std::vector<std::int64_t> lv{-(std::int64_t{1} << 40), 0, 7};
  const std::vector<std::int32_t> iv{1, -2, 3, -4};
  const std::vector<std::uint8_t> uv{0, 255, 3};
  io::write_hdf5_atomic(f, [&](io::File& h5) {
    h5.write("/g/d2", dv, {3, 2});
    h5.write("/l", lv);
    h5.write("/g/h/i", iv, {2, 2});
    h5.write("/u", uv);
    h5.write("/empty", std::vector<double>{});
    h5.write_attribute("/", "note", "hello world");
    h5.write_attribute("/g", "empty", "");
    h5.write_attribute("/", "note", "replaced");
  });
  EXPECT_FALSE(has_tmp_file(d));
  io::File h5(f, io::File::Mode::read);
  const auto d2 = h5.read<double>("/g/d2", {3, 2});
  EXPECT_EQ(d2.data, dv);
  EXPECT_EQ(d2.shape, (std::vector<std::size_t>{3, 2}));
  EXPECT_EQ(d2.rows(), 3u);
  EXPECT_EQ(d2.cols(), 2u);
  EXPECT_EQ(h5.read<std::int64_t>("/l", {io::any_extent}).data, lv);
  EXPECT_EQ(h5.read<std::int32_t>("/g/h/i", {io::any_extent, 2}).data, iv);
  EXPECT_EQ(h5.read<std::uint8_t>("/u", {3}).data, uv);
  EXPECT_TRUE(h5.read<double>("/empty", {0}).data.empty());
  // Narrower integers widen safely.
  EXPECT_EQ(h5.read<std::int64_t>("/g/h/i", {2, 2}).data,
            (std::vector<std::int64_t>{1, -2, 3, -4}));
  EXPECT_EQ(h5.read_attribute("/", "note"), "replaced");
  EXPECT_EQ(h5.read_attribute("/g", "empty"), "");
  EXPECT_TRUE(h5.exists("/g/h"));
  EXPECT_FALSE(h5.exists("/g/x/y"));
}

TEST(Hdf5, ErrorsNameTheFileAndDataset) {
  const TempDir td("errors");
  const fs::path& d = td.path;
  const fs::path f = d / "b.h5";
  io::write_hdf5_atomic(f, [&](io::File& h5) {
    h5.write("/x", std::vector<double>{1, std::nan(""), 3, 4}, {2, 2});
    h5.write("/n", std::vector<std::int64_t>{1, 2});
    h5.write("/u", std::vector<std::uint8_t>{1});
    // Errors while building the in-memory file name the target.
    EXPECT_EQ(error_of([&] { h5.write("/x", std::vector<double>{1}); }),
              f.string() + ": dataset /x: already exists");
    EXPECT_NE(error_of([&] {
                h5.write("/y", std::vector<double>{1, 2, 3}, {2, 2});
              }).find("needs 4"),
              std::string::npos);
  });
  const std::string fn = f.string();
  io::File h5(f, io::File::Mode::read);
  EXPECT_EQ(error_of([&] { h5.read<double>("/missing/z", {io::any_extent}); }),
            fn + ": dataset /missing/z: missing");
  EXPECT_EQ(error_of([&] { h5.read<double>("/x", {io::any_extent}); }),
            fn + ": dataset /x: rank 2 [2, 2], expected rank 1 [any]");
  EXPECT_EQ(error_of([&] {
              h5.read<double>("/x", {2, 3});
            }),
            fn + ": dataset /x: shape [2, 2], expected [2, 3]");
  EXPECT_EQ(error_of([&] {
              h5.read<double>("/x", {2, 2});
            }),
            fn + ": dataset /x: non-finite value nan at [0, 1]");
  EXPECT_EQ(h5.read<double>("/x", {2, 2}, false).data.size(), 4u);
  EXPECT_NE(error_of([&] {
              h5.read<double>("/n", {2});
            }).find(fn + ": dataset /n: element type is integer (8 bytes), expected float64"),
            std::string::npos);
  EXPECT_NE(error_of([&] { h5.read<std::int32_t>("/n", {2}); }).find("does not fit int32"),
            std::string::npos);
  EXPECT_NE(error_of([&] { h5.read<std::uint8_t>("/n", {2}); }).find("does not fit uint8"),
            std::string::npos);
  EXPECT_NE(error_of([&] { h5.read<double>("/", {1}); }).find("is not a dataset"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { h5.read_attribute("/", "nothing"); }),
            fn + ": attribute /@nothing: missing");
  // Files that do not exist or are not HDF5.
  EXPECT_EQ(error_of([&] { io::File(d / "nope.h5", io::File::Mode::read); }),
            (d / "nope.h5").string() + ": file does not exist or is not a regular file");
  std::ofstream(d / "text.h5") << "not hdf5\n";
  EXPECT_EQ(error_of([&] { io::File(d / "text.h5", io::File::Mode::read); }),
            (d / "text.h5").string() + ": not an HDF5 file");
}

TEST(Hdf5, FilesAreBuiltInMemoryAndWrittenWhole) {
  const TempDir td("in_memory");
  const fs::path& d = td.path;
  const fs::path f = d / "m.h5";
  io::FileImage image;
  {
    io::File h5 = io::File::in_memory(f.string());
    EXPECT_EQ(h5.name(), f.string());
    h5.write("/a/b", std::vector<double>{1.0, 2.0, 3.0});
    h5.write_attribute("/a", "kind", "test");
    image = h5.image();
    // libhdf5 created nothing on disk: not the file, nor anything under another name.
    EXPECT_TRUE(fs::is_empty(d));
  }
  EXPECT_TRUE(fs::is_empty(d));
  ASSERT_GT(image.size, 8u);
  ASSERT_EQ(image.bytes().size(), image.size);
  const unsigned char signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  EXPECT_EQ(std::memcmp(image.data.get(), signature, 8), 0);
  // The image is a complete file: the bytes written by write_hdf5_atomic are exactly it.
  io::write_hdf5_atomic(f, [](io::File& h5) {
    h5.write("/a/b", std::vector<double>{1.0, 2.0, 3.0});
    h5.write_attribute("/a", "kind", "test");
  });
  EXPECT_EQ(fs::file_size(f), image.size);
  io::File back(f, io::File::Mode::read);
  EXPECT_EQ(back.read<double>("/a/b", {3}).data, (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(back.read_attribute("/a", "kind"), "test");
  // Two in-memory files of the same name may be open at once.
  io::File one = io::File::in_memory(f.string());
  io::File two = io::File::in_memory(f.string());
  one.write("/x", std::vector<std::int32_t>{1});
  two.write("/x", std::vector<std::int32_t>{2});
  EXPECT_GT(two.image().size, 0u);
}

TEST(Hdf5, FailedBuildLeavesThePreviousFileAndNoTemporary) {
  const TempDir td("build_fails");
  const fs::path& d = td.path;
  const fs::path f = d / "keep.h5";
  io::write_hdf5_atomic(f, [](io::File& h5) { h5.write("/v", std::vector<double>{7.0}); });
  const std::string err = error_of([&] {
    io::write_hdf5_atomic(f, [](io::File& h5) {
      h5.write("/v", std::vector<double>{8.0});
      h5.write("/v", std::vector<double>{9.0});
    });
  });
  EXPECT_EQ(err, f.string() + ": dataset /v: already exists");
  const std::string verify_err = error_of([&] {
    io::write_hdf5_atomic(
        f, [](io::File& h5) { h5.write("/v", std::vector<double>{8.0}); },
        [](const fs::path& tmp) {
          // The temporary is complete when verify runs.
          io::File t(tmp, io::File::Mode::read);
          EXPECT_EQ(t.read<double>("/v", {1}).data[0], 8.0);
          throw std::runtime_error("rejected by verify");
        });
  });
  EXPECT_EQ(verify_err, "rejected by verify");
  EXPECT_FALSE(has_tmp_file(d));
  io::File h5(f, io::File::Mode::read);
  EXPECT_EQ(h5.read<double>("/v", {1}).data, std::vector<double>{7.0});
}

// --- atomic writes -----------------------------------------------------------------------------

TEST(AtomicFile, ReplacesContentAndLeavesNoTemporary) {
  const TempDir td("atomic");
  const fs::path& d = td.path;
  const fs::path f = d / "index.xmf";
  io::write_text_atomic(f, "first");
  EXPECT_EQ(read_text(f), "first");
  io::write_text_atomic(f, "second, longer content\n");
  EXPECT_EQ(read_text(f), "second, longer content\n");
  EXPECT_FALSE(has_tmp_file(d));
  EXPECT_EQ(io::temporary_path(f).string(), f.string() + ".tmp-" + std::to_string(::getpid()));
  // A failing writer leaves the old file and no temporary.
  EXPECT_THROW(io::write_atomic(f,
                                [](const fs::path& tmp) {
                                  std::ofstream(tmp) << "partial";
                                  throw std::runtime_error("disk full");
                                }),
               std::runtime_error);
  EXPECT_EQ(read_text(f), "second, longer content\n");
  EXPECT_FALSE(has_tmp_file(d));
  // A write that fails part-way (the disk fills up) names the file, the byte counts and the
  // reason, and leaves the old file and no temporary.
  {
    const std::string big(256 * 1024, 'x');
    std::string err;
    {
      io_test::FileSizeLimit full(64 * 1024);
      ASSERT_TRUE(full.ok());
      err = error_of([&] { io::write_text_atomic(f, big); });
    }
    EXPECT_EQ(err, io::temporary_path(f).string() +
                       ": write failed after 65536 of 262144 bytes: " + std::strerror(EFBIG))
        << err;
    EXPECT_EQ(read_text(f), "second, longer content\n");
    EXPECT_FALSE(has_tmp_file(d));
  }
  // Unwritable location: error names the file.
  EXPECT_NE(error_of([&] {
              io::write_text_atomic(d / "no_dir" / "x.txt", "x");
            }).find((d / "no_dir" / "x.txt.tmp-").string()),
            std::string::npos);
}

// --- mesh output -------------------------------------------------------------------------------

TEST(WriteMesh, XdmfStructureAndHdf5DatasetsAgree) {
  const auto m = small_mixed_mesh();
  const TempDir td("mesh");
  const fs::path& d = td.path;
  std::vector<double> q(m.n_cells());
  for (int c = 0; c < m.n_cells(); ++c) q[c] = 0.1 * c;
  io::write_mesh(d, m, {{"Quality", 1, q}});
  EXPECT_FALSE(has_tmp_file(d));
  const auto root = parse_xml(read_text(d / "mesh.xmf"));
  EXPECT_EQ(root->name, "Xdmf");
  EXPECT_EQ(root->attr.at("Version"), "3.0");
  const auto& grid = root->one("Domain").one("Grid");
  EXPECT_EQ(grid.attr.at("GridType"), "Uniform");
  const auto& topo = grid.one("Topology");
  EXPECT_EQ(topo.attr.at("TopologyType"), "Mixed");
  EXPECT_EQ(topo.attr.at("NumberOfElements"), "9");
  // 3 quads (1 + 4) + 6 triangles (1 + 3).
  EXPECT_EQ(topo.one("DataItem").attr.at("Dimensions"), "39");
  check_data_item(topo.one("DataItem"), d);
  const auto& geo = grid.one("Geometry");
  EXPECT_EQ(geo.attr.at("GeometryType"), "XY");
  EXPECT_EQ(geo.one("DataItem").attr.at("Dimensions"), "12 2");
  check_data_item(geo.one("DataItem"), d);
  std::vector<std::string> names;
  for (const auto* a : grid.all("Attribute")) {
    names.push_back(a->attr.at("Name"));
    EXPECT_EQ(a->attr.at("Center"), "Cell");
    EXPECT_EQ(a->attr.at("AttributeType"), "Scalar");
    check_data_item(a->one("DataItem"), d);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"Cell_Type", "Volume", "Wall_Distance", "Quality"}));
  io::File h5(d / "mesh.h5", io::File::Mode::read);
  const auto mixed = h5.read<std::int64_t>("/topology/mixed", {39});
  EXPECT_EQ(std::vector<std::int64_t>(mixed.data.begin(), mixed.data.begin() + 5),
            (std::vector<std::int64_t>{5, m.cell_nodes[0], m.cell_nodes[1], m.cell_nodes[2],
                                       m.cell_nodes[3]}));
  EXPECT_EQ(mixed.data[15], 4);  // first triangle
  EXPECT_EQ(h5.read<double>("/cells/Volume", {9}).data, m.cell_area);
  EXPECT_EQ(h5.read<double>("/cells/Quality", {9}).data, q);
  EXPECT_EQ(h5.read<std::uint8_t>("/cells/Cell_Type", {9}).data[0], 4);
  EXPECT_EQ(h5.read<std::uint8_t>("/cells/Cell_Type", {9}).data[8], 3);
}

TEST(WriteMesh, ReadBackGivesTheSameMesh) {
  const auto m = small_mixed_mesh();
  const TempDir td("mesh_read");
  const fs::path& d = td.path;
  io::write_mesh(d, m);
  const auto in = io::read_mesh_h5(d / "mesh.h5");
  EXPECT_EQ(in.cell_offsets, m.cell_offsets);
  EXPECT_EQ(in.cell_nodes, m.cell_nodes);
  EXPECT_EQ(in.tags, m.tags);
  ASSERT_EQ(in.nodes.size(), m.nodes.size());
  for (std::size_t i = 0; i < in.nodes.size(); ++i) EXPECT_EQ(in.nodes[i], m.nodes[i]);
  const auto m2 = mesh::Mesh2D::build(in);
  EXPECT_EQ(m2.n_faces(), m.n_faces());
  EXPECT_EQ(m2.tag_face_begin, m.tag_face_begin);
  EXPECT_EQ(m2.hash(), m.hash());
}

TEST(WriteMesh, RejectsBadFieldsAndCorruptFiles) {
  const auto m = small_mixed_mesh();
  const TempDir td("mesh_bad");
  const fs::path& d = td.path;
  EXPECT_NE(error_of([&] {
              io::write_mesh(d, m, {{"Q", 1, {1.0, 2.0}}});
            }).find("field 'Q' has 2 values, expected 9 x 1"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              io::write_mesh(d, m, {{"Volume", 1, std::vector<double>(9)}});
            }).find("given twice or reserved"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              io::write_mesh(d, m, {{"a<b", 1, std::vector<double>(9)}});
            }).find("character '<' not allowed"),
            std::string::npos);
  // A Mixed array with an unknown cell code.
  const fs::path bad = d / "bad.h5";
  io::write_hdf5_atomic(bad, [](io::File& h5) {
    h5.write("/geometry/xy", std::vector<double>{0, 0, 1, 0, 0, 1}, {3, 2});
    h5.write("/topology/mixed", std::vector<std::int64_t>{4, 0, 1, 2, 7, 0, 1, 2});
  });
  EXPECT_EQ(error_of([&] { io::read_mesh_h5(bad); }),
            bad.string() +
                ": dataset /topology/mixed: unknown cell code 7 at offset 4 (allowed 4 = "
                "triangle, 5 = quadrilateral)");
  const fs::path bad2 = d / "bad2.h5";
  io::write_hdf5_atomic(bad2, [](io::File& h5) {
    h5.write("/geometry/xy", std::vector<double>{0, 0, 1, 0, 0, 1}, {3, 2});
    h5.write("/topology/mixed", std::vector<std::int64_t>{4, 0, 1, 3});
  });
  EXPECT_NE(error_of([&] {
              io::read_mesh_h5(bad2);
            }).find("/topology/mixed: node index 3 at offset 3 outside [0, 3)"),
            std::string::npos);
}

/// A 100 x 100 quad mesh: its mesh.h5 (~0.7 MB) and field files (~0.25 MB) exceed
/// full_disk_bytes; the bottom side is the wall.
mesh::Mesh2D large_mesh() {
  mesh::RectangleSpec s;
  s.nx = 100;
  s.ny = 100;
  s.tags = {"farfield", "farfield", "wall", "farfield"};
  return mesh::rectangle(s);
}
constexpr rlim_t full_disk_bytes = 64 * 1024;

TEST(WriteMesh, FailedWriteKeepsThePreviousFilesAndExitsCleanly) {
  // The disk fills up while mesh.h5 is written: the error names the file, the previous mesh.h5
  // and mesh.xmf stay, no temporary is left, and the process exits without a crash (checked in a
  // child process that leaves through exit(3), i.e. through libhdf5's shutdown).
  const TempDir td("mesh_full");
  io_test::expect_clean_exit(td.path, [&] {
    const fs::path& d = td.path;
    const auto small = small_mixed_mesh();
    io::write_mesh(d, small);
    const std::string old_xmf = read_text(d / "mesh.xmf");
    const auto big = large_mesh();
    std::string err;
    {
      io_test::FileSizeLimit full(full_disk_bytes);
      ASSERT_TRUE(full.ok());
      err = error_of([&] { io::write_mesh(d, big); });
    }
    EXPECT_NE(err.find((d / "mesh.h5").string()), std::string::npos) << err;
    EXPECT_NE(err.find("File too large"), std::string::npos) << err;  // strerror(EFBIG)
    EXPECT_FALSE(has_tmp_file(d));
    EXPECT_EQ(mesh::Mesh2D::build(io::read_mesh_h5(d / "mesh.h5")).hash(), small.hash());
    EXPECT_EQ(read_text(d / "mesh.xmf"), old_xmf);
    // Once there is room again the same call succeeds.
    io::write_mesh(d, big);
    EXPECT_EQ(mesh::Mesh2D::build(io::read_mesh_h5(d / "mesh.h5")).hash(), big.hash());
    EXPECT_FALSE(has_tmp_file(d));
  });
}

TEST(FieldSeriesWriter, FailedOutputKeepsTheSeriesValidAndExitsCleanly) {
  const TempDir td("series_full");
  io_test::expect_clean_exit(td.path, [&] {
    const fs::path& d = td.path;
    const auto m = large_mesh();
    const auto nc = static_cast<std::size_t>(m.n_cells());
    io::FieldSeriesWriter w(d, m, {"wall"});
    const std::vector<double> rho(nc, 1.25);
    w.write(m, 0, 0.0, {{"Density", 1, rho}}, {});
    const std::string old_index = read_text(w.index_path());
    const std::string old_surface_index = read_text(w.surface_index_path());
    std::string err, topo_err;
    {
      io_test::FileSizeLimit full(full_disk_bytes);
      ASSERT_TRUE(full.ok());
      err = error_of([&] { w.write(m, 1, 0.1, {{"Density", 1, rho}}, {}); });
      // The topology file of a new series fails the same way.
      topo_err = error_of([&] { io::FieldSeriesWriter(d, m, {"wall"}, "other"); });
    }
    EXPECT_NE(err.find((d / "flow_000001.h5").string()), std::string::npos) << err;
    EXPECT_NE(topo_err.find((d / "other_topology.h5").string()), std::string::npos) << topo_err;
    EXPECT_FALSE(has_tmp_file(d));
    EXPECT_FALSE(fs::exists(d / "flow_000001.h5"));
    EXPECT_FALSE(fs::exists(d / "other_topology.h5"));
    EXPECT_EQ(w.entries().size(), 1u);
    EXPECT_EQ(read_text(w.index_path()), old_index);
    EXPECT_EQ(read_text(w.surface_index_path()), old_surface_index);
    // Once there is room again the series continues with the same output.
    w.write(m, 1, 0.1, {{"Density", 1, rho}}, {});
    EXPECT_EQ(w.entries().size(), 2u);
    io::File f(d / "flow_000001.h5", io::File::Mode::read);
    EXPECT_EQ(f.read<double>("/cells/Density", {static_cast<long>(nc)}).data, rho);
    EXPECT_FALSE(has_tmp_file(d));
  });
}

// --- time series -------------------------------------------------------------------------------

TEST(FieldSeriesWriter, TemporalCollectionWithMovingMeshAndSurfaces) {
  auto m = small_mixed_mesh();
  const TempDir td("series");
  const fs::path& d = td.path;
  io::FieldSeriesWriter w(d, m, {"wall"}, "flow");
  ASSERT_EQ(w.surface_faces().size(), 3u);
  const int nc = m.n_cells();
  for (int k = 0; k < 3; ++k) {
    for (auto& x : m.nodes) x.y() += 0.01;  // plunge
    std::vector<double> rho(nc, 1.0 + k), mom(2 * nc, 0.5 * k), cp(3, -0.1 * k);
    w.write(m, 10 * k, 0.25 * k, {{"Density", 1, rho}, {"Momentum", 2, mom}},
            {{"Pressure_Coefficient", 1, cp}});
    // The index is valid after every output.
    const auto root = parse_xml(read_text(w.index_path()));
    EXPECT_EQ(root->one("Domain").one("Grid").all("Grid").size(), static_cast<std::size_t>(k + 1));
  }
  EXPECT_FALSE(has_tmp_file(d));
  const auto root = parse_xml(read_text(w.index_path()));
  const auto& coll = root->one("Domain").one("Grid");
  EXPECT_EQ(coll.attr.at("GridType"), "Collection");
  EXPECT_EQ(coll.attr.at("CollectionType"), "Temporal");
  const auto grids = coll.all("Grid");
  ASSERT_EQ(grids.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const auto& g = *grids[k];
    EXPECT_EQ(std::stod(g.one("Time").attr.at("Value")), 0.25 * k);
    EXPECT_EQ(g.one("Topology").attr.at("TopologyType"), "Mixed");
    check_data_item(g.one("Topology").one("DataItem"), d);
    check_data_item(g.one("Geometry").one("DataItem"), d);
    const auto attrs = g.all("Attribute");
    ASSERT_EQ(attrs.size(), 2u);
    EXPECT_EQ(attrs[0]->attr.at("Name"), "Density");
    EXPECT_EQ(attrs[1]->attr.at("Name"), "Momentum");
    EXPECT_EQ(attrs[1]->attr.at("AttributeType"), "Vector");
    EXPECT_EQ(attrs[1]->one("DataItem").attr.at("Dimensions"), "9 3");
    for (const auto* a : attrs) check_data_item(a->one("DataItem"), d);
  }
  // Coordinates are written per output: the last one has the moved nodes.
  io::File last(d / "flow_000020.h5", io::File::Mode::read);
  EXPECT_NEAR(last.read<double>("/geometry/xy", {12, 2}).data[1], 0.03, 1e-15);
  const auto mom = last.read<double>("/cells/Momentum", {9, 3}).data;
  EXPECT_EQ(mom[0], 1.0);
  EXPECT_EQ(mom[2], 0.0);  // padded z component
  EXPECT_EQ(last.read_attribute("/", "time"), "0.5");
  // Surface collection.
  const auto sroot = parse_xml(read_text(w.surface_index_path()));
  const auto sgrids = sroot->one("Domain").one("Grid").all("Grid");
  ASSERT_EQ(sgrids.size(), 3u);
  const auto& st = sgrids[2]->one("Topology");
  EXPECT_EQ(st.attr.at("TopologyType"), "Polyline");
  EXPECT_EQ(st.attr.at("NodesPerElement"), "2");
  EXPECT_EQ(st.attr.at("NumberOfElements"), "3");
  check_data_item(st.one("DataItem"), d);
  check_data_item(sgrids[2]->one("Attribute").one("DataItem"), d);
  // Surface CSV.
  std::ifstream csv(d / "flow_surface_000020.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "x,y,tag,face,Pressure_Coefficient");
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_NE(line.find(",wall,"), std::string::npos) << line;
    EXPECT_NE(line.find(",0.029999999999999999,"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 3);
}

TEST(FieldSeriesWriter, RejectsBadInput) {
  auto m = small_mixed_mesh();
  const TempDir td("series_bad");
  const fs::path& d = td.path;
  EXPECT_NE(
      error_of([&] {
        io::FieldSeriesWriter(d, m, {"airfoil"});
      }).find("wall tag 'airfoil' is not a boundary tag of the mesh; allowed: wall, farfield"),
      std::string::npos);
  io::FieldSeriesWriter w(d, m, {"wall"});
  w.write(m, 1, 0.1, {}, {});
  EXPECT_NE(error_of([&] { w.write(m, 2, 0.1, {}, {}); }).find("does not follow step 1"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              w.write(m, 2, 0.2, {{"Density", 1, {1.0}}}, {});
            }).find("cell field 'Density' has 1 values, expected 9 x 1"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              w.write(m, 2, 0.2, {}, {{"Y_Plus", 4, std::vector<double>(12)}});
            }).find("components = 4 (allowed 1, 2, 3)"),
            std::string::npos);
  EXPECT_EQ(w.entries().size(), 1u);
}

}  // namespace
