#pragma once
/// Cell gradients on a cell-centred unstructured mesh: least squares (below), Green-Gauss
/// (c_j = w_j n_j |f_j| / A_i with distance weights w_j, exact on tensor-product quads only) or
/// the hybrid of the two (Green-Gauss on quadrilaterals, weighted least squares elsewhere).
///
/// For cell i with stencil cells j and boundary faces (which contribute their face centroid and
/// the boundary value), d_j = x_j - x_i and weights w_j = 1/|d_j|^2 (weighted) or 1 (plain):
///   M_i = sum_j w_j d_j d_j^T,   grad q_i = M_i^{-1} sum_j w_j d_j (q_j - q_i).
/// The 2x2 normal matrices are inverted once per geometry update and folded into one
/// coefficient vector per cell face, c_j = M_i^{-1} w_j d_j, so an evaluation is
/// grad q_i = sum_j c_j (q_j - q_i). Exact for linear fields (Blazek, Computational Fluid
/// Dynamics, 3rd ed., sec. 5.3.4; Mavriplis, AIAA 2003-3986).
///
/// Stencil (GradientStencil): `face` uses the face neighbours only; `vertex` adds every cell that
/// shares a node with i but no face ("extended" cells, stored in their own CSR after the face
/// slots). The face-neighbour stencil of a triangle has 3 cells for 2 unknowns, and on the
/// generated airfoil meshes it makes the unlimited second-order upwind scheme linearly unstable
/// in a few triangles: the linearised entropy (density) advection operator has eigenvalues with
/// Re > 0, localized at single cells, and a density hole grows there until the run fails (found
/// at cell 6291 of the level-0 bleed mesh, growth x2.3 per 5 steps). With the vertex stencil
/// that operator has no such eigenvalue (tests/verification/test_entropy_stability.cpp).
#include <vector>

#include "mesh/mesh2d.hpp"
#include "solver/numerics/flow_config.hpp"

namespace flow {

class LeastSquaresGradient {
 public:
  /// Builds the stencil of mesh `m` and the coefficients from its current geometry. Throws
  /// std::runtime_error naming the cell if its normal matrix is singular (collinear neighbours).
  void build(const mesh::Mesh2D& m, GradientKind kind,
             GradientStencil stencil = GradientStencil::vertex);
  /// Recomputes the coefficients after the nodes of the mesh of the last build() moved (same
  /// topology, same stencil). Throws as build().
  void update_geometry(const mesh::Mesh2D& m);

  /// Gradients of K fields. `qc` holds n_cells*K cell values (cell-major), `qb` holds
  /// n_boundary_faces*K values at the boundary face centroids (boundary face b = face
  /// n_interior_faces + b). Output `grad` has n_cells*K entries (cell-major). OpenMP over cells;
  /// each cell sums in its cell_faces order (deterministic).
  void compute(const mesh::Mesh2D& m, int K, const double* qc, const double* qb,
               mesh::Vec2* grad) const;

  /// Gradients of K fields at cell c into g[0..K): q0 = the values of c, cell(j) the values of
  /// cell j, boundary(f) those at the centroid of boundary face f (each a const double* to K
  /// values). Sums over the face slots in cell_faces order, then the extended cells: compute()
  /// is this for every cell.
  template <class CellValues, class BoundaryValues>
  void cell_gradient(const mesh::Mesh2D& m, int c, int K, const double* q0, CellValues&& cell,
                     BoundaryValues&& boundary, mesh::Vec2* g) const {
    for (int k = 0; k < K; ++k) g[k].setZero();
    for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
      const int f = m.cell_faces[s];
      const mesh::Face& fc = m.faces[f];
      const double* qn =
          fc.neighbour < 0 ? boundary(f) : cell(fc.owner == c ? fc.neighbour : fc.owner);
      const mesh::Vec2& cf = m_coef[s];
      for (int k = 0; k < K; ++k) g[k] += cf * (qn[k] - q0[k]);
    }
    for (int s = m_ext_offsets[c]; s < m_ext_offsets[c + 1]; ++s) {
      const double* qn = cell(m_ext_cells[s]);
      const mesh::Vec2& cf = m_ext_coef[s];
      for (int k = 0; k < K; ++k) g[k] += cf * (qn[k] - q0[k]);
    }
  }

  /// Coefficient c_j of every cell-face slot (same CSR as mesh.cell_faces).
  const std::vector<mesh::Vec2>& coefficients() const { return m_coef; }
  /// Extended (vertex-only) stencil cells of cell c: [extended_offsets()[c],
  /// extended_offsets()[c + 1]) index extended_cells() and extended_coefficients(); empty for the
  /// face stencil and for Green-Gauss cells.
  const std::vector<int>& extended_offsets() const { return m_ext_offsets; }
  const std::vector<int>& extended_cells() const { return m_ext_cells; }
  const std::vector<mesh::Vec2>& extended_coefficients() const { return m_ext_coef; }

 private:
  /// Least-squares coefficients of cell c (weights 1/|d|^2 or 1), face slots and the extended
  /// cells m_ext_cells[m_ext_offsets[c]..m_ext_offsets[c+1]).
  void build_least_squares(const mesh::Mesh2D& m, int c, bool weighted);
  /// Vertex-only neighbours of every cell (sorted), or an empty stencil for every cell.
  void build_extended_stencil(const mesh::Mesh2D& m);
  /// Whether cell c uses least squares (not Green-Gauss) with the kind of the last build().
  bool least_squares_cell(const mesh::Mesh2D& m, int c) const;
  std::vector<mesh::Vec2> m_coef;
  std::vector<int> m_ext_offsets;
  std::vector<int> m_ext_cells;
  std::vector<mesh::Vec2> m_ext_coef;
  GradientKind m_kind = GradientKind::weighted_least_squares;
  GradientStencil m_stencil = GradientStencil::vertex;
  bool m_built = false;
};

}  // namespace flow
