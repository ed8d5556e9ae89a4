#include "solver/io/xdmf.hpp"

#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "solver/io/atomic_file.hpp"
#include "solver/io/hdf5.hpp"

namespace io {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t xdmf_triangle = 4;
constexpr std::int64_t xdmf_quadrilateral = 5;

std::string fmt_double(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool valid_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '[' || c == ']' || c == '(' || c == ')' || c == '.' || c == '-';
}

/// Checks names (allowed characters, unique, not reserved), components and sizes.
void validate_fields(const std::vector<Field>& fields, std::size_t n, const std::string& what,
                     std::set<std::string> taken) {
  for (const auto& f : fields) {
    if (f.name.empty()) throw std::invalid_argument(what + " field with an empty name");
    for (char c : f.name)
      if (!valid_name_char(c))
        throw std::invalid_argument(what + " field '" + f.name + "': character '" +
                                    std::string(1, c) +
                                    "' not allowed (letters, digits and _ [ ] ( ) . - only)");
    if (!taken.insert(f.name).second)
      throw std::invalid_argument(what + " field '" + f.name + "' given twice or reserved");
    if (f.components < 1 || f.components > 3)
      throw std::invalid_argument(what + " field '" + f.name + "': components = " +
                                  std::to_string(f.components) + " (allowed 1, 2, 3)");
    if (f.values.size() != n * static_cast<std::size_t>(f.components))
      throw std::invalid_argument(what + " field '" + f.name + "' has " +
                                  std::to_string(f.values.size()) + " values, expected " +
                                  std::to_string(n) + " x " + std::to_string(f.components));
  }
}

/// Writes a field as [n] (scalar) or [n, 3] (vector, zero-padded).
void write_field(File& h5, const std::string& group, const Field& f, std::size_t n) {
  const std::string path = group + "/" + f.name;
  if (f.components == 1) {
    h5.write(path, f.values);
    return;
  }
  std::vector<double> v(n * 3, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < f.components; ++c) v[i * 3 + c] = f.values[i * f.components + c];
  h5.write(path, v, {n, 3});
}

std::vector<double> node_xy(const mesh::Mesh2D& m) {
  std::vector<double> xy(static_cast<std::size_t>(m.n_nodes()) * 2);
  for (int i = 0; i < m.n_nodes(); ++i) {
    xy[2 * i] = m.nodes[i].x();
    xy[2 * i + 1] = m.nodes[i].y();
  }
  return xy;
}

std::string data_item(const std::string& dims, const std::string& number_type, int precision,
                      const std::string& ref) {
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + number_type + "\" Precision=\"" +
         std::to_string(precision) + "\" Format=\"HDF\">" + ref + "</DataItem>";
}

std::string attribute_xml(const std::string& indent, const std::string& name, int components,
                          std::size_t n, const std::string& ref,
                          const std::string& number_type = "Float", int precision = 8) {
  const bool vec = components > 1;
  return indent + "<Attribute Name=\"" + name + "\" AttributeType=\"" +
         (vec ? "Vector" : "Scalar") + "\" Center=\"Cell\">\n" + indent + "  " +
         data_item(vec ? std::to_string(n) + " 3" : std::to_string(n), number_type, precision,
                   ref) +
         "\n" + indent + "</Attribute>\n";
}

std::string mixed_topology_xml(const std::string& indent, int n_cells, std::size_t len,
                               const std::string& ref) {
  return indent + "<Topology TopologyType=\"Mixed\" NumberOfElements=\"" + std::to_string(n_cells) +
         "\">\n" + indent + "  " + data_item(std::to_string(len), "Int", 8, ref) + "\n" + indent +
         "</Topology>\n";
}

std::string geometry_xml(const std::string& indent, int n_nodes, const std::string& ref) {
  return indent + "<Geometry GeometryType=\"XY\">\n" + indent + "  " +
         data_item(std::to_string(n_nodes) + " 2", "Float", 8, ref) + "\n" + indent +
         "</Geometry>\n";
}

const char* xml_head =
    "<?xml version=\"1.0\" ?>\n"
    "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
    "  <Domain>\n";
const char* xml_tail =
    "  </Domain>\n"
    "</Xdmf>\n";

void write_boundary(File& h5, const mesh::Mesh2D& mesh) {
  std::vector<std::int64_t> edges;
  std::vector<std::int32_t> tag;
  for (int f = mesh.n_interior_faces; f < mesh.n_faces(); ++f) {
    edges.push_back(mesh.faces[f].n0);
    edges.push_back(mesh.faces[f].n1);
    tag.push_back(mesh.faces[f].tag);
  }
  std::string names;
  for (std::size_t t = 0; t < mesh.tags.size(); ++t) {
    if (mesh.tags[t].find('\n') != std::string::npos)
      throw std::invalid_argument("write_mesh: boundary tag name with a newline");
    names += (t ? "\n" : "") + mesh.tags[t];
  }
  h5.write(std::string("/boundary/edges"), edges, {tag.size(), 2});
  h5.write(std::string("/boundary/tag"), tag);
  h5.write_attribute("/boundary", "tags", names);
}

}  // namespace

