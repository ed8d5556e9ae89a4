#pragma once
/// Cell renumbering for memory locality: the reverse Cuthill–McKee order of the cell adjacency
/// (cells sharing a face), so that the cells a face or a gradient stencil touches lie close in
/// memory and each OpenMP thread's contiguous block of cells and faces touches few cells of the
/// other blocks.
///
/// Measured on the OpenFOAM peer's mesh (naca4412_small_2d.msh, 20,756 cells, Gmsh file order):
/// 5,754 interior faces joined the two halves of the cell range before, and the second-order
/// residual took 5.05 ms on one thread and 4.05 ms on two (1.25x); in RCM order it takes 4.63 and
/// 2.46 ms (1.88x) (docs/performance.md, "Cost model").
///
/// The renumbered mesh keeps the nodes, the tags and the order of the boundary faces within each
/// tag (so surface outputs list the wall faces in the same sequence); interior faces follow the
/// new cell order (Mesh2D::build's creation order).
#include <vector>

#include "mesh/mesh2d.hpp"

namespace mesh {

/// The reverse Cuthill–McKee order: order[new_index] = old cell index. Deterministic (each
/// component starts from a pseudo-peripheral cell found by repeated breadth-first search from
/// its lowest-numbered cell; neighbours are queued by increasing degree, then index).
std::vector<int> reverse_cuthill_mckee(const Mesh2D& m);

/// The mesh with its cells in `order` (order[new] = old; a permutation of 0..n_cells-1, else
/// std::invalid_argument). Geometry is recomputed; wall distances are not carried (compute
/// them on the result).
Mesh2D renumber_cells(const Mesh2D& m, const std::vector<int>& order);

/// Sum over interior faces of |owner - neighbour| (the matrix bandwidth measure; smaller is
/// more local).
long long adjacency_spread(const Mesh2D& m);

}  // namespace mesh
