#include "solver/numerics/gradient.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flow {

void LeastSquaresGradient::build_least_squares(const mesh::Mesh2D& m, int c, bool weighted) {
  const mesh::Vec2& xc = m.cell_centroid[c];
  double a = 0.0, b = 0.0, d = 0.0, scale = 0.0;
  for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
    const int f = m.cell_faces[s];
    const mesh::Face& fc = m.faces[f];
    const mesh::Vec2 xn = fc.neighbour < 0
                              ? m.face_centroid[f]
                              : m.cell_centroid[fc.owner == c ? fc.neighbour : fc.owner];
    const mesh::Vec2 dx = xn - xc;
    const double w = weighted ? 1.0 / dx.squaredNorm() : 1.0;
    a += w * dx[0] * dx[0];
    b += w * dx[0] * dx[1];
    d += w * dx[1] * dx[1];
    scale = std::max(scale, w * dx.squaredNorm());
    m_coef[s] = w * dx;
  }
  const double det = a * d - b * b;
  if (!(det > 1e-12 * scale * scale))
    throw std::runtime_error("least-squares gradient: singular normal matrix at cell " +
                             std::to_string(c) + " (collinear neighbour directions)");
  const double ia = d / det, ib = -b / det, id = a / det;
  for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
    const mesh::Vec2 v = m_coef[s];
    m_coef[s] = mesh::Vec2(ia * v[0] + ib * v[1], ib * v[0] + id * v[1]);
  }
}

void LeastSquaresGradient::build(const mesh::Mesh2D& m, GradientKind kind) {
  const int nc = m.n_cells();
  m_coef.assign(m.cell_faces.size(), mesh::Vec2::Zero());
  if (kind == GradientKind::green_gauss || kind == GradientKind::hybrid) {
    // grad q_c = (1/A_c) sum_f q_f n_f |f| with q_f = q_c + w_f (q_n - q_c); sum_f n_f |f| = 0
    // for a closed cell leaves c_f = w_f n_f |f| / A_c (n_f out of c). w_f = d_c / (d_c + d_n)
    // (distances of the two centroids to the face centroid); 1 on boundary faces, whose value
    // is given at the face centroid.
    for (int c = 0; c < nc; ++c) {
      if (kind == GradientKind::hybrid && m.cell_offsets[c + 1] - m.cell_offsets[c] != 4) {
        build_least_squares(m, c, true);
        continue;
      }
      const mesh::Vec2& xc = m.cell_centroid[c];
      for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
        const int f = m.cell_faces[s];
        const mesh::Face& fc = m.faces[f];
        double w = 1.0;
        if (fc.neighbour >= 0) {
          const double dc = (m.face_centroid[f] - xc).norm();
          const double dn =
              (m.face_centroid[f] - m.cell_centroid[fc.owner == c ? fc.neighbour : fc.owner])
                  .norm();
          w = dc / (dc + dn);
        }
        const double sign = fc.owner == c ? 1.0 : -1.0;
        m_coef[s] = (sign * w * m.face_length[f] / m.cell_area[c]) * m.face_normal[f];
      }
    }
    return;
  }
  for (int c = 0; c < nc; ++c)
    build_least_squares(m, c, kind == GradientKind::weighted_least_squares);
}

void LeastSquaresGradient::compute(const mesh::Mesh2D& m, int K, const double* qc, const double* qb,
                                   mesh::Vec2* grad) const {
  const int nc = m.n_cells();
  const int nif = m.n_interior_faces;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    mesh::Vec2* g = grad + static_cast<std::size_t>(c) * K;
    const double* q0 = qc + static_cast<std::size_t>(c) * K;
    for (int k = 0; k < K; ++k) g[k].setZero();
    for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
      const int f = m.cell_faces[s];
      const mesh::Face& fc = m.faces[f];
      const double* qn =
          fc.neighbour < 0
              ? qb + static_cast<std::size_t>(f - nif) * K
              : qc + static_cast<std::size_t>(fc.owner == c ? fc.neighbour : fc.owner) * K;
      const mesh::Vec2& cf = m_coef[s];
      for (int k = 0; k < K; ++k) g[k] += cf * (qn[k] - q0[k]);
    }
  }
}

}  // namespace flow
