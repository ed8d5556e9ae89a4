#pragma once
/// Block compressed-sparse-row matrix with a fixed sparsity pattern.
///
/// A is square with n block rows, every block a dense b x b row-major array (b = 5 for
/// RANS-SA, 4 for laminar flow; fixed at construction). The pattern is built once from a
/// cell adjacency graph: block row i holds the diagonal block (i, i) in its first slot,
/// followed by the off-diagonal blocks (i, j) for every neighbour j in ascending j. Slots are
/// numbered globally (slot s occupies values()[s*b*b, (s+1)*b*b)). Assembly never
/// allocates: zero(), add_block() and the slot lookup work on the fixed arrays.
///
/// For the sparse direct solvers the matrix is exported in compressed-column (CSC) scalar
/// form by a `CscMap`: its pattern (column pointers, row indices, scatter map) is computed
/// once per pattern, and only the values are copied on every refactorization.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace linalg {

class BlockSparseMatrix {
 public:
  BlockSparseMatrix() = default;

  /// Pattern from an adjacency graph in CSR form: the neighbours of row i are
  /// adj[adj_offsets[i] .. adj_offsets[i+1]) (any order, self-loops and duplicates ignored).
  /// The graph need not be symmetric. `block` >= 1. Throws std::invalid_argument on bad
  /// sizes or neighbour indices (naming the row).
  BlockSparseMatrix(int n_rows, int block, const std::vector<int>& adj_offsets,
                    const std::vector<int>& adj);

  /// Pattern from an undirected edge list (e.g. interior faces owner/neighbour): both (i, j)
  /// and (j, i) blocks are created.
  static BlockSparseMatrix from_edges(int n_rows, int block,
                                      const std::vector<std::array<int, 2>>& edges);

  int n_rows() const { return m_n; }                               ///< block rows
  int block_size() const { return m_b; }                           ///< b
  int n_scalar() const { return m_n * m_b; }                       ///< scalar rows = n * b
  int n_blocks() const { return static_cast<int>(m_col.size()); }  ///< stored blocks
  /// Identifier of the sparsity pattern: copies share it, every new pattern gets a new one.
  std::uint64_t pattern_id() const { return m_pattern_id; }

  /// CSR of blocks: slots of row i are [row_ptr()[i], row_ptr()[i+1]); col() gives the block
  /// column of each slot. The first slot of every row is its diagonal.
  const std::vector<int>& row_ptr() const { return m_row_ptr; }
  const std::vector<int>& col() const { return m_col; }
  int diag_slot(int i) const { return m_row_ptr[i]; }

  /// Slot of block (i, j), or -1 when (i, j) is not in the pattern. O(log degree).
  int find_slot(int i, int j) const;
  /// Slot of block (i, j); throws std::out_of_range when it is not in the pattern.
  int slot(int i, int j) const;

  /// Set all values to zero (keeps the pattern).
  void zero();
  /// values of slot s += scale * blk (blk: b*b row-major).
  void add_block(int s, const double* blk, double scale = 1.0);
  /// Block (i, j) += blk; throws std::out_of_range when (i, j) is not in the pattern.
  void add_block(int i, int j, const double* blk) { add_block(slot(i, j), blk); }
  /// Pointer to the b*b row-major values of slot s.
  double* block(int s) { return m_val.data() + static_cast<std::size_t>(s) * m_b * m_b; }
  const double* block(int s) const {
    return m_val.data() + static_cast<std::size_t>(s) * m_b * m_b;
  }
  std::vector<double>& values() { return m_val; }
  const std::vector<double>& values() const { return m_val; }

  /// y = A x (x, y of length n*b, must not alias). OpenMP over block rows; each row is
  /// summed in slot order, so the result does not depend on the thread count.
  void multiply(const double* x, double* y) const;

  /// Dense copy (tests and small debugging cases only).
  Eigen::MatrixXd to_dense() const;

 private:
  int m_n = 0;
  int m_b = 0;
  std::uint64_t m_pattern_id = 0;
  std::vector<int> m_row_ptr{0};
  std::vector<int> m_col;
  std::vector<double> m_val;
};

/// Compressed-column scalar form of a BlockSparseMatrix for UMFPACK/KLU (0-based, rows
/// sorted within each column, no duplicates). Build once per pattern, then `scatter` values.
/// `Index` is the solver's index type: int for KLU (klu_*), std::int64_t for UMFPACK's dl
/// interface (umfpack_dl_*), so each solver keeps one copy of the pattern.
template <class Index>
class BasicCscMap {
 public:
  BasicCscMap() = default;
  /// Computes col_ptr, row_index and the scatter map for the pattern of A.
  explicit BasicCscMap(const BlockSparseMatrix& A);
  /// Copies A's values into values() (A must have the pattern this map was built for;
  /// throws std::invalid_argument otherwise). No allocation.
  void scatter(const BlockSparseMatrix& A);

  Index n() const { return m_n; }
  Index nnz() const { return static_cast<Index>(m_row.size()); }
  std::uint64_t pattern_id() const { return m_pattern_id; }
  const Index* col_ptr() const { return m_colptr.data(); }
  const Index* row_index() const { return m_row.data(); }
  const double* values() const { return m_val.data(); }

 private:
  Index m_n = 0;
  std::uint64_t m_pattern_id = 0;
  std::vector<Index> m_colptr;
  std::vector<Index> m_row;
  std::vector<double> m_val;
  /// m_val[m_map[k]] = A.values()[k] (positions below 2^31: the constructor checks nnz)
  std::vector<int> m_map;
};
using CscMap = BasicCscMap<int>;
using CscMap64 = BasicCscMap<std::int64_t>;

}  // namespace linalg
