/// Gmsh MSH 2.2 / 4.1 ASCII reader and MSH 2.2 writer.
///
/// Reference: Gmsh reference manual, section "MSH file format" (version 4.1) and its "Legacy
/// formats" appendix (version 2.2), https://gmsh.info/doc/texinfo/gmsh.html. The reader is
/// line-oriented (Gmsh writes one record per line) so that every error names its line.
#include "mesh/gmsh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

namespace mesh {

namespace {

/// Line cursor over the file text that knows its 1-based line number.
class Lines {
 public:
  Lines(std::string_view text, std::string name) : m_text(text), m_name(std::move(name)) {}

  /// Next line with tokens split on blanks; false at end of file. Blank lines are skipped.
  bool next() {
    while (m_pos < m_text.size()) {
      const std::size_t end = std::min(m_text.find('\n', m_pos), m_text.size());
      m_current = m_text.substr(m_pos, end - m_pos);
      m_pos = end + 1;
      ++m_line;
      if (!m_current.empty() && m_current.back() == '\r') m_current.remove_suffix(1);
      split();
      if (!m_tokens.empty()) return true;
    }
    m_current = {};
    m_tokens.clear();
    return false;
  }
  /// Next line, or an "unexpected end of file" error mentioning `context`.
  void need(const std::string& context) {
    if (!next()) fail("unexpected end of file " + context);
  }

  const std::vector<std::string_view>& tokens() const { return m_tokens; }
  std::string_view line_text() const { return m_current; }
  int line() const { return m_line; }
  /// Rough upper bound of the lines still to come (for sanity checks of counts).
  std::size_t remaining_bytes() const { return m_text.size() - std::min(m_pos, m_text.size()); }

  [[noreturn]] void fail(const std::string& what) const { fail_at(m_line, what); }
  [[noreturn]] void fail_at(int line, const std::string& what) const {
    throw std::runtime_error(m_name + ":" + std::to_string(line) + ": " + what);
  }

  /// Exactly `n` tokens on this line.
  void expect_tokens(std::size_t n, const std::string& what) const {
    if (m_tokens.size() != n) {
      fail("expected " + std::to_string(n) + " value(s) (" + what + "), got " +
           std::to_string(m_tokens.size()) + ": '" + std::string(m_current) + "'");
    }
  }
  /// At least `n` tokens on this line.
  void expect_min_tokens(std::size_t n, const std::string& what) const {
    if (m_tokens.size() < n) {
      fail("expected at least " + std::to_string(n) + " values (" + what + "), got " +
           std::to_string(m_tokens.size()) + ": '" + std::string(m_current) + "'");
    }
  }

  long integer(std::size_t i, const std::string& what) const {
    const std::string_view s = m_tokens.at(i);
    long v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
      fail(what + ": '" + std::string(s) + "' is not an integer");
    }
    return v;
  }
  /// Integer in [lo, hi].
  long integer(std::size_t i, const std::string& what, long lo, long hi) const {
    const long v = integer(i, what);
    if (v < lo || v > hi) {
      fail(what + " = " + std::to_string(v) + " is out of range; allowed: " + std::to_string(lo) +
           ".." + std::to_string(hi));
    }
    return v;
  }
  double real(std::size_t i, const std::string& what) const {
    const std::string_view s = m_tokens.at(i);
    double v = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
      fail(what + ": '" + std::string(s) + "' is not a number");
    }
    if (!std::isfinite(v)) fail(what + " is not finite ('" + std::string(s) + "')");
    return v;
  }
  /// A count that must be plausible for the rest of the file (each record needs >= 2 bytes).
  long count(std::size_t i, const std::string& what) const {
    const long n = integer(i, what);
    if (n < 0) fail(what + " = " + std::to_string(n) + " must not be negative");
    if (static_cast<std::size_t>(n) > remaining_bytes() / 2 + 1) {
      fail(what + " = " + std::to_string(n) + " is larger than the rest of the file can hold");
    }
    return n;
  }
  /// The current line must be exactly `tag` (e.g. "$EndNodes").
  void expect_line(std::string_view tag) const {
    if (m_tokens.size() != 1 || m_tokens[0] != tag) {
      fail("expected " + std::string(tag) + ", got '" + std::string(m_current) + "'");
    }
  }

