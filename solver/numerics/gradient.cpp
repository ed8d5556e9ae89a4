#include "solver/numerics/gradient.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace flow {

void LeastSquaresGradient::build_least_squares(const mesh::Mesh2D& m, int c, bool weighted) {
  const mesh::Vec2& xc = m.cell_centroid[c];
  double a = 0.0, b = 0.0, d = 0.0, scale = 0.0;
  const auto accumulate = [&](const mesh::Vec2& xn) {
    const mesh::Vec2 dx = xn - xc;
    const double w = weighted ? 1.0 / dx.squaredNorm() : 1.0;
    a += w * dx[0] * dx[0];
    b += w * dx[0] * dx[1];
    d += w * dx[1] * dx[1];
    scale = std::max(scale, w * dx.squaredNorm());
    return mesh::Vec2(w * dx);
  };
  for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
    const int f = m.cell_faces[s];
    const mesh::Face& fc = m.faces[f];
    m_coef[s] =
        accumulate(fc.neighbour < 0 ? m.face_centroid[f]
                                    : m.cell_centroid[fc.owner == c ? fc.neighbour : fc.owner]);
  }
  for (int s = m_ext_offsets[c]; s < m_ext_offsets[c + 1]; ++s)
    m_ext_coef[s] = accumulate(m.cell_centroid[m_ext_cells[s]]);
  const double det = a * d - b * b;
  if (!(det > 1e-12 * scale * scale))
    throw std::runtime_error("least-squares gradient: singular normal matrix at cell " +
                             std::to_string(c) + " (collinear neighbour directions)");
  const double ia = d / det, ib = -b / det, id = a / det;
  for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
    const mesh::Vec2 v = m_coef[s];
    m_coef[s] = mesh::Vec2(ia * v[0] + ib * v[1], ib * v[0] + id * v[1]);
  }
  for (int s = m_ext_offsets[c]; s < m_ext_offsets[c + 1]; ++s) {
    const mesh::Vec2 v = m_ext_coef[s];
    m_ext_coef[s] = mesh::Vec2(ia * v[0] + ib * v[1], ib * v[0] + id * v[1]);
  }
}

bool LeastSquaresGradient::least_squares_cell(const mesh::Mesh2D& m, int c) const {
  if (m_kind == GradientKind::green_gauss) return false;
  return m_kind != GradientKind::hybrid || m.cell_offsets[c + 1] - m.cell_offsets[c] != 4;
}

void LeastSquaresGradient::build_extended_stencil(const mesh::Mesh2D& m) {
  const int nc = m.n_cells();
  m_ext_offsets.assign(nc + 1, 0);
  m_ext_cells.clear();
  if (m_stencil == GradientStencil::face || m_kind == GradientKind::green_gauss) {
    m_ext_coef.clear();
    return;
  }
  // Cells of every node (CSR), in increasing cell order.
  const int nn = m.n_nodes();
  std::vector<int> node_offsets(nn + 1, 0), node_cells;
  for (int v : m.cell_nodes) ++node_offsets[v + 1];
  for (int v = 0; v < nn; ++v) node_offsets[v + 1] += node_offsets[v];
  node_cells.resize(m.cell_nodes.size());
  std::vector<int> fill(node_offsets.begin(), node_offsets.end() - 1);
  for (int c = 0; c < nc; ++c)
    for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s)
      node_cells[fill[m.cell_nodes[s]]++] = c;
  std::vector<int> cand;
  for (int c = 0; c < nc; ++c) {
    if (least_squares_cell(m, c)) {
      cand.clear();
      for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
        const int v = m.cell_nodes[s];
        cand.insert(cand.end(), node_cells.begin() + node_offsets[v],
                    node_cells.begin() + node_offsets[v + 1]);
      }
      std::sort(cand.begin(), cand.end());
      cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
      for (int j : cand) {
        if (j == c) continue;
        bool face_neighbour = false;
        for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
          const mesh::Face& fc = m.faces[m.cell_faces[s]];
          if (fc.neighbour >= 0 && (fc.owner == j || fc.neighbour == j)) face_neighbour = true;
        }
        if (!face_neighbour) m_ext_cells.push_back(j);
      }
    }
    m_ext_offsets[c + 1] = static_cast<int>(m_ext_cells.size());
  }
  m_ext_coef.assign(m_ext_cells.size(), mesh::Vec2::Zero());
}

void LeastSquaresGradient::build(const mesh::Mesh2D& m, GradientKind kind,
                                 GradientStencil stencil) {
  m_kind = kind;
  m_stencil = stencil;
  build_extended_stencil(m);
  m_built = true;
  update_geometry(m);
}

void LeastSquaresGradient::update_geometry(const mesh::Mesh2D& m) {
  if (!m_built) throw std::logic_error("LeastSquaresGradient::update_geometry before build()");
  const int nc = m.n_cells();
  m_coef.assign(m.cell_faces.size(), mesh::Vec2::Zero());
  for (int c = 0; c < nc; ++c) {
    if (least_squares_cell(m, c)) {
      build_least_squares(m, c, m_kind != GradientKind::least_squares);
      continue;
    }
    // grad q_c = (1/A_c) sum_f q_f n_f |f| with q_f = q_c + w_f (q_n - q_c); sum_f n_f |f| = 0
    // for a closed cell leaves c_f = w_f n_f |f| / A_c (n_f out of c). w_f = d_c / (d_c + d_n)
    // (distances of the two centroids to the face centroid); 1 on boundary faces, whose value
    // is given at the face centroid.
    const mesh::Vec2& xc = m.cell_centroid[c];
    for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
      const int f = m.cell_faces[s];
      const mesh::Face& fc = m.faces[f];
      double w = 1.0;
      if (fc.neighbour >= 0) {
        const double dc = (m.face_centroid[f] - xc).norm();
        const double dn =
            (m.face_centroid[f] - m.cell_centroid[fc.owner == c ? fc.neighbour : fc.owner]).norm();
        w = dc / (dc + dn);
      }
      const double sign = fc.owner == c ? 1.0 : -1.0;
      m_coef[s] = (sign * w * m.face_length[f] / m.cell_area[c]) * m.face_normal[f];
    }
  }
}

void LeastSquaresGradient::compute(const mesh::Mesh2D& m, int K, const double* qc, const double* qb,
                                   mesh::Vec2* grad) const {
  const int nc = m.n_cells();
  const int nif = m.n_interior_faces;
  const auto cell = [&](int j) { return qc + static_cast<std::size_t>(j) * K; };
  const auto boundary = [&](int f) { return qb + static_cast<std::size_t>(f - nif) * K; };
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c)
    cell_gradient(m, c, K, cell(c), cell, boundary, grad + static_cast<std::size_t>(c) * K);
}

}  // namespace flow
