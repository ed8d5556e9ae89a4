/// Mesh2D construction and geometry.
///
/// Geometry of a polygon with counter-clockwise vertices p_0 .. p_{m-1} (here m = 3 or 4),
/// evaluated with q_i = p_i - p_0 so that small cells far from the origin keep their digits:
///   area      A = 1/2 sum_i (q_i x q_{i+1})
///   centroid  c = p_0 + 1/(6A) sum_i (q_i + q_{i+1}) (q_i x q_{i+1})
/// (the shoelace formula and its first moment; e.g. Bourke, "Calculating the area and centroid
/// of a polygon", 1988). A face from n0 to n1 with the owner on its left has the outward unit
/// normal n = (dy, -dx) / |d|, d = x(n1) - x(n0); for a closed cell sum_f n_f |f| = 0 exactly in
/// exact arithmetic, which the tests check to round-off.
#include "mesh/mesh2d.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "mesh/aabb.hpp"

namespace mesh {

namespace {

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

[[noreturn]] void fail(const std::string& what, int cell = -1, int boundary_edge = -1) {
  throw BuildError("Mesh2D::build: " + what, cell, boundary_edge);
}

std::string edge_str(int a, int b) {
  std::string s(1, '(');
  s += std::to_string(a);
  s += ", ";
  s += std::to_string(b);
  s += ')';
  return s;
}

/// Signed area of the polygon `idx[0..m)` relative to its first node.
double signed_area(const std::vector<Vec2>& x, const int* idx, int m) {
  double s = 0.0;
  const Vec2 p0 = x[idx[0]];
  for (int i = 1; i + 1 < m; ++i) s += cross(x[idx[i]] - p0, x[idx[i + 1]] - p0);
  return 0.5 * s;
}

struct FnvHasher {
  std::uint64_t h = 14695981039346656037ull;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
};

}  // namespace

// --- MeshInput
// ------------------------------------------------------------------------------------

void MeshInput::add_cell(std::initializer_list<int> n) {
  if (n.size() != 3 && n.size() != 4) {
    throw std::invalid_argument("MeshInput::add_cell: a cell has 3 or 4 nodes, got " +
                                std::to_string(n.size()));
  }
  if (cell_offsets.empty()) cell_offsets.push_back(0);
  cell_nodes.insert(cell_nodes.end(), n.begin(), n.end());
  cell_offsets.push_back(static_cast<int>(cell_nodes.size()));
}

void MeshInput::add_boundary_edge(int a, int b, int tag) {
  boundary_edges.push_back({a, b});
  boundary_edge_tag.push_back(tag);
}

int MeshInput::tag_index(const std::string& name) {
  const auto it = std::find(tags.begin(), tags.end(), name);
  if (it != tags.end()) return static_cast<int>(it - tags.begin());
  tags.push_back(name);
  return static_cast<int>(tags.size()) - 1;
}

// --- build
// ----------------------------------------------------------------------------------------

Mesh2D Mesh2D::build(MeshInput in) {
  const int nn = static_cast<int>(in.nodes.size());
  for (int i = 0; i < nn; ++i) {
    if (!std::isfinite(in.nodes[i].x()) || !std::isfinite(in.nodes[i].y())) {
      fail("node " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  if (in.cell_offsets.empty() || in.cell_offsets.front() != 0) {
    fail("cell_offsets must start with 0");
  }
  if (in.cell_offsets.back() != static_cast<int>(in.cell_nodes.size())) {
    fail("cell_offsets.back() = " + std::to_string(in.cell_offsets.back()) +
         " but cell_nodes has " + std::to_string(in.cell_nodes.size()) + " entries");
  }
  const int nc = static_cast<int>(in.cell_offsets.size()) - 1;
  if (nc == 0) fail("the mesh has no cells");

  // Cells: sizes, indices, orientation, validity.
  for (int c = 0; c < nc; ++c) {
    const int m = in.cell_offsets[c + 1] - in.cell_offsets[c];
    if (m != 3 && m != 4) {
      fail("cell " + std::to_string(c) + " has " + std::to_string(m) +
               " nodes; allowed: 3 (triangle) or 4 (quadrilateral)",
           c);
    }
    int* idx = in.cell_nodes.data() + in.cell_offsets[c];
    for (int i = 0; i < m; ++i) {
      if (idx[i] < 0 || idx[i] >= nn) {
        fail("cell " + std::to_string(c) + " references node " + std::to_string(idx[i]) +
                 "; valid node indices are 0.." + std::to_string(nn - 1),
             c);
      }
      for (int j = 0; j < i; ++j) {
        if (idx[i] == idx[j]) {
          fail("cell " + std::to_string(c) + " uses node " + std::to_string(idx[i]) + " twice", c);
        }
      }
    }
    double a = signed_area(in.nodes, idx, m);
    if (a < 0.0) {
      std::reverse(idx, idx + m);
      a = -a;
    }
    double perim2 = 0.0;
    for (int i = 0; i < m; ++i) {
      perim2 = std::max(perim2, (in.nodes[idx[(i + 1) % m]] - in.nodes[idx[i]]).squaredNorm());
    }
    if (!(a > 1e-14 * perim2)) {
      fail("cell " + std::to_string(c) + " has zero area (collinear or coincident nodes)", c);
    }
    if (m == 4) {
      // A simple quadrilateral has at least one diagonal splitting it into two positive triangles.
      const Vec2& p0 = in.nodes[idx[0]];
      const Vec2& p1 = in.nodes[idx[1]];
      const Vec2& p2 = in.nodes[idx[2]];
      const Vec2& p3 = in.nodes[idx[3]];
      const bool d02 = cross(p1 - p0, p2 - p0) > 0.0 && cross(p2 - p0, p3 - p0) > 0.0;
      const bool d13 = cross(p2 - p1, p3 - p1) > 0.0 && cross(p3 - p1, p0 - p1) > 0.0;
      if (!d02 && !d13) {
        fail("cell " + std::to_string(c) + " is a self-intersecting (inverted) quadrilateral", c);
      }
    }
  }

  // Faces by hashing sorted node pairs; creation order is deterministic (cell order).
  std::vector<Face> raw;
  raw.reserve(in.cell_nodes.size() / 2 + in.boundary_edges.size());
  std::unordered_map<std::uint64_t, int> lookup;
  lookup.reserve(2 * in.cell_nodes.size());
  std::vector<int> raw_cell_faces(in.cell_nodes.size());
  for (int c = 0; c < nc; ++c) {
    const int b = in.cell_offsets[c];
    const int m = in.cell_offsets[c + 1] - b;
    for (int i = 0; i < m; ++i) {
      const int n0 = in.cell_nodes[b + i];
      const int n1 = in.cell_nodes[b + (i + 1) % m];
      const auto [it, fresh] = lookup.try_emplace(edge_key(n0, n1), static_cast<int>(raw.size()));
      if (fresh) {
        raw.push_back(Face{n0, n1, c, -1, -1});
      } else {
        Face& f = raw[it->second];
        if (f.neighbour >= 0) {
          fail("edge " + edge_str(n0, n1) + " is shared by more than two cells (cells " +
                   std::to_string(f.owner) + ", " + std::to_string(f.neighbour) + ", " +
                   std::to_string(c) + "): non-manifold mesh",
               c);
        }
        if (f.n0 == n0) {
          fail("cells " + std::to_string(f.owner) + " and " + std::to_string(c) +
                   " overlap: both traverse edge " + edge_str(n0, n1) + " in the same direction",
               c);
        }
        f.neighbour = c;
      }
      raw_cell_faces[b + i] = it->second;
    }
  }

  // Tags on boundary edges.
  if (in.boundary_edges.size() != in.boundary_edge_tag.size()) {
    fail("boundary_edges has " + std::to_string(in.boundary_edges.size()) +
         " entries but boundary_edge_tag has " + std::to_string(in.boundary_edge_tag.size()));
  }
  const int ntags = static_cast<int>(in.tags.size());
  for (std::size_t e = 0; e < in.boundary_edges.size(); ++e) {
    const auto [a, b] = in.boundary_edges[e];
    const int t = in.boundary_edge_tag[e];
    const std::string where = "boundary edge " + std::to_string(e) + " " + edge_str(a, b);
    if (t < 0 || t >= ntags) {
      fail(where + " has tag index " + std::to_string(t) + "; valid: 0.." +
               std::to_string(ntags - 1),
           -1, static_cast<int>(e));
    }
    if (a < 0 || a >= nn || b < 0 || b >= nn || a == b) {
      fail(where + " has invalid node indices; valid node indices are 0.." + std::to_string(nn - 1),
           -1, static_cast<int>(e));
    }
    const auto it = lookup.find(edge_key(a, b));
    if (it == lookup.end())
      fail(where + " (tag '" + in.tags[t] + "') is not an edge of any cell", -1,
           static_cast<int>(e));
    Face& f = raw[it->second];
    if (f.neighbour >= 0) {
      fail(where + " (tag '" + in.tags[t] + "') is an interior edge between cells " +
               std::to_string(f.owner) + " and " + std::to_string(f.neighbour),
           -1, static_cast<int>(e));
    }
    if (f.tag >= 0) {
      fail(where + " is tagged twice ('" + in.tags[f.tag] + "' and '" + in.tags[t] + "')", -1,
           static_cast<int>(e));
    }
    f.tag = t;
  }

  // Order: interior faces, then boundary faces grouped by tag (stable within a group).
  std::vector<int> count(ntags + 1, 0);
  int n_int = 0;
  for (const Face& f : raw) {
    if (f.neighbour >= 0) {
      ++n_int;
    } else if (f.tag < 0) {
      fail("boundary edge " + edge_str(f.n0, f.n1) + " of cell " + std::to_string(f.owner) +
               " has no boundary tag",
           f.owner);
    } else {
      ++count[f.tag + 1];
    }
  }
  Mesh2D mesh;
  mesh.tag_face_begin.assign(ntags + 1, n_int);
  for (int t = 0; t < ntags; ++t)
    mesh.tag_face_begin[t + 1] = mesh.tag_face_begin[t] + count[t + 1];
  std::vector<int> next(mesh.tag_face_begin.begin(), mesh.tag_face_begin.end() - 1);
  std::vector<int> new_index(raw.size());
  int next_int = 0;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    new_index[k] = raw[k].neighbour >= 0 ? next_int++ : next[raw[k].tag]++;
  }
  mesh.faces.resize(raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) mesh.faces[new_index[k]] = raw[k];
  mesh.cell_faces.resize(raw_cell_faces.size());
  for (std::size_t k = 0; k < raw_cell_faces.size(); ++k) {
    mesh.cell_faces[k] = new_index[raw_cell_faces[k]];
  }
  mesh.n_interior_faces = n_int;
  mesh.nodes = std::move(in.nodes);
  mesh.cell_offsets = std::move(in.cell_offsets);
  mesh.cell_nodes = std::move(in.cell_nodes);
  mesh.tags = std::move(in.tags);
  mesh.update_geometry();
  return mesh;
}

// --- geometry
// -------------------------------------------------------------------------------------

void Mesh2D::update_geometry() {
  const int nc = n_cells();
  cell_area.resize(nc);
  cell_centroid.resize(nc);
  for (int c = 0; c < nc; ++c) {
    const int b = cell_offsets[c];
    const int m = cell_offsets[c + 1] - b;
    const Vec2 p0 = nodes[cell_nodes[b]];
    double a2 = 0.0;
    Vec2 mom = Vec2::Zero();
    for (int i = 1; i + 1 < m; ++i) {
      const Vec2 qi = nodes[cell_nodes[b + i]] - p0;
      const Vec2 qj = nodes[cell_nodes[b + i + 1]] - p0;
      const double w = cross(qi, qj);
      a2 += w;
      mom += (qi + qj) * w;  // q_0 = 0 drops the two edges through p_0
    }
    cell_area[c] = 0.5 * a2;
    cell_centroid[c] = p0 + mom / (3.0 * a2);
  }
  const int nf = n_faces();
  face_normal.resize(nf);
  face_length.resize(nf);
  face_centroid.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const Vec2& a = nodes[faces[f].n0];
    const Vec2 d = nodes[faces[f].n1] - a;
    const double len = d.norm();
    face_length[f] = len;
    face_normal[f] = Vec2(d.y(), -d.x()) / len;
    face_centroid[f] = a + 0.5 * d;
  }
}

void Mesh2D::compute_wall_distance(const std::vector<std::string>& wall_tags) {
  std::vector<std::array<Vec2, 2>> segs;
  for (const std::string& name : wall_tags) {
    const int t = find_tag(name);
    if (t < 0) {
      std::string have;
      for (const std::string& s : tags) have += (have.empty() ? "" : ", ") + s;
      throw std::runtime_error("Mesh2D::compute_wall_distance: unknown wall tag '" + name +
                               "'; the mesh has tags: " + have);
    }
    for (int f = faces_begin(t); f < faces_end(t); ++f) {
      segs.push_back({nodes[faces[f].n0], nodes[faces[f].n1]});
    }
  }
  const SegmentTree tree(std::move(segs));
  wall_distance.resize(n_cells());
  for (int c = 0; c < n_cells(); ++c) wall_distance[c] = tree.nearest(cell_centroid[c]).distance;
}

double Mesh2D::total_area() const {
  double s = 0.0;
  for (double a : cell_area) s += a;
  return s;
}

int Mesh2D::find_tag(const std::string& name) const {
  const auto it = std::find(tags.begin(), tags.end(), name);
  return it == tags.end() ? -1 : static_cast<int>(it - tags.begin());
}

std::uint64_t Mesh2D::hash() const {
  FnvHasher h;
  h.vec(cell_offsets);
  h.vec(cell_nodes);
  std::vector<double> xy;
  xy.reserve(2 * nodes.size());
  for (const Vec2& p : nodes) {
    xy.push_back(p.x());
    xy.push_back(p.y());
  }
  h.vec(xy);
  std::vector<int> ft;
  ft.reserve(4 * faces.size());
  for (const Face& f : faces) ft.insert(ft.end(), {f.n0, f.n1, f.owner, f.neighbour, f.tag});
  h.vec(ft);
  for (const std::string& s : tags) {
    const std::uint64_t n = s.size();
    h.bytes(&n, sizeof n);
    h.bytes(s.data(), s.size());
  }
  return h.h;
}

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  return (closest_point_on_segment(p, a, b) - p).norm();
}

}  // namespace mesh