 private:
  void split() {
    m_tokens.clear();
    std::size_t i = 0;
    while (i < m_current.size()) {
      while (i < m_current.size() && (m_current[i] == ' ' || m_current[i] == '\t')) ++i;
      const std::size_t b = i;
      while (i < m_current.size() && m_current[i] != ' ' && m_current[i] != '\t') ++i;
      if (i > b) m_tokens.push_back(m_current.substr(b, i - b));
    }
  }

  std::string_view m_text;
  std::string m_name;
  std::size_t m_pos = 0;
  int m_line = 0;
  std::string_view m_current;
  std::vector<std::string_view> m_tokens;
};

/// Element types: nodes per element and a name; 0 nodes = unknown.
struct ElementKind {
  int nodes = 0;
  int dim = -1;
  const char* name = "unknown";
};

ElementKind element_kind(long type) {
  switch (type) {
    case 1:
      return {2, 1, "2-node line"};
    case 2:
      return {3, 2, "3-node triangle"};
    case 3:
      return {4, 2, "4-node quadrangle"};
    case 4:
      return {4, 3, "4-node tetrahedron"};
    case 5:
      return {8, 3, "8-node hexahedron"};
    case 6:
      return {6, 3, "6-node prism"};
    case 7:
      return {5, 3, "5-node pyramid"};
    case 8:
      return {3, 1, "3-node second-order line"};
    case 9:
      return {6, 2, "6-node second-order triangle"};
    case 10:
      return {9, 2, "9-node second-order quadrangle"};
    case 11:
      return {10, 3, "10-node second-order tetrahedron"};
    case 15:
      return {1, 0, "1-node point"};
    case 16:
      return {8, 2, "8-node second-order quadrangle"};
    default:
      return {};
  }
}

/// Parsed content before renumbering.
struct RawMesh {
  std::vector<Vec2> nodes;
  std::vector<int> node_line;
  std::unordered_map<long, int> node_index;  ///< gmsh node tag -> position in `nodes`
  bool have_z = false;
  double z0 = 0.0;
  std::map<long, std::string> line_groups;  ///< 1D physical number -> name
  std::vector<std::array<int, 4>> cells;    ///< node positions, [3] = -1 for triangles
  std::vector<int> cell_line;
  std::vector<std::array<int, 2>> edges;
  std::vector<long> edge_group;  ///< physical number
  std::vector<int> edge_line;
  bool have_nodes = false, have_elements = false;
};

void add_node(Lines& in, RawMesh& raw, long tag, double x, double y, double z) {
  if (!raw.have_z) {
    raw.have_z = true;
    raw.z0 = z;
  } else if (z != raw.z0) {
    in.fail("node " + std::to_string(tag) + " has z = " + std::to_string(z) +
            " but earlier nodes have z = " + std::to_string(raw.z0) +
            "; only planar 2D meshes (constant z) are supported");
  }
  const auto [it, fresh] = raw.node_index.try_emplace(tag, static_cast<int>(raw.nodes.size()));
  if (!fresh) in.fail("node tag " + std::to_string(tag) + " appears twice");
  raw.nodes.emplace_back(x, y);
  raw.node_line.push_back(in.line());
}

int node_ref(const Lines& in, const RawMesh& raw, long tag) {
  const auto it = raw.node_index.find(tag);
  if (it == raw.node_index.end()) {
    in.fail("element references node " + std::to_string(tag) + ", which is not in $Nodes");
  }
  return it->second;
}

/// Adds one element whose node tags are tokens [first, first + kind.nodes) of the current line.
/// `group` is the physical number for line elements (<= 0: none).
void add_element(Lines& in, RawMesh& raw, long type, std::size_t first, long group) {
  const ElementKind k = element_kind(type);
  if (k.nodes == 0) {
    in.fail("unknown element type " + std::to_string(type) +
            "; supported: 1 (line), 2 (triangle), 3 (quadrangle), 15 (point, ignored)");
  }
  if (k.dim == 3) in.fail(std::string("3D element (") + k.name + "): only 2D meshes are supported");
  if (type != 1 && type != 2 && type != 3 && type != 15) {
    in.fail(std::string("element type ") + std::to_string(type) + " (" + k.name +
            ") is not supported; allowed: 1 (line), 2 (triangle), 3 (quadrangle), 15 (point)");
  }
  in.expect_tokens(first + static_cast<std::size_t>(k.nodes), std::string(k.name) + " record");
  std::array<int, 4> n{-1, -1, -1, -1};
  for (int i = 0; i < k.nodes; ++i) {
    n[i] = node_ref(in, raw, in.integer(first + i, "node tag"));
  }
  if (type == 15) return;
  if (type == 1) {
    if (group <= 0) return;
    raw.edges.push_back({n[0], n[1]});
    raw.edge_group.push_back(group);
    raw.edge_line.push_back(in.line());
    if (!raw.line_groups.count(group)) raw.line_groups[group] = std::to_string(group);
    return;
  }
  raw.cells.push_back(n);
  raw.cell_line.push_back(in.line());
}

