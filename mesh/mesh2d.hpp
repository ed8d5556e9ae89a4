#pragma once
/// Unstructured 2D hybrid mesh (triangles and quadrilaterals) for the cell-centred finite-volume
/// solver.
///
/// Construction: fill `nodes`, `cell_offsets`/`cell_nodes` (counter-clockwise node lists) and
/// the tagged boundary edges in a `MeshInput`, then call `Mesh2D::build()`. It orients cells
/// counter-clockwise, builds faces with owner/neighbour, checks that every boundary edge of
/// the cell complex carries exactly one tag, and computes the geometry. `update_geometry()`
/// recomputes areas, centroids, normals and lengths after the nodes moved (ALE); the
/// connectivity never changes.
///
/// Face order: all interior faces first, then boundary faces grouped by tag (tag 0 first),
/// so `faces_of_tag(t)` is a contiguous range. Normals point from owner to neighbour (out of
/// the domain on boundary faces). Units: chord lengths.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace mesh {

using Vec2 = Eigen::Vector2d;

enum class CellType : std::uint8_t { tri = 3, quad = 4 };

/// Raw input to Mesh2D::build.
struct MeshInput {
  std::vector<Vec2> nodes;
  std::vector<int> cell_offsets{0};  ///< size ncells + 1 (CSR)
  std::vector<int> cell_nodes;       ///< 3 or 4 node indices per cell
  /// Boundary edges (node pairs, any orientation) and their tag index into `tags`.
  std::vector<std::array<int, 2>> boundary_edges;
  std::vector<int> boundary_edge_tag;
  std::vector<std::string> tags;  ///< boundary tag names, e.g. "wall", "farfield", "channel_fore"

  void add_cell(std::initializer_list<int> n);
  void add_boundary_edge(int a, int b, int tag);
  int tag_index(const std::string& name);  ///< finds or appends the tag
};

struct Face {
  int n0 = -1, n1 = -1;  ///< nodes; the owner lies to the left of n0 -> n1
  int owner = -1;        ///< cell index
  int neighbour = -1;    ///< cell index, or -1 on a boundary face
  int tag = -1;          ///< boundary tag index, -1 for interior faces
};

/// Error thrown by Mesh2D::build. `cell` and `boundary_edge` locate the problem in the
/// MeshInput (-1 when not applicable) so that readers can map it back to a file line.
class BuildError : public std::runtime_error {
 public:
  BuildError(const std::string& what, int cell_index, int boundary_edge_index)
      : std::runtime_error(what), cell(cell_index), boundary_edge(boundary_edge_index) {}
  int cell = -1;           ///< index of the offending cell in MeshInput, or -1
  int boundary_edge = -1;  ///< index into MeshInput::boundary_edges, or -1
};

class Mesh2D {
 public:
  /// Build connectivity and geometry. Throws std::runtime_error naming the problem (cell or edge
  /// index) for: bad node indices, zero-area/inverted cells, an edge shared by more than two cells,
  /// a boundary edge without a tag, a tagged edge that is not on the boundary. The exception is a
  /// BuildError (derived from std::runtime_error).
  static Mesh2D build(MeshInput in);

  // --- topology (fixed) -----------------------------------------------------------------------
  std::vector<Vec2> nodes;
  std::vector<int> cell_offsets;
  std::vector<int> cell_nodes;  ///< counter-clockwise
  std::vector<Face> faces;
  std::vector<std::string> tags;
  std::vector<int> tag_face_begin;  ///< size ntags + 1; faces of tag t: [begin[t], begin[t+1])
  int n_interior_faces = 0;
  /// Cell -> faces (CSR, same offsets as cell_nodes: face i of cell c joins nodes i and i+1).
  std::vector<int> cell_faces;

  // --- geometry (recomputed by update_geometry) -------------------------------------------------
  std::vector<double> cell_area;
  std::vector<Vec2> cell_centroid;
  std::vector<Vec2> face_normal;  ///< unit, owner -> neighbour
  std::vector<double> face_length;
  std::vector<Vec2> face_centroid;
  /// Distance from each cell centroid to the nearest wall face (segment); set by
  /// `compute_wall_distance` (empty until then).
  std::vector<double> wall_distance;

  int n_cells() const { return static_cast<int>(cell_offsets.size()) - 1; }
  int n_faces() const { return static_cast<int>(faces.size()); }
  int n_nodes() const { return static_cast<int>(nodes.size()); }
  int n_tags() const { return static_cast<int>(tags.size()); }
  int cell_size(int c) const { return cell_offsets[c + 1] - cell_offsets[c]; }
  CellType cell_type(int c) const { return cell_size(c) == 3 ? CellType::tri : CellType::quad; }
  /// Tag index by name, or -1.
  int find_tag(const std::string& name) const;
  int faces_begin(int tag) const { return tag_face_begin[tag]; }
  int faces_end(int tag) const { return tag_face_begin[tag + 1]; }

  /// Recompute all geometry from `nodes` (after mesh motion). Arithmetic relative to each
  /// cell's first node so that small cells far from the origin keep their digits.
  void update_geometry();

  /// Exact distance from every cell centroid to the nearest face whose tag is in `wall_tags`
  /// (point-to-segment, so corners give the corner distance). AABB-tree accelerated.
  void compute_wall_distance(const std::vector<std::string>& wall_tags);

  /// Total area of all cells.
  double total_area() const;
  /// A hash of the topology and node coordinates (for checkpoints): FNV-1a over the raw bytes.
  std::uint64_t hash() const;
};

/// Point-to-segment distance.
double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b);

/// A key for the undirected edge between nodes a and b (the same for (a, b) and (b, a)).
std::uint64_t edge_key(int a, int b);

}  // namespace mesh
