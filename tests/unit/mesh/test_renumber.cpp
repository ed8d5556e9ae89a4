#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "mesh/gmsh_io.hpp"
#include "mesh/renumber.hpp"
#include "mesh/structured.hpp"

namespace {

// A structured mesh with its cells shuffled (fixed seed): a worst case for locality.
mesh::Mesh2D shuffled_rectangle() {
  mesh::RectangleSpec spec;
  spec.nx = 40;
  spec.ny = 30;
  spec.pattern = mesh::CellPattern::mixed;
  const mesh::Mesh2D m = mesh::rectangle(spec);
  std::vector<int> order(m.n_cells());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 gen(7);
  std::shuffle(order.begin(), order.end(), gen);
  return mesh::renumber_cells(m, order);
}

TEST(Renumber, RcmIsAPermutationAndShrinksTheSpread) {
  const mesh::Mesh2D m = shuffled_rectangle();
  const std::vector<int> order = mesh::reverse_cuthill_mckee(m);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < m.n_cells(); ++i) ASSERT_EQ(sorted[i], i);
  const mesh::Mesh2D r = mesh::renumber_cells(m, order);
  // Random order: mean |owner - neighbour| ~ n/3 = 800 (2,400 cells); RCM on a 40 x 60 band:
  // about the band width (~ 60). Bound: 20x smaller.
  EXPECT_LT(mesh::adjacency_spread(r) * 20, mesh::adjacency_spread(m));
  EXPECT_EQ(mesh::reverse_cuthill_mckee(m), order);  // deterministic
}

TEST(Renumber, KeepsGeometryTagsAndTheBoundaryFaceSequence) {
  const mesh::Mesh2D m = shuffled_rectangle();
  const std::vector<int> order = mesh::reverse_cuthill_mckee(m);
  const mesh::Mesh2D r = mesh::renumber_cells(m, order);
  ASSERT_EQ(r.n_cells(), m.n_cells());
  ASSERT_EQ(r.n_faces(), m.n_faces());
  ASSERT_EQ(r.n_interior_faces, m.n_interior_faces);
  EXPECT_EQ(r.tags, m.tags);
  EXPECT_EQ(r.tag_face_begin, m.tag_face_begin);
  EXPECT_EQ(r.nodes, m.nodes);
  for (int c = 0; c < r.n_cells(); ++c) {
    EXPECT_EQ(r.cell_area[c], m.cell_area[order[c]]);
    EXPECT_EQ(r.cell_centroid[c], m.cell_centroid[order[c]]);
  }
  // Boundary faces: the same node pairs in the same sequence, owned by the renumbered owner.
  std::vector<int> new_of(m.n_cells());
  for (int c = 0; c < r.n_cells(); ++c) new_of[order[c]] = c;
  for (int f = m.n_interior_faces; f < m.n_faces(); ++f) {
    EXPECT_EQ(r.faces[f].n0, m.faces[f].n0);
    EXPECT_EQ(r.faces[f].n1, m.faces[f].n1);
    EXPECT_EQ(r.faces[f].tag, m.faces[f].tag);
    EXPECT_EQ(r.faces[f].owner, new_of[m.faces[f].owner]);
    EXPECT_EQ(r.face_normal[f], m.face_normal[f]);
  }
  // cell_faces stays consistent with the faces.
  for (int c = 0; c < r.n_cells(); ++c)
    for (int s = r.cell_offsets[c]; s < r.cell_offsets[c + 1]; ++s) {
      const mesh::Face& fc = r.faces[r.cell_faces[s]];
      EXPECT_TRUE(fc.owner == c || fc.neighbour == c);
    }
}

TEST(Renumber, RejectsAnOrderThatIsNotAPermutation) {
  const mesh::Mesh2D m = shuffled_rectangle();
  std::vector<int> order(m.n_cells(), 0);
  EXPECT_THROW(mesh::renumber_cells(m, order), std::invalid_argument);
  order.resize(3);
  EXPECT_THROW(mesh::renumber_cells(m, order), std::invalid_argument);
}

TEST(Renumber, PeerMeshBecomesLocal) {
  const mesh::Mesh2D m = mesh::read_gmsh(BLEEDFOIL_SHARED_DIR "/data/peer/naca4412_small_2d.msh");
  const mesh::Mesh2D r = mesh::renumber_cells(m, mesh::reverse_cuthill_mckee(m));
  const auto cross_half = [](const mesh::Mesh2D& x) {
    int n = 0;
    const int h = x.n_cells() / 2;
    for (int f = 0; f < x.n_interior_faces; ++f)
      n += (x.faces[f].owner < h) != (x.faces[f].neighbour < h);
    return n;
  };
  // File order: 5,754 interior faces join the two halves of the cell range (the two threads'
  // blocks); RCM order: one BFS level, a few hundred.
  EXPECT_GT(cross_half(m), 5000);
  EXPECT_LT(cross_half(r), 600);
  EXPECT_LT(mesh::adjacency_spread(r) * 10, mesh::adjacency_spread(m));
}

}  // namespace