void read_physical_names(Lines& in, RawMesh& raw) {
  in.need("in $PhysicalNames");
  in.expect_tokens(1, "number of physical names");
  const long n = in.count(0, "number of physical names");
  for (long k = 0; k < n; ++k) {
    in.need("in $PhysicalNames (" + std::to_string(n - k) + " more names expected)");
    in.expect_min_tokens(3, "dimension, number, \"name\"");
    const long dim = in.integer(0, "physical group dimension", 0, 3);
    const long num = in.integer(1, "physical group number", 1, 2147483647L);
    const std::string_view t = in.line_text();
    const std::size_t q0 = t.find('"');
    const std::size_t q1 = q0 == std::string_view::npos ? q0 : t.find('"', q0 + 1);
    if (q1 == std::string_view::npos || q1 == q0 + 1) {
      in.fail("physical group name must be a non-empty string in double quotes");
    }
    const std::string_view name = t.substr(q0 + 1, q1 - q0 - 1);
    for (std::size_t i = 0; i < name.size(); ++i) {
      const auto c = static_cast<unsigned char>(name[i]);
      if (c < 0x20 || c == 0x7f) {
        in.fail(
            fmt::format("physical group name contains the control character 0x{:02x} at "
                        "column {}; allowed: printable characters other than '\"'",
                        c, q0 + 2 + i));
      }
    }
    if (dim == 1) raw.line_groups[num] = std::string(name);
  }
  in.need("before $EndPhysicalNames");
  in.expect_line("$EndPhysicalNames");
}

void read_nodes_v2(Lines& in, RawMesh& raw) {
  in.need("in $Nodes");
  in.expect_tokens(1, "number of nodes");
  const long n = in.count(0, "number of nodes");
  raw.nodes.reserve(n);
  for (long k = 0; k < n; ++k) {
    in.need("in $Nodes (" + std::to_string(n - k) + " more nodes expected)");
    in.expect_tokens(4, "node tag, x, y, z");
    const long tag = in.integer(0, "node tag", 1, 2147483647L);
    add_node(in, raw, tag, in.real(1, "x"), in.real(2, "y"), in.real(3, "z"));
  }
  in.need("before $EndNodes");
  in.expect_line("$EndNodes");
}

void read_elements_v2(Lines& in, RawMesh& raw) {
  in.need("in $Elements");
  in.expect_tokens(1, "number of elements");
  const long n = in.count(0, "number of elements");
  for (long k = 0; k < n; ++k) {
    in.need("in $Elements (" + std::to_string(n - k) + " more elements expected)");
    in.expect_min_tokens(3, "element tag, type, number of tags");
    in.integer(0, "element tag", 1, 2147483647L);
    const long type = in.integer(1, "element type");
    const long ntags = in.integer(2, "number of element tags", 0, 64);
    in.expect_min_tokens(3 + static_cast<std::size_t>(ntags), "element tags");
    const long group = ntags > 0 ? in.integer(3, "physical tag") : 0;
    add_element(in, raw, type, 3 + static_cast<std::size_t>(ntags), group);
  }
  in.need("before $EndElements");
  in.expect_line("$EndElements");
}

