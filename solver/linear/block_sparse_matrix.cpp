#include "solver/linear/block_sparse_matrix.hpp"

#include <algorithm>
#include <atomic>
#include <limits>
#include <stdexcept>
#include <string>

namespace linalg {

namespace {

std::uint64_t next_pattern_id() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

}  // namespace

BlockSparseMatrix::BlockSparseMatrix(int n_rows, int block, const std::vector<int>& adj_offsets,
                                     const std::vector<int>& adj)
    : m_n(n_rows), m_b(block) {
  if (n_rows < 0) throw std::invalid_argument("BlockSparseMatrix: negative row count");
  if (block < 1)
    throw std::invalid_argument("BlockSparseMatrix: block size " + std::to_string(block) +
                                " (must be >= 1)");
  if (adj_offsets.size() != static_cast<std::size_t>(n_rows) + 1)
    throw std::invalid_argument("BlockSparseMatrix: adjacency offsets have size " +
                                std::to_string(adj_offsets.size()) +
                                ", expected n_rows + 1 = " + std::to_string(n_rows + 1));
  if (adj_offsets[0] != 0 || adj_offsets[n_rows] != static_cast<int>(adj.size()))
    throw std::invalid_argument("BlockSparseMatrix: adjacency offsets must start at 0 and end at " +
                                std::to_string(adj.size()));
  m_row_ptr.assign(1, 0);
  m_row_ptr.reserve(n_rows + 1);
  m_col.reserve(adj.size() + n_rows);
  std::vector<int> row;
  for (int i = 0; i < n_rows; ++i) {
    if (adj_offsets[i + 1] < adj_offsets[i])
      throw std::invalid_argument("BlockSparseMatrix: adjacency offsets decrease at row " +
                                  std::to_string(i));
    row.assign(adj.begin() + adj_offsets[i], adj.begin() + adj_offsets[i + 1]);
    for (int j : row)
      if (j < 0 || j >= n_rows)
        throw std::invalid_argument("BlockSparseMatrix: row " + std::to_string(i) +
                                    " has neighbour " + std::to_string(j) + " outside [0, " +
                                    std::to_string(n_rows) + ")");
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    m_col.push_back(i);
    for (int j : row)
      if (j != i) m_col.push_back(j);
    m_row_ptr.push_back(static_cast<int>(m_col.size()));
  }
  m_val.assign(m_col.size() * static_cast<std::size_t>(m_b) * m_b, 0.0);
  m_pattern_id = next_pattern_id();
}

BlockSparseMatrix BlockSparseMatrix::from_edges(int n_rows, int block,
                                                const std::vector<std::array<int, 2>>& edges) {
  if (n_rows < 0) throw std::invalid_argument("BlockSparseMatrix: negative row count");
  std::vector<int> off(static_cast<std::size_t>(n_rows) + 1, 0);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto [a, b] = edges[e];
    if (a < 0 || a >= n_rows || b < 0 || b >= n_rows)
      throw std::invalid_argument("BlockSparseMatrix: edge " + std::to_string(e) + " (" +
                                  std::to_string(a) + ", " + std::to_string(b) +
                                  ") has a vertex outside [0, " + std::to_string(n_rows) + ")");
    ++off[a + 1];
    ++off[b + 1];
  }
  for (int i = 0; i < n_rows; ++i) off[i + 1] += off[i];
  std::vector<int> adj(off[n_rows]);
  std::vector<int> pos(off.begin(), off.end() - 1);
  for (const auto& [a, b] : edges) {
    adj[pos[a]++] = b;
    adj[pos[b]++] = a;
  }
  return BlockSparseMatrix(n_rows, block, off, adj);
}

int BlockSparseMatrix::find_slot(int i, int j) const {
  if (i < 0 || i >= m_n || j < 0 || j >= m_n) return -1;
  const int begin = m_row_ptr[i];
  if (i == j) return begin;
  const auto first = m_col.begin() + begin + 1;
  const auto last = m_col.begin() + m_row_ptr[i + 1];
  const auto it = std::lower_bound(first, last, j);
  if (it == last || *it != j) return -1;
  return static_cast<int>(it - m_col.begin());
}

int BlockSparseMatrix::slot(int i, int j) const {
  const int s = find_slot(i, j);
  if (s < 0)
    throw std::out_of_range("BlockSparseMatrix: block (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") is not in the sparsity pattern");
  return s;
}

