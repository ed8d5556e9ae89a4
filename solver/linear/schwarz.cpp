/// Restricted additive Schwarz preconditioner over graph-partitioned subdomains, each factored
/// exactly by UMFPACK.
///
/// X.-C. Cai and M. Sarkis, "A restricted additive Schwarz preconditioner for general sparse
/// linear systems", SIAM J. Sci. Comput. 21(2):792-797, 1999:
///   M^{-1} b = sum_k R_k^0 A_k^{-1} R_k b,
/// with R_k the restriction to the overlapped subdomain k (its own cells plus `overlap` layers
/// of graph neighbours), A_k = R_k A R_k^T, and R_k^0 the restriction that keeps only the
/// cells subdomain k owns. The owned sets partition the cells, so each cell's value of x comes
/// from exactly one subdomain solve: the result does not depend on the thread count or on the
/// order in which the subdomains run.
///
/// The cells are split by recursive node bisection of the block graph with CHOLMOD's
/// cholmod_bisect (METIS_ComputeVertexSeparator underneath); separator cells go to the smaller
/// side. METIS runs with its fixed default seed, so the partition is a function of the pattern.
#include <suitesparse/cholmod.h>

#include <algorithm>
#include <exception>
#include <numeric>
#include <string>

#include "solver/linear/linear_solver.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace linalg {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw LinearSolverError("Schwarz " + what);
}

/// Bisects the subgraph induced by `cells` (global indices, ascending) of the block graph of
/// A. Returns side[0..cells.size()) in {0, 1}: separator nodes are put on the smaller side.
std::vector<int> bisect(const BlockSparseMatrix& A, const std::vector<int>& cells) {
  const int n = static_cast<int>(cells.size());
  std::vector<int> side(n, 0);
  if (n < 2) return side;
  std::vector<int> local(A.n_rows(), -1);
  for (int k = 0; k < n; ++k) local[cells[k]] = k;
  // Symmetric pattern, upper triangle (row < column) of the induced subgraph, by column.
  std::vector<int> colptr(n + 1, 0), rows;
  for (int k = 0; k < n; ++k) {
    const int g = cells[k];
    for (int s = A.row_ptr()[g] + 1; s < A.row_ptr()[g + 1]; ++s) {
      const int j = local[A.col()[s]];
      if (j >= 0 && j < k) rows.push_back(j);
    }
    std::sort(rows.begin() + colptr[k], rows.end());
    colptr[k + 1] = static_cast<int>(rows.size());
  }
  if (rows.empty()) {  // no edges: split by count
    for (int k = n / 2; k < n; ++k) side[k] = 1;
    return side;
  }
  cholmod_common c;
  cholmod_start(&c);
  c.print = 0;
  cholmod_sparse* G = cholmod_allocate_sparse(n, n, rows.size(), 1, 1, 1, CHOLMOD_PATTERN, &c);
  if (!G) {
    cholmod_finish(&c);
    fail("analyze: cholmod_allocate_sparse failed (status " + std::to_string(c.status) + ")");
  }
  std::copy(colptr.begin(), colptr.end(), static_cast<int*>(G->p));
  std::copy(rows.begin(), rows.end(), static_cast<int*>(G->i));
  std::vector<int> part(n, 0);
  const SuiteSparse_long nsep = cholmod_bisect(G, nullptr, 0, 1, part.data(), &c);
  const int status = c.status;
  cholmod_free_sparse(&G, &c);
  cholmod_finish(&c);
  if (nsep < 0 || status < CHOLMOD_OK)
    fail("analyze: cholmod_bisect failed (status " + std::to_string(status) + ")");
  int n0 = 0, n1 = 0;
  for (int p : part) {
    n0 += p == 0;
    n1 += p == 1;
  }
  const int sep_side = n0 <= n1 ? 0 : 1;
  for (int k = 0; k < n; ++k) side[k] = part[k] == 2 ? sep_side : part[k];
  return side;
}

}  // namespace

SchwarzUmfpack::SchwarzUmfpack(int parts, int overlap) : m_parts(parts), m_overlap(overlap) {
  if (parts < 1 || (parts & (parts - 1)) != 0 || parts > 64)
    throw std::invalid_argument("Schwarz: parts = " + std::to_string(parts) +
                                "; allowed: a power of two from 1 to 64");
  if (overlap < 0 || overlap > 16)
    throw std::invalid_argument("Schwarz: overlap = " + std::to_string(overlap) +
                                "; allowed: 0 to 16");
}

SchwarzUmfpack::~SchwarzUmfpack() = default;

template <class F>
void SchwarzUmfpack::run_parallel(F&& f) {
  std::vector<std::exception_ptr> err(m_sub.size());
  const int np = static_cast<int>(m_sub.size());
#ifdef _OPENMP
  const int nt = std::min(np, omp_get_max_threads());
#pragma omp parallel for num_threads(nt) schedule(static, 1) if (nt > 1)
#endif
  for (int p = 0; p < np; ++p) {
    try {
      f(m_sub[p]);
    } catch (...) {
      err[p] = std::current_exception();
    }
  }
  for (auto& e : err)
    if (e) std::rethrow_exception(e);
}