/// $Entities (4.1): curve tag -> physical number (0 = none).
void read_entities_v4(Lines& in, std::map<long, long>& curve_group) {
  in.need("in $Entities");
  in.expect_tokens(4, "numPoints numCurves numSurfaces numVolumes");
  const long np = in.count(0, "number of points");
  const long nc = in.count(1, "number of curves");
  const long ns = in.count(2, "number of surfaces");
  const long nv = in.count(3, "number of volumes");
  for (long k = 0; k < np; ++k) {
    in.need("in $Entities (points)");
    in.expect_min_tokens(5, "point entity");
    const long nphys = in.integer(4, "number of physical tags", 0, 1024);
    in.expect_tokens(5 + static_cast<std::size_t>(nphys), "point entity");
  }
  for (long k = 0; k < nc + ns + nv; ++k) {
    in.need(k < nc ? "in $Entities (curves)" : "in $Entities (surfaces/volumes)");
    in.expect_min_tokens(8, "entity tag, bounding box, physical tags");
    const long tag = in.integer(0, "entity tag");
    const long nphys = in.integer(7, "number of physical tags", 0, 1024);
    const std::size_t nb_at = 8 + static_cast<std::size_t>(nphys);
    in.expect_min_tokens(nb_at + 1, "physical tags and number of bounding entities");
    const long nb = in.integer(nb_at, "number of bounding entities", 0, 1 << 20);
    in.expect_tokens(nb_at + 1 + static_cast<std::size_t>(nb), "entity record");
    if (k < nc) {
      if (nphys > 1) {
        in.fail("curve " + std::to_string(tag) + " belongs to " + std::to_string(nphys) +
                " physical groups; a boundary edge can carry only one tag");
      }
      // Gmsh writes the physical tag of a curve with the sign of its orientation.
      const long g =
          nphys == 1 ? std::labs(in.integer(8, "physical tag", -2147483647L, 2147483647L)) : 0;
      if (!curve_group.emplace(tag, g).second) {
        in.fail("curve entity " + std::to_string(tag) + " appears twice");
      }
    }
  }
  in.need("before $EndEntities");
  in.expect_line("$EndEntities");
}

void read_nodes_v4(Lines& in, RawMesh& raw) {
  in.need("in $Nodes");
  in.expect_tokens(4, "numEntityBlocks numNodes minNodeTag maxNodeTag");
  const long nblocks = in.count(0, "number of node blocks");
  const long n = in.count(1, "number of nodes");
  raw.nodes.reserve(n);
  long seen = 0;
  for (long b = 0; b < nblocks; ++b) {
    in.need("in $Nodes (block header)");
    in.expect_tokens(4, "entityDim entityTag parametric numNodesInBlock");
    in.integer(0, "entity dimension", 0, 3);
    const long parametric = in.integer(2, "parametric flag", 0, 1);
    const long m = in.count(3, "number of nodes in block");
    if (seen + m > n) in.fail("node blocks hold more nodes than the header's " + std::to_string(n));
    std::vector<long> tags(m);
    for (long k = 0; k < m; ++k) {
      in.need("in $Nodes (node tags of a block)");
      in.expect_tokens(1, "node tag");
      tags[k] = in.integer(0, "node tag", 1, 2147483647L);
    }
    for (long k = 0; k < m; ++k) {
      in.need("in $Nodes (coordinates of a block)");
      if (parametric == 0) {
        in.expect_tokens(3, "x y z");
      } else {
        in.expect_min_tokens(4, "x y z and parametric coordinates");
      }
      add_node(in, raw, tags[k], in.real(0, "x"), in.real(1, "y"), in.real(2, "z"));
    }
    seen += m;
  }
  if (seen != n) {
    in.fail("node blocks hold " + std::to_string(seen) + " nodes but the header says " +
            std::to_string(n));
  }
  in.need("before $EndNodes");
  in.expect_line("$EndNodes");
}

void read_elements_v4(Lines& in, RawMesh& raw, const std::map<long, long>& curve_group) {
  in.need("in $Elements");
  in.expect_tokens(4, "numEntityBlocks numElements minElementTag maxElementTag");
  const long nblocks = in.count(0, "number of element blocks");
  const long n = in.count(1, "number of elements");
  long seen = 0;
  for (long b = 0; b < nblocks; ++b) {
    in.need("in $Elements (block header)");
    in.expect_tokens(4, "entityDim entityTag elementType numElementsInBlock");
    const long dim = in.integer(0, "entity dimension", 0, 3);
    const long entity = in.integer(1, "entity tag");
    const long type = in.integer(2, "element type");
    const long m = in.count(3, "number of elements in block");
    if (seen + m > n) {
      in.fail("element blocks hold more elements than the header's " + std::to_string(n));
    }
    long group = 0;
    if (dim == 1) {
      const auto it = curve_group.find(entity);
      if (it == curve_group.end()) {
        in.fail("curve entity " + std::to_string(entity) + " is not listed in $Entities");
      }
      group = it->second;
    }
    for (long k = 0; k < m; ++k) {
      in.need("in $Elements (" + std::to_string(m - k) + " more elements in the block)");
      in.expect_min_tokens(1, "element tag and node tags");
      in.integer(0, "element tag", 1, 2147483647L);
      add_element(in, raw, type, 1, group);
    }
    seen += m;
  }
  if (seen != n) {
    in.fail("element blocks hold " + std::to_string(seen) + " elements but the header says " +
            std::to_string(n));
  }
  in.need("before $EndElements");
  in.expect_line("$EndElements");
}