void BlockSparseMatrix::zero() {
  std::fill(m_val.begin(), m_val.end(), 0.0);
}

void BlockSparseMatrix::add_block(int s, const double* blk, double scale) {
  double* v = block(s);
  const int bb = m_b * m_b;
  for (int k = 0; k < bb; ++k) v[k] += scale * blk[k];
}

void BlockSparseMatrix::multiply(const double* x, double* y) const {
  const int b = m_b;
  const int bb = b * b;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m_n; ++i) {
    double* yi = y + static_cast<std::size_t>(i) * b;
    for (int p = 0; p < b; ++p) yi[p] = 0.0;
    for (int s = m_row_ptr[i]; s < m_row_ptr[i + 1]; ++s) {
      const double* a = m_val.data() + static_cast<std::size_t>(s) * bb;
      const double* xj = x + static_cast<std::size_t>(m_col[s]) * b;
      for (int p = 0; p < b; ++p) {
        double acc = 0.0;
        for (int q = 0; q < b; ++q) acc += a[p * b + q] * xj[q];
        yi[p] += acc;
      }
    }
  }
}

Eigen::MatrixXd BlockSparseMatrix::to_dense() const {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n_scalar(), n_scalar());
  for (int i = 0; i < m_n; ++i)
    for (int s = m_row_ptr[i]; s < m_row_ptr[i + 1]; ++s)
      for (int p = 0; p < m_b; ++p)
        for (int q = 0; q < m_b; ++q) D(i * m_b + p, m_col[s] * m_b + q) = block(s)[p * m_b + q];
  return D;
}

template <class Index>
BasicCscMap<Index>::BasicCscMap(const BlockSparseMatrix& A)
    : m_n(A.n_scalar()), m_pattern_id(A.pattern_id()) {
  const int nb = A.n_rows();
  const int b = A.block_size();
  const int bb = b * b;
  const auto& rp = A.row_ptr();
  const auto& col = A.col();
  // Block-column lists (block row, slot), rows ascending: transpose of the block CSR.
  std::vector<int> cptr(static_cast<std::size_t>(nb) + 1, 0);
  for (int s = 0; s < A.n_blocks(); ++s) ++cptr[col[s] + 1];
  for (int j = 0; j < nb; ++j) cptr[j + 1] += cptr[j];
  std::vector<int> crow(A.n_blocks()), cslot(A.n_blocks());
  std::vector<int> pos(cptr.begin(), cptr.end() - 1);
  for (int i = 0; i < nb; ++i)
    for (int s = rp[i]; s < rp[i + 1]; ++s) {
      const int k = pos[col[s]]++;
      crow[k] = i;
      cslot[k] = s;
    }
  const std::size_t nnz = static_cast<std::size_t>(A.n_blocks()) * bb;
  if (nnz > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("CscMap: " + std::to_string(nnz) +
                                " scalar nonzeros exceed the 32-bit index range");
  m_colptr.assign(static_cast<std::size_t>(m_n) + 1, 0);
  m_row.resize(nnz);
  m_map.resize(nnz);
  m_val.assign(nnz, 0.0);
  int k = 0;
  for (int j = 0; j < nb; ++j)
    for (int q = 0; q < b; ++q) {
      // Block rows are ascending (crow filled in increasing i), so scalar rows are sorted.
      for (int t = cptr[j]; t < cptr[j + 1]; ++t)
        for (int p = 0; p < b; ++p) {
          m_row[k] = static_cast<Index>(crow[t]) * b + p;
          m_map[static_cast<std::size_t>(cslot[t]) * bb + p * b + q] = k;
          ++k;
        }
      m_colptr[j * b + q + 1] = k;
    }
}

template <class Index>
void BasicCscMap<Index>::scatter(const BlockSparseMatrix& A) {
  if (A.pattern_id() != m_pattern_id)
    throw std::invalid_argument(
        "CscMap::scatter: the matrix has a different sparsity pattern than the one analysed");
  const double* v = A.values().data();
  const std::size_t nnz = m_map.size();
  for (std::size_t k = 0; k < nnz; ++k) m_val[m_map[k]] = v[k];
}

template class BasicCscMap<int>;
template class BasicCscMap<std::int64_t>;

}  // namespace linalg
