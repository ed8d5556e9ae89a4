#pragma once
/// Cell gradients on a cell-centred unstructured mesh: least squares (below), Green-Gauss
/// (c_j = w_j n_j |f_j| / A_i with distance weights w_j, exact on tensor-product quads only) or
/// the hybrid of the two (Green-Gauss on quadrilaterals, weighted least squares elsewhere).
///
/// For cell i with face neighbours j (boundary faces contribute their face centroid and the
/// boundary value), d_j = x_j - x_i and weights w_j = 1/|d_j|^2 (weighted) or 1 (plain):
///   M_i = sum_j w_j d_j d_j^T,   grad q_i = M_i^{-1} sum_j w_j d_j (q_j - q_i).
/// The 2x2 normal matrices are inverted once per geometry update and folded into one
/// coefficient vector per cell face, c_j = M_i^{-1} w_j d_j, so an evaluation is
/// grad q_i = sum_j c_j (q_j - q_i). Exact for linear fields (Blazek, Computational Fluid
/// Dynamics, 3rd ed., sec. 5.3.4; Mavriplis, AIAA 2003-3986).
#include <vector>

#include "mesh/mesh2d.hpp"
#include "solver/numerics/flow_config.hpp"

namespace flow {

class LeastSquaresGradient {
 public:
  /// Precomputes the coefficients from the current mesh geometry. Throws std::runtime_error
  /// naming the cell if its normal matrix is singular (collinear neighbours).
  void build(const mesh::Mesh2D& m, GradientKind kind);

  /// Gradients of K fields. `qc` holds n_cells*K cell values (cell-major), `qb` holds
  /// n_boundary_faces*K values at the boundary face centroids (boundary face b = face
  /// n_interior_faces + b). Output `grad` has n_cells*K entries (cell-major). OpenMP over cells;
  /// each cell sums in its cell_faces order (deterministic).
  void compute(const mesh::Mesh2D& m, int K, const double* qc, const double* qb,
               mesh::Vec2* grad) const;

  /// Coefficient c_j of every cell-face slot (same CSR as mesh.cell_faces).
  const std::vector<mesh::Vec2>& coefficients() const { return m_coef; }

 private:
  /// Least-squares coefficients of cell c (weights 1/|d|^2 or 1).
  void build_least_squares(const mesh::Mesh2D& m, int c, bool weighted);
  std::vector<mesh::Vec2> m_coef;
};

}  // namespace flow