/// Skips an unknown section up to its $End line.
void skip_section(Lines& in, const std::string& name) {
  const int start = in.line();
  const std::string end = "$End" + name.substr(1);
  while (in.next()) {
    if (in.tokens().size() == 1 && in.tokens()[0] == end) return;
  }
  in.fail_at(start, "section " + name + " is not closed by " + end);
}

struct Parsed {
  MeshInput input;
  std::vector<int> cell_line;
  std::vector<int> edge_line;
};

Parsed parse(const std::string& text, const std::string& name) {
  Lines in(text, name);
  RawMesh raw;
  int version = 0;
  std::map<long, long> curve_group;
  bool have_entities = false;
  while (in.next()) {
    const std::string_view head = in.tokens()[0];
    if (in.tokens().size() != 1 || head.empty() || head[0] != '$') {
      in.fail("expected a section header such as $Nodes, got '" + std::string(in.line_text()) +
              "'");
    }
    const std::string sec(head);
    if (version == 0 && sec != "$MeshFormat") in.fail("the file must start with $MeshFormat");
    if (sec == "$MeshFormat") {
      if (version != 0) in.fail("$MeshFormat appears twice");
      in.need("in $MeshFormat");
      in.expect_tokens(3, "version, file type, data size");
      const std::string_view v = in.tokens()[0];
      if (v == "2.2") {
        version = 2;
      } else if (v == "4.1") {
        version = 4;
      } else {
        in.fail("MSH version '" + std::string(v) + "' is not supported; allowed: 2.2, 4.1");
      }
      if (in.integer(1, "file type") != 0)
        in.fail("binary MSH files are not supported (ASCII only)");
      in.integer(2, "data size", 4, 16);
      in.need("before $EndMeshFormat");
      in.expect_line("$EndMeshFormat");
    } else if (sec == "$PhysicalNames") {
      read_physical_names(in, raw);
    } else if (sec == "$Entities" && version == 4) {
      read_entities_v4(in, curve_group);
      have_entities = true;
    } else if (sec == "$Nodes") {
      if (raw.have_nodes) in.fail("$Nodes appears twice");
      version == 2 ? read_nodes_v2(in, raw) : read_nodes_v4(in, raw);
      raw.have_nodes = true;
    } else if (sec == "$Elements") {
      if (!raw.have_nodes) in.fail("$Elements before $Nodes");
      if (raw.have_elements) in.fail("$Elements appears twice");
      if (version == 4 && !have_entities) in.fail("$Elements before $Entities (MSH 4.1)");
      version == 2 ? read_elements_v2(in, raw) : read_elements_v4(in, raw, curve_group);
      raw.have_elements = true;
    } else {
      skip_section(in, sec);
    }
  }
  if (version == 0) in.fail("empty file: no $MeshFormat section");
  if (!raw.have_nodes) in.fail("no $Nodes section");
  if (!raw.have_elements) in.fail("no $Elements section");
  if (raw.cells.empty()) in.fail("no triangles or quadrangles in $Elements");

  // Renumber: keep nodes used by cells, in file order.
  std::vector<int> used(raw.nodes.size(), -1);
  for (const auto& c : raw.cells) {
    for (int v : c) {
      if (v >= 0) used[v] = 0;
    }
  }
  Parsed out;
  MeshInput& mi = out.input;
  for (std::size_t i = 0; i < raw.nodes.size(); ++i) {
    if (used[i] == 0) {
      used[i] = static_cast<int>(mi.nodes.size());
      mi.nodes.push_back(raw.nodes[i]);
    }
  }
  mi.cell_nodes.reserve(4 * raw.cells.size());
  for (const auto& c : raw.cells) {
    const int m = c[3] < 0 ? 3 : 4;
    for (int i = 0; i < m; ++i) mi.cell_nodes.push_back(used[c[i]]);
    mi.cell_offsets.push_back(static_cast<int>(mi.cell_nodes.size()));
  }
  out.cell_line = std::move(raw.cell_line);
  std::map<long, int> group_tag;
  for (const auto& [num, nm] : raw.line_groups) group_tag[num] = mi.tag_index(nm);
  for (std::size_t e = 0; e < raw.edges.size(); ++e) {
    const int a = used[raw.edges[e][0]], b = used[raw.edges[e][1]];
    if (a < 0 || b < 0) {
      in.fail_at(raw.edge_line[e],
                 "line element uses a node that belongs to no triangle or "
                 "quadrangle");
    }
    if (a == b) in.fail_at(raw.edge_line[e], "line element has two equal nodes");
    mi.add_boundary_edge(a, b, group_tag.at(raw.edge_group[e]));
  }
  out.edge_line = std::move(raw.edge_line);
  return out;
}

}  // namespace

