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
#include <Eigen/Core>
#include <cstdint>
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

/// Second-order gradients at the centroids of boundary faces (`numerics.boundary_gradient =
/// "quadratic"`), for the viscous flux there. The default face gradient of a boundary face is the
/// owner's cell gradient with its component along d = x_f - x_c replaced by (q_b - q_c)/|d|: that
/// difference is centred half-way between centroid and face, so the face gradient, and the
/// viscous flux through the face, carry an O(h) error, and the boundary cells an O(1) truncation
/// error (docs/numerics-steady.md, section 10). Here the owner cell c gets a quadratic fit that
/// is exact for quadratic fields in the finite-volume sense (k-exact, Barth AIAA 93-0668): its
/// cell value is the cell average,
///   q(x) = qbar_c + g.(x - x_c) + (1/2) (x - x_c)^T H (x - x_c) - (1/2) H : M_c,
/// fitted by weighted least squares (weights 1/|x_k - x_c|^2) to the averages of every cell
/// sharing a node with c, q_j - qbar_c = g.dx_j + (1/2) H : (dx_j dx_j^T + M_j - M_c), and to the
/// point values at the centroids of every boundary face with a node on c (M = second moment of a
/// cell about its centroid per unit area). A field whose boundary values are not data (build())
/// is fitted to the cells alone, those sharing a node with c and the next ring. The face
/// gradient g + H (x_f - x_c) is then exact for quadratics and second-order accurate. It is
/// linear in the data, so it is stored as one coefficient vector per stencil entry:
/// grad_f = sum_k a_k (q_k - qbar_c). A face whose fit is rank-deficient (fewer than 5
/// independent data) keeps the two-point form (available() false).
class BoundaryFaceGradient {
 public:
  /// Stencils and coefficients of every boundary face of `m` for values of `n_fields` fields
  /// (at most 32). `tag_data[t]` says which fields the boundary values of tag t are data for (bit
  /// k: field k; e.g. a no-slip wall knows u and v but extrapolates rho, p and T): a field enters
  /// the fit with the boundary values only if every boundary face of the stencil has data for it,
  /// otherwise it takes the fit to the cell values alone. Empty `tag_data`: every value is data.
  void build(const mesh::Mesh2D& m, int n_fields = 32,
             const std::vector<std::uint32_t>& tag_data = {});
  /// Coefficients after the nodes moved (same topology).
  void update_geometry(const mesh::Mesh2D& m);
  /// Whether boundary face b (= face n_interior_faces + b) has the quadratic gradient (both of
  /// the fits it needs have 5 independent data).
  bool available(int b) const { return m_ok[b] != 0; }
  /// Number of boundary faces without it (rank-deficient fits).
  int n_unavailable() const;
  /// Whether field k of boundary face b is fitted with the boundary values (see build()).
  bool uses_boundary_values(int b, int k) const { return set(b, k) == 0; }
  /// Gradients of K fields at the centroid of boundary face f into g[0..K) (same value layout as
  /// LeastSquaresGradient::compute: qc cell-major, qb per boundary face). Zero when !available.
  void face_gradient(const mesh::Mesh2D& m, int f, int K, const double* qc, const double* qb,
                     mesh::Vec2* g) const;
  /// face_gradient() for every boundary face: out has n_boundary_faces*K entries.
  void compute(const mesh::Mesh2D& m, int K, const double* qc, const double* qb,
               mesh::Vec2* out) const;
  /// d grad_f / d q_c of field k (the owner's value: minus the sum of the coefficients) and
  /// d grad_f / d q_b (the face's own boundary value), for the preconditioner's linearisation.
  const mesh::Vec2& owner_coefficient(int b, int k) const { return m_owner_coef[set(b, k)][b]; }
  mesh::Vec2 self_coefficient(int b, int k) const {
    return set(b, k) == 0 ? m_self_coef[b] : mesh::Vec2::Zero();
  }
  /// Overwrites the cell gradients of the owners of boundary faces with the fit's centroid value.
  void owner_gradients(const mesh::Mesh2D& m, int K, const double* qc, const double* qb,
                       mesh::Vec2* grad) const;

 private:
  /// Coefficient set of field k at face b: 0 = with the boundary values, 1 = cells only.
  int set(int b, int k) const { return (m_use_data[b] >> k) & 1u ? 0 : 1; }
  /// Weighted least-squares fit at the owner of boundary face b into coef / ccoef (face and
  /// centroid gradient coefficients per stencil entry); false when rank-deficient.
  bool fit(const mesh::Mesh2D& m, const std::vector<Eigen::Vector3d>& moments, int b,
           bool with_boundary_values, mesh::Vec2* coef, mesh::Vec2* ccoef) const;
  std::vector<int> m_offsets;  ///< per boundary face: [m_offsets[b], m_offsets[b+1])
  std::vector<int> m_index;    ///< >= 0: cell; < 0: boundary face -(index)-1 (face number)
  /// Per entry: 0 = cell sharing a node with the owner, 1 = boundary face (the fit with the
  /// boundary values), 2 = second-ring cell (the cells-only fit).
  std::vector<char> m_ring;
  std::vector<std::uint32_t> m_data_mask;  ///< per face: fields with data on all its stencil faces
  std::vector<std::uint32_t> m_use_data;   ///< per face: fields fitted with the boundary values
  std::uint32_t m_all_fields = ~0u;
  std::vector<mesh::Vec2> m_coef[2];   ///< face-gradient coefficients, per set
  std::vector<mesh::Vec2> m_ccoef[2];  ///< centroid-gradient coefficients, per set
  std::vector<mesh::Vec2> m_owner_coef[2];
  std::vector<mesh::Vec2> m_self_coef;
  std::vector<char> m_ok;
  /// Per face: the first boundary face of its owner (the owner's faces share one stencil, so
  /// owner_gradients() writes each cell once).
  std::vector<char> m_owner_first;
  bool m_built = false;
};

}  // namespace flow
