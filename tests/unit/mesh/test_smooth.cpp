// Quality-guarded smoothing of free triangle nodes: fixed nodes and quad nodes stay put, no
// measure gets worse, a distorted triangulation improves.
#include <gtest/gtest.h>

#include <cmath>

#include "mesh/quality.hpp"
#include "mesh/smooth.hpp"

namespace {

/// A row of quads (height 1 / n) under a triangulated n x n grid, all on x in [0, 1]. Node order:
/// the boundary and quad nodes first, then the interior triangle nodes (returned in first_free),
/// which are displaced by a deterministic pattern.
mesh::MeshInput sample(int n, int& first_free) {
  mesh::MeshInput in;
  std::vector<int> id((n + 1) * (n + 2), -1);
  auto at = [&](int i, int j) -> int& { return id[j * (n + 1) + i]; };  // j = 0: y = 0
  auto interior = [&](int i, int j) { return i > 0 && i < n && j > 1 && j < n + 1; };
  for (int pass = 0; pass < 2; ++pass) {
    for (int j = 0; j <= n + 1; ++j) {
      for (int i = 0; i <= n; ++i) {
        if (interior(i, j) != (pass == 1)) continue;
        if (pass == 1 && first_free < 0) first_free = static_cast<int>(in.nodes.size());
        const double x = static_cast<double>(i) / n, y = static_cast<double>(j) / n;
        const double d = interior(i, j) ? 0.35 / n : 0.0;
        at(i, j) = static_cast<int>(in.nodes.size());
        in.nodes.emplace_back(x + d * std::sin(7.0 * i + 3.0 * j), y + d * std::cos(5.0 * i * j));
      }
    }
    if (pass == 0) first_free = -1;
  }
  for (int i = 0; i < n; ++i) in.add_cell({at(i, 0), at(i + 1, 0), at(i + 1, 1), at(i, 1)});
  for (int j = 1; j <= n; ++j) {
    for (int i = 0; i < n; ++i) {
      in.add_cell({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      in.add_cell({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  const int t = in.tag_index("boundary");
  for (int i = 0; i < n; ++i) {
    in.add_boundary_edge(at(i, 0), at(i + 1, 0), t);
    in.add_boundary_edge(at(i, n + 1), at(i + 1, n + 1), t);
  }
  for (int j = 0; j <= n; ++j) {
    in.add_boundary_edge(at(0, j), at(0, j + 1), t);
    in.add_boundary_edge(at(n, j), at(n, j + 1), t);
  }
  return in;
}

}  // namespace

TEST(SmoothFreeNodes, ImprovesAndKeepsFixedNodes) {
  int first_free = -1;
  mesh::MeshInput in = sample(8, first_free);
  ASSERT_GT(first_free, 0);
  const auto before = mesh::assess(mesh::Mesh2D::build(mesh::MeshInput(in)), {});
  const std::vector<mesh::Vec2> nodes0 = in.nodes;
  const int moves = mesh::smooth_free_nodes(in, first_free);
  EXPECT_GT(moves, 0);
  for (int v = 0; v < first_free; ++v) EXPECT_EQ(in.nodes[v], nodes0[v]) << v;
  const mesh::Mesh2D m = mesh::Mesh2D::build(std::move(in));
  EXPECT_TRUE(mesh::check_mesh(m).empty());
  const auto after = mesh::assess(m, {});
  EXPECT_TRUE(after.all_positive);
  EXPECT_GT(after.tri_min_angle, before.tri_min_angle + 5.0);
  EXPECT_LE(after.max_area_ratio_away_layer, before.max_area_ratio_away_layer);
  EXPECT_LE(after.max_layer_jump, before.max_layer_jump);
  EXPECT_TRUE(mesh::violations(after).empty());
}

TEST(SmoothFreeNodes, QuadAndBoundaryNodesAreNotMoved) {
  int first_free = -1;
  mesh::MeshInput in = sample(4, first_free);
  // Every node offered: only interior nodes of triangles alone may move.
  const std::vector<mesh::Vec2> nodes0 = in.nodes;
  EXPECT_GT(mesh::smooth_free_nodes(in, 0), 0);
  for (int c = 0; c + 1 < static_cast<int>(in.cell_offsets.size()); ++c) {
    if (in.cell_offsets[c + 1] - in.cell_offsets[c] != 4) continue;
    for (int k = in.cell_offsets[c]; k < in.cell_offsets[c + 1]; ++k) {
      EXPECT_EQ(in.nodes[in.cell_nodes[k]], nodes0[in.cell_nodes[k]]);
    }
  }
  for (const auto& e : in.boundary_edges) {
    EXPECT_EQ(in.nodes[e[0]], nodes0[e[0]]);
    EXPECT_EQ(in.nodes[e[1]], nodes0[e[1]]);
  }
  EXPECT_TRUE(mesh::check_mesh(mesh::Mesh2D::build(std::move(in))).empty());
}