std::vector<std::int64_t> mixed_connectivity(const mesh::Mesh2D& mesh) {
  std::vector<std::int64_t> mixed;
  mixed.reserve(mesh.cell_nodes.size() + mesh.n_cells());
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int n = mesh.cell_size(c);
    if (n != 3 && n != 4)
      throw std::invalid_argument("mixed_connectivity: cell " + std::to_string(c) + " has " +
                                  std::to_string(n) + " nodes (allowed 3, 4)");
    mixed.push_back(n == 3 ? xdmf_triangle : xdmf_quadrilateral);
    for (int k = mesh.cell_offsets[c]; k < mesh.cell_offsets[c + 1]; ++k)
      mixed.push_back(mesh.cell_nodes[k]);
  }
  return mixed;
}

void write_mesh(const fs::path& dir, const mesh::Mesh2D& mesh,
                const std::vector<Field>& cell_fields) {
  const std::size_t nc = static_cast<std::size_t>(mesh.n_cells());
  validate_fields(cell_fields, nc, "write_mesh: cell", {"Cell_Type", "Volume", "Wall_Distance"});
  if (mesh.cell_area.size() != nc)
    throw std::invalid_argument("write_mesh: mesh geometry not computed (cell_area)");
  fs::create_directories(dir);
  const auto mixed = mixed_connectivity(mesh);
  std::vector<std::uint8_t> type(nc);
  for (std::size_t c = 0; c < nc; ++c) type[c] = static_cast<std::uint8_t>(mesh.cell_size(c));
  const bool has_wd = mesh.wall_distance.size() == nc;
  write_hdf5_atomic(dir / "mesh.h5", [&](File& h5) {
    h5.create_group("/");
    h5.write_attribute("/", "format", "bleedfoil mesh 1");
    char hash[24];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(mesh.hash()));
    h5.write_attribute("/", "mesh_hash", hash);
    h5.write(std::string("/geometry/xy"), node_xy(mesh),
             {static_cast<std::size_t>(mesh.n_nodes()), 2});
    h5.write(std::string("/topology/mixed"), mixed);
    write_boundary(h5, mesh);
    h5.write(std::string("/cells/Cell_Type"), type);
    h5.write(std::string("/cells/Volume"), mesh.cell_area);
    if (has_wd) h5.write(std::string("/cells/Wall_Distance"), mesh.wall_distance);
    for (const auto& f : cell_fields) write_field(h5, "/cells", f, nc);
  });
  const std::string in = "      ";
  std::string x = xml_head;
  x += "    <Grid Name=\"mesh\" GridType=\"Uniform\">\n";
  x += mixed_topology_xml(in, mesh.n_cells(), mixed.size(), "mesh.h5:/topology/mixed");
  x += geometry_xml(in, mesh.n_nodes(), "mesh.h5:/geometry/xy");
  x += attribute_xml(in, "Cell_Type", 1, nc, "mesh.h5:/cells/Cell_Type", "UChar", 1);
  x += attribute_xml(in, "Volume", 1, nc, "mesh.h5:/cells/Volume");
  if (has_wd) x += attribute_xml(in, "Wall_Distance", 1, nc, "mesh.h5:/cells/Wall_Distance");
  for (const auto& f : cell_fields)
    x += attribute_xml(in, f.name, f.components, nc, "mesh.h5:/cells/" + f.name);
  x += "    </Grid>\n";
  x += xml_tail;
  write_text_atomic(dir / "mesh.xmf", x);
}

