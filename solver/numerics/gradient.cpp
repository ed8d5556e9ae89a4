#include "solver/numerics/gradient.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace flow {

namespace {

/// Cells of every node of m as CSR (offsets, cells), each node's cells in increasing order.
void cells_of_nodes(const mesh::Mesh2D& m, std::vector<int>& offsets, std::vector<int>& cells) {
  const int nn = m.n_nodes(), nc = m.n_cells();
  offsets.assign(nn + 1, 0);
  for (int v : m.cell_nodes) ++offsets[v + 1];
  for (int v = 0; v < nn; ++v) offsets[v + 1] += offsets[v];
  cells.resize(m.cell_nodes.size());
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (int c = 0; c < nc; ++c)
    for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s)
      cells[fill[m.cell_nodes[s]]++] = c;
}

}  // namespace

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
  std::vector<int> node_offsets, node_cells;
  cells_of_nodes(m, node_offsets, node_cells);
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

namespace {

/// Second moments about the centroid per unit area (xx, xy, yy) of every cell (fan triangles).
std::vector<Eigen::Vector3d> cell_moments(const mesh::Mesh2D& m) {
  std::vector<Eigen::Vector3d> out(m.n_cells(), Eigen::Vector3d::Zero());
  for (int c = 0; c < m.n_cells(); ++c) {
    const int o = m.cell_offsets[c];
    const int nn = m.cell_offsets[c + 1] - o;
    const mesh::Vec2& xc = m.cell_centroid[c];
    const mesh::Vec2 p0 = m.nodes[m.cell_nodes[o]] - xc;
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    for (int t = 1; t + 1 < nn; ++t) {
      const mesh::Vec2 p1 = m.nodes[m.cell_nodes[o + t]] - xc;
      const mesh::Vec2 p2 = m.nodes[m.cell_nodes[o + t + 1]] - xc;
      const double a = 0.5 * ((p1 - p0)[0] * (p2 - p0)[1] - (p1 - p0)[1] * (p2 - p0)[0]);
      const mesh::Vec2 sum = p0 + p1 + p2;
      // int x_i x_j dA over a triangle = (A/12) (sum_k v_ki v_kj + (sum_k v_ki)(sum_k v_kj)).
      acc[0] += a / 12.0 * (p0[0] * p0[0] + p1[0] * p1[0] + p2[0] * p2[0] + sum[0] * sum[0]);
      acc[1] += a / 12.0 * (p0[0] * p0[1] + p1[0] * p1[1] + p2[0] * p2[1] + sum[0] * sum[1]);
      acc[2] += a / 12.0 * (p0[1] * p0[1] + p1[1] * p1[1] + p2[1] * p2[1] + sum[1] * sum[1]);
    }
    out[c] = acc / m.cell_area[c];
  }
  return out;
}

}  // namespace

