#pragma once
/// Quality-guarded smoothing of the free triangle nodes of a mixed mesh.
#include "mesh/mesh2d.hpp"

namespace mesh {

/// Targets of the smoothing (above the acceptance thresholds of mesh/quality.hpp, so that the
/// worst values keep a margin) and the number of sweeps.
struct SmoothParams {
  double min_angle = 30.0;  ///< degrees, triangle minimum angle aimed at
  double max_ratio = 3.0;   ///< neighbour area ratio between cells of the same type
  double max_jump = 2.0;    ///< area ratio across a quadrilateral/triangle face
  int sweeps = 6;           ///< sweeps of Laplacian candidates over all free nodes
  int search_sweeps = 4;    ///< sweeps of a local pattern search at the worst nodes
};

/// Moves the nodes with index >= first_free that belong to triangles only and lie on no boundary
/// edge (an edge of a single cell); every other node stays fixed. Each move raises the local worst
/// value
///   q(v) = min( min_angle(t) / min_angle, max_ratio / ratio(f), max_jump / jump(f) )
/// over the triangles t around v and the faces f of those triangles (ratio and jump as in
/// mesh::assess). A move is made only if every triangle around v keeps a positive area and q(v)
/// does not decrease: the worst of the normalised measures around a node never gets worse (one
/// measure may, while it stays above the worst). Candidates: the centroid of the neighbouring nodes
/// (Laplacian sweeps), then a compass search (8 directions, step halved on failure) at the nodes
/// whose q is below 1. Deterministic (fixed node order). Returns the number of moves made.
int smooth_free_nodes(MeshInput& in, int first_free, const SmoothParams& p = {});

}  // namespace mesh