mesh::MeshInput read_mesh_h5(const fs::path& file) {
  File h5(file, File::Mode::read);
  const std::string name = h5.name();
  auto fail = [&](const std::string& ds, const std::string& what) {
    throw Hdf5Error(name + ": dataset " + ds + ": " + what);
  };
  mesh::MeshInput in;
  const auto xy = h5.read<double>("/geometry/xy", {any_extent, 2});
  const std::size_t nn = xy.rows();
  in.nodes.resize(nn);
  for (std::size_t i = 0; i < nn; ++i) in.nodes[i] = mesh::Vec2(xy.data[2 * i], xy.data[2 * i + 1]);
  const auto mixed = h5.read<std::int64_t>("/topology/mixed", {any_extent});
  in.cell_offsets.assign(1, 0);
  in.cell_nodes.clear();
  std::size_t k = 0;
  const auto& m = mixed.data;
  while (k < m.size()) {
    const std::int64_t code = m[k];
    const std::size_t nv = code == xdmf_triangle ? 3 : code == xdmf_quadrilateral ? 4 : 0;
    if (nv == 0)
      fail("/topology/mixed", "unknown cell code " + std::to_string(code) + " at offset " +
                                  std::to_string(k) + " (allowed 4 = triangle, 5 = quadrilateral)");
    if (k + nv >= m.size())
      fail("/topology/mixed", "truncated cell at offset " + std::to_string(k));
    for (std::size_t v = 1; v <= nv; ++v) {
      const std::int64_t node = m[k + v];
      if (node < 0 || static_cast<std::size_t>(node) >= nn)
        fail("/topology/mixed", "node index " + std::to_string(node) + " at offset " +
                                    std::to_string(k + v) + " outside [0, " + std::to_string(nn) +
                                    ")");
      in.cell_nodes.push_back(static_cast<int>(node));
    }
    in.cell_offsets.push_back(static_cast<int>(in.cell_nodes.size()));
    k += nv + 1;
  }
  const std::string names = h5.read_attribute("/boundary", "tags");
  in.tags.clear();
  std::stringstream ss(names);
  for (std::string t; std::getline(ss, t, '\n');) in.tags.push_back(t);
  const auto edges = h5.read<std::int64_t>("/boundary/edges", {any_extent, 2});
  const auto tag = h5.read<std::int32_t>("/boundary/tag", {static_cast<long>(edges.rows())});
  for (std::size_t e = 0; e < edges.rows(); ++e) {
    for (int s = 0; s < 2; ++s) {
      const std::int64_t node = edges.data[2 * e + s];
      if (node < 0 || static_cast<std::size_t>(node) >= nn)
        fail("/boundary/edges", "node index " + std::to_string(node) + " at [" + std::to_string(e) +
                                    ", " + std::to_string(s) + "] outside [0, " +
                                    std::to_string(nn) + ")");
    }
    if (tag.data[e] < 0 || static_cast<std::size_t>(tag.data[e]) >= in.tags.size())
      fail("/boundary/tag", "tag index " + std::to_string(tag.data[e]) + " at [" +
                                std::to_string(e) + "] outside [0, " +
                                std::to_string(in.tags.size()) + ")");
    in.boundary_edges.push_back(
        {static_cast<int>(edges.data[2 * e]), static_cast<int>(edges.data[2 * e + 1])});
    in.boundary_edge_tag.push_back(tag.data[e]);
  }
  return in;
}