void BoundaryFaceGradient::build(const mesh::Mesh2D& m, int n_fields,
                                 const std::vector<std::uint32_t>& tag_data) {
  if (n_fields < 1 || n_fields > 32)
    throw std::invalid_argument("BoundaryFaceGradient::build: n_fields must be in [1, 32]");
  m_all_fields = n_fields == 32 ? ~0u : (1u << n_fields) - 1u;
  const int nn = m.n_nodes(), nif = m.n_interior_faces, nf = m.n_faces();
  // Cells and boundary faces of every node (CSR).
  std::vector<int> ncell_off, ncells, nface_off(nn + 1, 0), nfaces;
  cells_of_nodes(m, ncell_off, ncells);
  for (int f = nif; f < nf; ++f) {
    ++nface_off[m.faces[f].n0 + 1];
    ++nface_off[m.faces[f].n1 + 1];
  }
  for (int v = 0; v < nn; ++v) nface_off[v + 1] += nface_off[v];
  nfaces.resize(nface_off[nn]);
  std::vector<int> fill(nface_off.begin(), nface_off.end() - 1);
  for (int f = nif; f < nf; ++f) {
    nfaces[fill[m.faces[f].n0]++] = f;
    nfaces[fill[m.faces[f].n1]++] = f;
  }
  m_offsets.assign(nf - nif + 1, 0);
  m_owner_first.assign(nf - nif, 0);
  std::vector<char> seen(m.n_cells(), 0);
  for (int f = nif; f < nf; ++f)
    if (!seen[m.faces[f].owner]) seen[m.faces[f].owner] = m_owner_first[f - nif] = 1;
  m_index.clear();
  m_ring.clear();
  m_data_mask.clear();
  std::vector<int> cells, bfaces, outer;
  for (int f = nif; f < nf; ++f) {
    const int c = m.faces[f].owner;
    cells.clear();
    bfaces.clear();
    for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
      const int v = m.cell_nodes[s];
      cells.insert(cells.end(), ncells.begin() + ncell_off[v], ncells.begin() + ncell_off[v + 1]);
      bfaces.insert(bfaces.end(), nfaces.begin() + nface_off[v], nfaces.begin() + nface_off[v + 1]);
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    std::sort(bfaces.begin(), bfaces.end());
    bfaces.erase(std::unique(bfaces.begin(), bfaces.end()), bfaces.end());
    for (int j : cells)
      if (j != c) {
        m_index.push_back(j);
        m_ring.push_back(0);
      }
    std::uint32_t data = ~0u;
    for (int b : bfaces) {
      m_index.push_back(-b - 1);
      m_ring.push_back(1);
      const int t = m.faces[b].tag;
      if (!tag_data.empty()) data &= t < static_cast<int>(tag_data.size()) ? tag_data[t] : 0u;
    }
    m_data_mask.push_back(data);
    if ((data & m_all_fields) != m_all_fields) {
      // The cells-only fit needs a second ring: one layer of cells beside a boundary cell does
      // not separate the normal gradient from the normal curvature.
      outer.clear();
      for (int j : cells)
        for (int s = m.cell_offsets[j]; s < m.cell_offsets[j + 1]; ++s) {
          const int v = m.cell_nodes[s];
          outer.insert(outer.end(), ncells.begin() + ncell_off[v],
                       ncells.begin() + ncell_off[v + 1]);
        }
      std::sort(outer.begin(), outer.end());
      outer.erase(std::unique(outer.begin(), outer.end()), outer.end());
      for (int j : outer)
        if (!std::binary_search(cells.begin(), cells.end(), j)) {
          m_index.push_back(j);
          m_ring.push_back(2);
        }
    }
    m_offsets[f - nif + 1] = static_cast<int>(m_index.size());
  }
  m_built = true;
  update_geometry(m);
}