MeshInput read_gmsh_input(const std::string& text, const std::string& name) {
  return parse(text, name).input;
}

Mesh2D read_gmsh_text(const std::string& text, const std::string& name) {
  Parsed p = parse(text, name);
  try {
    return Mesh2D::build(std::move(p.input));
  } catch (const BuildError& e) {
    int line = 0;
    if (e.cell >= 0 && e.cell < static_cast<int>(p.cell_line.size())) line = p.cell_line[e.cell];
    if (e.boundary_edge >= 0 && e.boundary_edge < static_cast<int>(p.edge_line.size())) {
      line = p.edge_line[e.boundary_edge];
    }
    throw std::runtime_error(name + ":" + std::to_string(line) + ": " + e.what() +
                             " (cells and boundary edges are numbered from 0 in file order)");
  }
}

Mesh2D read_gmsh(const std::filesystem::path& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw std::runtime_error(file.string() + ":0: cannot open the mesh file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return read_gmsh_text(ss.str(), file.string());
}

std::string gmsh_text(const Mesh2D& mesh) {
  // fmt's "{}" for double is the shortest decimal that reads back to the same value.
  std::string s;
  s.reserve(64 * static_cast<std::size_t>(mesh.n_nodes() + mesh.n_cells()));
  auto out = std::back_inserter(s);
  const int nt = mesh.n_tags();
  for (const std::string& t : mesh.tags) {
    if (t.empty() || t.find_first_of("\"\n\r") != std::string::npos) {
      throw std::runtime_error(
          "gmsh writer: boundary tag '" + t +
          "' cannot be a physical name (empty, or contains a quote or newline)");
    }
  }
  fmt::format_to(out, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n{}\n", nt + 1);
  for (int t = 0; t < nt; ++t) fmt::format_to(out, "1 {} \"{}\"\n", t + 1, mesh.tags[t]);
  fmt::format_to(out, "2 {} \"fluid\"\n$EndPhysicalNames\n$Nodes\n{}\n", nt + 1, mesh.n_nodes());
  for (int i = 0; i < mesh.n_nodes(); ++i) {
    fmt::format_to(out, "{} {} {} 0\n", i + 1, mesh.nodes[i].x(), mesh.nodes[i].y());
  }
  const int nb = mesh.n_faces() - mesh.n_interior_faces;
  fmt::format_to(out, "$EndNodes\n$Elements\n{}\n", nb + mesh.n_cells());
  int id = 1;
  for (int t = 0; t < nt; ++t) {
    for (int f = mesh.faces_begin(t); f < mesh.faces_end(t); ++f) {
      fmt::format_to(out, "{} 1 2 {} {} {} {}\n", id++, t + 1, t + 1, mesh.faces[f].n0 + 1,
                     mesh.faces[f].n1 + 1);
    }
  }
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int* n = mesh.cell_nodes.data() + mesh.cell_offsets[c];
    if (mesh.cell_size(c) == 3) {
      fmt::format_to(out, "{} 2 2 {} {} {} {} {}\n", id++, nt + 1, nt + 1, n[0] + 1, n[1] + 1,
                     n[2] + 1);
    } else {
      fmt::format_to(out, "{} 3 2 {} {} {} {} {} {}\n", id++, nt + 1, nt + 1, n[0] + 1, n[1] + 1,
                     n[2] + 1, n[3] + 1);
    }
  }
  s += "$EndElements\n";
  return s;
}

void write_gmsh(const Mesh2D& mesh, const std::filesystem::path& file) {
  std::ofstream f(file, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error(file.string() + ": cannot open for writing");
  const std::string s = gmsh_text(mesh);
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
  if (!f) throw std::runtime_error(file.string() + ": write failed");
}

}  // namespace mesh