// --- FieldSeriesWriter ---------------------------------------------------------------------

FieldSeriesWriter::FieldSeriesWriter(fs::path dir, const mesh::Mesh2D& mesh,
                                     std::vector<std::string> wall_tags, std::string prefix)
    : m_dir(std::move(dir)), m_prefix(std::move(prefix)), m_wall_tags(std::move(wall_tags)) {
  if (m_prefix.empty()) throw std::invalid_argument("FieldSeriesWriter: empty file prefix");
  for (char c : m_prefix)
    if (!valid_name_char(c))
      throw std::invalid_argument("FieldSeriesWriter: prefix '" + m_prefix +
                                  "' has a character outside letters, digits and _ [ ] ( ) . -");
  m_n_nodes = mesh.n_nodes();
  m_n_cells = mesh.n_cells();
  m_n_faces = mesh.n_faces();
  m_tag_names = mesh.tags;
  for (const auto& t : m_wall_tags) {
    const int ti = mesh.find_tag(t);
    if (ti < 0) {
      std::string allowed;
      for (const auto& n : mesh.tags) allowed += (allowed.empty() ? "" : ", ") + n;
      throw std::invalid_argument("FieldSeriesWriter: wall tag '" + t +
                                  "' is not a boundary tag of the mesh; allowed: " + allowed);
    }
    for (int f = mesh.faces_begin(ti); f < mesh.faces_end(ti); ++f) {
      m_surface_faces.push_back(f);
      m_surface_tag.push_back(ti);
    }
  }
  fs::create_directories(m_dir);
  const auto mixed = mixed_connectivity(mesh);
  m_mixed_size = mixed.size();
  std::vector<std::int64_t> seg;
  for (int f : m_surface_faces) {
    seg.push_back(mesh.faces[f].n0);
    seg.push_back(mesh.faces[f].n1);
  }
  std::vector<std::int32_t> stag(m_surface_tag.begin(), m_surface_tag.end());
  write_hdf5_atomic(topology_path(), [&](File& h5) {
    h5.write_attribute("/", "format", "bleedfoil topology 1");
    h5.write(std::string("/topology/mixed"), mixed);
    write_boundary(h5, mesh);
    h5.write(std::string("/surface/faces"), seg, {m_surface_faces.size(), 2});
    h5.write(std::string("/surface/tag"), stag);
  });
}