void SchwarzUmfpack::analyze(const BlockSparseMatrix& A) {
  if (A.n_rows() <= 0) fail("analyze: empty matrix");
  m_sub.clear();
  m_b = A.block_size();
  m_n = A.n_rows();
  m_pattern_id = A.pattern_id();

  // Owned sets by recursive bisection.
  std::vector<std::vector<int>> owned{std::vector<int>(m_n)};
  std::iota(owned[0].begin(), owned[0].end(), 0);
  while (static_cast<int>(owned.size()) < m_parts) {
    std::vector<std::vector<int>> next;
    for (const auto& cells : owned) {
      const std::vector<int> side = bisect(A, cells);
      std::vector<int> a, b;
      for (std::size_t k = 0; k < cells.size(); ++k) (side[k] ? b : a).push_back(cells[k]);
      next.push_back(std::move(a));
      next.push_back(std::move(b));
    }
    owned = std::move(next);
  }
  m_owner.assign(m_n, -1);
  for (int p = 0; p < m_parts; ++p)
    for (int g : owned[p]) m_owner[g] = p;

  m_sub.resize(m_parts);
  std::vector<int> local(m_n, -1);
  for (int p = 0; p < m_parts; ++p) {
    Sub& s = m_sub[p];
    if (owned[p].empty()) fail("analyze: subdomain " + std::to_string(p) + " is empty");
    // Overlapped cell set: owned cells first, then `overlap` layers of neighbours.
    s.cells = owned[p];
    for (int g : s.cells) local[g] = 0;
    std::size_t begin = 0;
    for (int layer = 0; layer < m_overlap; ++layer) {
      const std::size_t end = s.cells.size();
      std::vector<int> added;
      for (std::size_t k = begin; k < end; ++k) {
        const int g = s.cells[k];
        for (int t = A.row_ptr()[g] + 1; t < A.row_ptr()[g + 1]; ++t) {
          const int j = A.col()[t];
          if (local[j] < 0) {
            local[j] = 0;
            added.push_back(j);
          }
        }
      }
      std::sort(added.begin(), added.end());
      s.cells.insert(s.cells.end(), added.begin(), added.end());
      begin = end;
    }
    s.n_owned = static_cast<int>(owned[p].size());
    const int nl = static_cast<int>(s.cells.size());
    for (int k = 0; k < nl; ++k) local[s.cells[k]] = k;
    // Local pattern: the blocks of A between cells of the set.
    std::vector<int> adj_ptr(nl + 1, 0), adj;
    for (int k = 0; k < nl; ++k) {
      const int g = s.cells[k];
      for (int t = A.row_ptr()[g] + 1; t < A.row_ptr()[g + 1]; ++t) {
        const int j = local[A.col()[t]];
        if (j >= 0) adj.push_back(j);
      }
      adj_ptr[k + 1] = static_cast<int>(adj.size());
    }
    s.A = BlockSparseMatrix(nl, m_b, adj_ptr, adj);
    s.slot_map.resize(s.A.n_blocks());
    for (int k = 0; k < nl; ++k)
      for (int t = s.A.row_ptr()[k]; t < s.A.row_ptr()[k + 1]; ++t)
        s.slot_map[t] = A.slot(s.cells[k], s.cells[s.A.col()[t]]);
    for (int g : s.cells) local[g] = -1;
    s.b.assign(static_cast<std::size_t>(nl) * m_b, 0.0);
    s.x.assign(static_cast<std::size_t>(nl) * m_b, 0.0);
    s.lu = std::make_unique<UmfpackSolver>();
  }
  // Serially: METIS (inside UMFPACK's ordering) keeps its random-number state in globals, so
  // concurrent analyses would not be reproducible.
  for (Sub& s : m_sub) s.lu->analyze(s.A);
  ++m_stats.n_analyses;
  m_stats.n_factorizations = 0;
}

void SchwarzUmfpack::factorize(const BlockSparseMatrix& A) {
  if (m_sub.empty()) fail("factorize: factorize() called before analyze()");
  if (A.pattern_id() != m_pattern_id)
    fail("factorize: the matrix pattern differs from the analysed one; call analyze() again");
  const int bb = m_b * m_b;
  run_parallel([&](Sub& s) {
    for (std::size_t t = 0; t < s.slot_map.size(); ++t)
      std::copy_n(A.block(s.slot_map[t]), bb, s.A.block(static_cast<int>(t)));
    s.lu->factorize(s.A);
  });
  m_stats.nnz_factors = 0;
  for (const Sub& s : m_sub) m_stats.nnz_factors += s.lu->stats().nnz_factors;
  ++m_stats.n_factorizations;
}

void SchwarzUmfpack::solve(const double* b, double* x) {
  if (m_sub.empty() || m_stats.n_factorizations == 0)
    fail("solve: solve() called before a successful factorize()");
  const int nb = m_b;
  run_parallel([&](Sub& s) {
    const int nl = static_cast<int>(s.cells.size());
    for (int k = 0; k < nl; ++k) std::copy_n(b + std::size_t(s.cells[k]) * nb, nb, &s.b[k * nb]);
    s.lu->solve(s.b.data(), s.x.data());
    for (int k = 0; k < s.n_owned; ++k)
      std::copy_n(&s.x[k * nb], nb, x + std::size_t(s.cells[k]) * nb);
  });
}

std::vector<int> SchwarzUmfpack::subdomain_sizes(bool with_overlap) const {
  std::vector<int> n;
  for (const Sub& s : m_sub)
    n.push_back(with_overlap ? static_cast<int>(s.cells.size()) : s.n_owned);
  return n;
}

std::vector<double> SchwarzUmfpack::subdomain_factor_nnz() const {
  std::vector<double> n;
  for (const Sub& s : m_sub) n.push_back(s.lu->stats().nnz_factors);
  return n;
}

std::vector<std::string> SchwarzUmfpack::subdomain_orderings() const {
  std::vector<std::string> n;
  for (const Sub& s : m_sub) n.push_back(s.lu->ordering_used());
  return n;
}

}  // namespace linalg