bool BoundaryFaceGradient::fit(const mesh::Mesh2D& m, const std::vector<Eigen::Vector3d>& mom,
                               int b, bool with_boundary_values, mesh::Vec2* coef,
                               mesh::Vec2* ccoef) const {
  const int f = m.n_interior_faces + b;
  const int c = m.faces[f].owner;
  const mesh::Vec2& xc = m.cell_centroid[c];
  const int o = m_offsets[b], n = m_offsets[b + 1] - o;
  std::vector<int> rows;
  for (int k = 0; k < n; ++k)
    if (m_ring[o + k] == 0 || m_ring[o + k] == (with_boundary_values ? 1 : 2)) rows.push_back(k);
  const int R = static_cast<int>(rows.size());
  if (R < 5) return false;
  Eigen::MatrixXd A(R, 5);
  Eigen::VectorXd sw(R);
  for (int r = 0; r < R; ++r) {
    const int idx = m_index[o + rows[r]];
    const mesh::Vec2 xk = idx >= 0 ? m.cell_centroid[idx] : m.face_centroid[-idx - 1];
    const mesh::Vec2 dx = xk - xc;
    Eigen::Vector3d mk = -mom[c];
    if (idx >= 0) mk += mom[idx];
    sw[r] = 1.0 / dx.norm();
    A.row(r) << dx[0], dx[1], 0.5 * (dx[0] * dx[0] + mk[0]), dx[0] * dx[1] + mk[1],
        0.5 * (dx[1] * dx[1] + mk[2]);
    A.row(r) *= sw[r];
  }
  // Column equilibration, then a rank-revealing solve of the weighted problem.
  Eigen::VectorXd cs(5);
  for (int j = 0; j < 5; ++j) {
    cs[j] = A.col(j).norm();
    if (cs[j] > 0.0) A.col(j) /= cs[j];
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (!(sv[4] > 1e-8 * sv[0])) return false;
  // P = V S^-1 U^T (5 x R), then undo the column scaling.
  Eigen::MatrixXd P = svd.matrixV() * sv.cwiseInverse().asDiagonal() * svd.matrixU().transpose();
  for (int j = 0; j < 5; ++j) P.row(j) /= cs[j];
  const mesh::Vec2 rf = m.face_centroid[f] - xc;
  for (int k = 0; k < n; ++k) coef[k] = ccoef[k] = mesh::Vec2::Zero();
  for (int r = 0; r < R; ++r) {
    const Eigen::Matrix<double, 5, 1> pk = P.col(r) * sw[r];
    coef[rows[r]] =
        mesh::Vec2(pk[0] + pk[2] * rf[0] + pk[3] * rf[1], pk[1] + pk[3] * rf[0] + pk[4] * rf[1]);
    ccoef[rows[r]] = mesh::Vec2(pk[0], pk[1]);
  }
  return true;
}

void BoundaryFaceGradient::update_geometry(const mesh::Mesh2D& m) {
  if (!m_built) throw std::logic_error("BoundaryFaceGradient::update_geometry before build()");
  const int nif = m.n_interior_faces, nb = m.n_faces() - nif;
  const std::vector<Eigen::Vector3d> mom = cell_moments(m);
  for (int s = 0; s < 2; ++s) {
    m_coef[s].assign(m_index.size(), mesh::Vec2::Zero());
    m_ccoef[s].assign(m_index.size(), mesh::Vec2::Zero());
    m_owner_coef[s].assign(nb, mesh::Vec2::Zero());
  }
  m_self_coef.assign(nb, mesh::Vec2::Zero());
  m_ok.assign(nb, 0);
  m_use_data.assign(nb, 0u);
  for (int b = 0; b < nb; ++b) {
    const int f = nif + b, o = m_offsets[b];
    const std::uint32_t data = m_data_mask[b] & m_all_fields;
    bool ok = true;
    bool fit_ok[2] = {false, false};
    if (data != 0u) fit_ok[0] = fit(m, mom, b, true, &m_coef[0][o], &m_ccoef[0][o]);
    if (data != m_all_fields) fit_ok[1] = fit(m, mom, b, false, &m_coef[1][o], &m_ccoef[1][o]);
    if (data != 0u && !fit_ok[0]) ok = false;
    if (data != m_all_fields && !fit_ok[1]) ok = false;
    if (!ok) continue;
    for (int s = 0; s < 2; ++s)
      for (int k = o; k < m_offsets[b + 1]; ++k) m_owner_coef[s][b] -= m_coef[s][k];
    for (int k = o; k < m_offsets[b + 1]; ++k)
      if (m_index[k] == -f - 1) m_self_coef[b] = m_coef[0][k];
    m_use_data[b] = data;
    m_ok[b] = 1;
  }
}

int BoundaryFaceGradient::n_unavailable() const {
  return static_cast<int>(std::count(m_ok.begin(), m_ok.end(), 0));
}

void BoundaryFaceGradient::face_gradient(const mesh::Mesh2D& m, int f, int K, const double* qc,
                                         const double* qb, mesh::Vec2* g) const {
  const int nif = m.n_interior_faces, b = f - nif;
  for (int k = 0; k < K; ++k) g[k].setZero();
  if (!m_ok[b]) return;
  const double* q0 = qc + static_cast<std::size_t>(m.faces[f].owner) * K;
  for (int s = m_offsets[b]; s < m_offsets[b + 1]; ++s) {
    const int idx = m_index[s];
    const double* qn = idx >= 0 ? qc + static_cast<std::size_t>(idx) * K
                                : qb + static_cast<std::size_t>(-idx - 1 - nif) * K;
    for (int k = 0; k < K; ++k) g[k] += m_coef[set(b, k)][s] * (qn[k] - q0[k]);
  }
}

void BoundaryFaceGradient::compute(const mesh::Mesh2D& m, int K, const double* qc, const double* qb,
                                   mesh::Vec2* out) const {
  const int nif = m.n_interior_faces, nb = m.n_faces() - nif;
#pragma omp parallel for schedule(static)
  for (int b = 0; b < nb; ++b)
    face_gradient(m, nif + b, K, qc, qb, out + static_cast<std::size_t>(b) * K);
}

}  // namespace flow

namespace flow {
void BoundaryFaceGradient::owner_gradients(const mesh::Mesh2D& m, int K, const double* qc,
                                           const double* qb, mesh::Vec2* grad) const {
  const int nif = m.n_interior_faces, nb = m.n_faces() - nif;
  for (int b = 0; b < nb; ++b) {
    if (!m_ok[b] || !m_owner_first[b]) continue;
    const int c = m.faces[nif + b].owner;
    const double* q0 = qc + static_cast<std::size_t>(c) * K;
    mesh::Vec2* g = grad + static_cast<std::size_t>(c) * K;
    for (int k = 0; k < K; ++k) g[k].setZero();
    for (int s = m_offsets[b]; s < m_offsets[b + 1]; ++s) {
      const int idx = m_index[s];
      const double* qn = idx >= 0 ? qc + static_cast<std::size_t>(idx) * K
                                  : qb + static_cast<std::size_t>(-idx - 1 - nif) * K;
      for (int k = 0; k < K; ++k) g[k] += m_ccoef[set(b, k)][s] * (qn[k] - q0[k]);
    }
  }
}
}  // namespace flow