void FieldSeriesWriter::write(const mesh::Mesh2D& mesh, int step, double time,
                              const std::vector<Field>& cell_fields,
                              const std::vector<Field>& surface_fields) {
  if (mesh.n_nodes() != m_n_nodes || mesh.n_cells() != m_n_cells || mesh.n_faces() != m_n_faces)
    throw std::invalid_argument("FieldSeriesWriter: the mesh topology changed since construction");
  if (!m_entries.empty() && (step <= m_entries.back().step || !(time > m_entries.back().time)))
    throw std::invalid_argument("FieldSeriesWriter: output step " + std::to_string(step) +
                                " at t = " + fmt_double(time) + " does not follow step " +
                                std::to_string(m_entries.back().step) +
                                " at t = " + fmt_double(m_entries.back().time));
  if (step < 0 || !std::isfinite(time))
    throw std::invalid_argument("FieldSeriesWriter: step must be >= 0 and time finite");
  const std::size_t nc = static_cast<std::size_t>(m_n_cells);
  const std::size_t ns = m_surface_faces.size();
  validate_fields(cell_fields, nc, "FieldSeriesWriter: cell", {});
  validate_fields(surface_fields, ns, "FieldSeriesWriter: surface", {});
  char stem[64];
  std::snprintf(stem, sizeof stem, "_%06d", step);
  SeriesEntry e;
  e.step = step;
  e.time = time;
  e.file = m_prefix + stem + ".h5";
  write_hdf5_atomic(m_dir / e.file, [&](File& h5) {
    h5.write_attribute("/", "time", fmt_double(time));
    h5.write_attribute("/", "step", std::to_string(step));
    h5.write(std::string("/geometry/xy"), node_xy(mesh), {static_cast<std::size_t>(m_n_nodes), 2});
    for (const auto& f : cell_fields) write_field(h5, "/cells", f, nc);
    for (const auto& f : surface_fields) write_field(h5, "/surface", f, ns);
  });
  // Surface CSV: face midpoint, tag, face index, then the fields (vectors as name_x, name_y...).
  std::string csv = "x,y,tag,face";
  static const char* comp[] = {"_x", "_y", "_z"};
  for (const auto& f : surface_fields)
    for (int c = 0; c < f.components; ++c) csv += "," + f.name + (f.components > 1 ? comp[c] : "");
  csv += "\n";
  for (std::size_t i = 0; i < ns; ++i) {
    const auto& fc = mesh.faces[m_surface_faces[i]];
    const mesh::Vec2 mid = 0.5 * (mesh.nodes[fc.n0] + mesh.nodes[fc.n1]);
    csv += fmt_double(mid.x()) + "," + fmt_double(mid.y()) + "," + m_tag_names[m_surface_tag[i]] +
           "," + std::to_string(m_surface_faces[i]);
    for (const auto& f : surface_fields)
      for (int c = 0; c < f.components; ++c)
        csv.append(1, ',').append(fmt_double(f.values[i * f.components + c]));
    csv += "\n";
  }
  write_text_atomic(m_dir / (m_prefix + "_surface" + stem + ".csv"), csv);
  for (const auto& f : cell_fields) e.cell_layout.push_back({f.name, f.components, {}});
  for (const auto& f : surface_fields) e.surface_layout.push_back({f.name, f.components, {}});
  m_entries.push_back(std::move(e));
  write_indices();
}

void FieldSeriesWriter::write_indices() const {
  const std::string topo = m_prefix + "_topology.h5";
  const std::size_t nc = static_cast<std::size_t>(m_n_cells);
  const std::size_t ns = m_surface_faces.size();
  const std::string in = "        ";
  std::string vol = xml_head, surf = xml_head;
  vol +=
      "    <Grid Name=\"" + m_prefix + "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  surf += "    <Grid Name=\"" + m_prefix +
          "_surface\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& e : m_entries) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%06d", e.step);
    const std::string head = "      <Grid Name=\"" + std::string(name) +
                             "\" GridType=\"Uniform\">\n" + in + "<Time Value=\"" +
                             fmt_double(e.time) + "\"/>\n";
    const std::string geom = geometry_xml(in, m_n_nodes, e.file + ":/geometry/xy");
    vol += head + mixed_topology_xml(in, m_n_cells, m_mixed_size, topo + ":/topology/mixed") + geom;
    for (const auto& f : e.cell_layout)
      vol += attribute_xml(in, f.name, f.components, nc, e.file + ":/cells/" + f.name);
    vol += "      </Grid>\n";
    surf += head + in + "<Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" " +
            "NumberOfElements=\"" + std::to_string(ns) + "\">\n" + in + "  " +
            data_item(std::to_string(ns) + " 2", "Int", 8, topo + ":/surface/faces") + "\n" + in +
            "</Topology>\n" + geom;
    for (const auto& f : e.surface_layout)
      surf += attribute_xml(in, f.name, f.components, ns, e.file + ":/surface/" + f.name);
    surf += "      </Grid>\n";
  }
  vol += "    </Grid>\n";
  surf += "    </Grid>\n";
  vol += xml_tail;
  surf += xml_tail;
  write_text_atomic(index_path(), vol);
  write_text_atomic(surface_index_path(), surf);
}

}  // namespace io
