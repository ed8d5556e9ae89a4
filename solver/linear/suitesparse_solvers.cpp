/// UMFPACK and KLU behind linalg::LinearSolver, plus the name-to-solver factory.
///
/// Both libraries factor P A Q = L U of the scalar compressed-column form of the block
/// matrix (CscMap: pattern computed once per analyze, values scattered per factorize).
/// UMFPACK (the dl interface, 64-bit indices): umfpack_dl_symbolic once, umfpack_dl_numeric per
/// refactorization, umfpack_dl_solve(UMFPACK_A). KLU: klu_analyze once, klu_factor for the first
/// factorization, klu_refactor (same pivots) afterwards, klu_solve in place.
/// References: T. A. Davis, "Algorithm 832: UMFPACK V4.3", ACM TOMS 30(2):196-199, 2004;
/// T. A. Davis and E. Palamadai Natarajan, "Algorithm 907: KLU", ACM TOMS 37(3), 2010.
#include <suitesparse/klu.h>
#include <suitesparse/umfpack.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <type_traits>

#include "solver/linear/linear_solver.hpp"

namespace linalg {

static_assert(std::is_same_v<SuiteSparse_long, std::int64_t>,
              "UmfpackSolver keeps its indices as std::int64_t for umfpack_dl_*");

namespace {

std::string umfpack_status_name(std::int64_t status) {
  switch (status) {
    case UMFPACK_OK:
      return "UMFPACK_OK";
    case UMFPACK_WARNING_singular_matrix:
      return "UMFPACK_WARNING_singular_matrix";
    case UMFPACK_WARNING_determinant_underflow:
      return "UMFPACK_WARNING_determinant_underflow";
    case UMFPACK_WARNING_determinant_overflow:
      return "UMFPACK_WARNING_determinant_overflow";
    case UMFPACK_ERROR_out_of_memory:
      return "UMFPACK_ERROR_out_of_memory";
    case UMFPACK_ERROR_invalid_Numeric_object:
      return "UMFPACK_ERROR_invalid_Numeric_object";
    case UMFPACK_ERROR_invalid_Symbolic_object:
      return "UMFPACK_ERROR_invalid_Symbolic_object";
    case UMFPACK_ERROR_argument_missing:
      return "UMFPACK_ERROR_argument_missing";
    case UMFPACK_ERROR_n_nonpositive:
      return "UMFPACK_ERROR_n_nonpositive";
    case UMFPACK_ERROR_invalid_matrix:
      return "UMFPACK_ERROR_invalid_matrix";
    case UMFPACK_ERROR_different_pattern:
      return "UMFPACK_ERROR_different_pattern";
    case UMFPACK_ERROR_invalid_system:
      return "UMFPACK_ERROR_invalid_system";
    case UMFPACK_ERROR_invalid_permutation:
      return "UMFPACK_ERROR_invalid_permutation";
    case UMFPACK_ERROR_internal_error:
      return "UMFPACK_ERROR_internal_error";
    case UMFPACK_ERROR_file_IO:
      return "UMFPACK_ERROR_file_IO";
    case UMFPACK_ERROR_ordering_failed:
      return "UMFPACK_ERROR_ordering_failed";
    default:
      return "UMFPACK status " + std::to_string(status);
  }
}

std::string klu_status_name(int status) {
  switch (status) {
    case KLU_OK:
      return "KLU_OK";
    case KLU_SINGULAR:
      return "KLU_SINGULAR";
    case KLU_OUT_OF_MEMORY:
      return "KLU_OUT_OF_MEMORY";
    case KLU_INVALID:
      return "KLU_INVALID";
    case KLU_TOO_LARGE:
      return "KLU_TOO_LARGE";
    default:
      return "KLU status " + std::to_string(status);
  }
}

[[noreturn]] void fail(const std::string& who, const std::string& what) {
  throw LinearSolverError(who + ": " + what);
}

/// The same for a lack of memory or index range (LinearSolverResourceError).
[[noreturn]] void fail_resource(const std::string& who, const std::string& what) {
  throw LinearSolverResourceError(who + ": " + what);
}

template <class Index>
void check_pattern(const BasicCscMap<Index>& csc, const BlockSparseMatrix& A, const char* who) {
  if (csc.n() == 0 && csc.pattern_id() == 0) fail(who, "factorize() called before analyze()");
  if (A.pattern_id() != csc.pattern_id())
    fail(who, "the matrix pattern differs from the analysed one; call analyze() again");
}

}  // namespace

// --- factory ---------------------------------------------------------------------------------

const std::vector<std::string>& linear_solver_names() {
  static const std::vector<std::string> names{"umfpack", "klu", "ilu0", "schwarz"};
  return names;
}

std::unique_ptr<LinearSolver> make_linear_solver(const std::string& name,
                                                 const LinearSolverOptions& options) {
  if (name == "umfpack") return std::make_unique<UmfpackSolver>();
  if (name == "schwarz")
    return std::make_unique<SchwarzUmfpack>(options.schwarz_parts, options.schwarz_overlap);
  if (name == "klu") return std::make_unique<KluSolver>();
  if (name == "ilu0") return std::make_unique<BlockIlu0>();
  std::string allowed;
  for (const auto& n : linear_solver_names()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown linear solver '" + name + "'; allowed: " + allowed);
}

// --- UMFPACK ---------------------------------------------------------------------------------

UmfpackSolver::UmfpackSolver(int refinement_steps, Ordering ordering,
                             double symmetric_pivot_tolerance)
    : m_control(UMFPACK_CONTROL, 0.0), m_info(UMFPACK_INFO, 0.0) {
  umfpack_dl_defaults(m_control.data());
  m_control[UMFPACK_PRL] = 0;
  m_control[UMFPACK_IRSTEP] = std::max(0, refinement_steps);
  m_control[UMFPACK_ORDERING] =
      ordering == Ordering::metis ? UMFPACK_ORDERING_METIS : UMFPACK_ORDERING_AMD;
  // The symmetric strategy (ordering of A + A', diagonal pivots preferred), always: analyze()
  // sees the pattern before any values exist (all zero), and UMFPACK's automatic choice then
  // finds no nonzero diagonal and takes the unsymmetric strategy (ordering of A'A). On the
  // level-1 bleed mesh that gave 67.2 M factor nonzeros instead of 45.9 M, on the peer mesh
  // 25.6 M instead of 17.4 M (tests/bench/bench_linalg.cpp, docs/performance.md).
  m_control[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_SYMMETRIC;
  m_control[UMFPACK_SYM_PIVOT_TOLERANCE] = symmetric_pivot_tolerance;
}

UmfpackSolver::~UmfpackSolver() {
  free_numeric();
  free_symbolic();
}

void UmfpackSolver::free_numeric() {
  if (m_numeric) umfpack_dl_free_numeric(&m_numeric);
  m_numeric = nullptr;
}

void UmfpackSolver::free_symbolic() {
  if (m_symbolic) umfpack_dl_free_symbolic(&m_symbolic);
  m_symbolic = nullptr;
}

void UmfpackSolver::analyze(const BlockSparseMatrix& A) {
  free_numeric();
  free_symbolic();
  if (A.n_scalar() <= 0) fail("UMFPACK analyze", "empty matrix");
  m_csc = CscMap64(A);
  m_csc.scatter(A);
  const auto status =
      umfpack_dl_symbolic(m_csc.n(), m_csc.n(), m_csc.col_ptr(), m_csc.row_index(), m_csc.values(),
                          &m_symbolic, m_control.data(), m_info.data());
  if (status != UMFPACK_OK) {
    m_symbolic = nullptr;
    if (status == UMFPACK_ERROR_out_of_memory)
      fail_resource("UMFPACK umfpack_dl_symbolic", umfpack_status_name(status));
    fail("UMFPACK umfpack_dl_symbolic", umfpack_status_name(status));
  }
  ++m_stats.n_analyses;
  m_stats.n_factorizations = 0;
}

std::string UmfpackSolver::strategy_used() const {
  if (m_stats.n_analyses == 0) return "";
  switch (static_cast<int>(m_info[UMFPACK_STRATEGY_USED])) {
    case UMFPACK_STRATEGY_SYMMETRIC:
      return "symmetric";
    case UMFPACK_STRATEGY_UNSYMMETRIC:
      return "unsymmetric";
    default:
      return "other";
  }
}

std::string UmfpackSolver::ordering_used() const {
  if (m_stats.n_analyses == 0) return "";
  switch (static_cast<int>(m_info[UMFPACK_ORDERING_USED])) {
    case UMFPACK_ORDERING_METIS:
      return "metis";
    case UMFPACK_ORDERING_AMD:
      // UMFPACK reports AMD for both of its own orderings; the strategy tells them apart.
      return m_info[UMFPACK_STRATEGY_USED] == UMFPACK_STRATEGY_SYMMETRIC ? "amd" : "colamd";
    case UMFPACK_ORDERING_GIVEN:
      return "given";
    case UMFPACK_ORDERING_NONE:
      return "none";
    default:
      return "other";
  }
}

void UmfpackSolver::factorize(const BlockSparseMatrix& A) {
  if (!m_symbolic) fail("UMFPACK factorize", "factorize() called before analyze()");
  check_pattern(m_csc, A, "UMFPACK factorize");
  m_csc.scatter(A);
  free_numeric();
  const auto status = umfpack_dl_numeric(m_csc.col_ptr(), m_csc.row_index(), m_csc.values(),
                                         m_symbolic, &m_numeric, m_control.data(), m_info.data());
  if (status != UMFPACK_OK) {
    free_numeric();
    std::string what = umfpack_status_name(status);
    if (status == UMFPACK_ERROR_out_of_memory) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    " (the analysis estimated a peak of %.1f GB for %lld unknowns; use "
                    "linear_solver = \"schwarz\" with more schwarz_parts, or \"ilu0\")",
                    m_info[UMFPACK_PEAK_MEMORY_ESTIMATE] * m_info[UMFPACK_SIZE_OF_UNIT] / 1e9,
                    static_cast<long long>(m_csc.n()));
      what += buf;
      fail_resource("UMFPACK umfpack_dl_numeric", what);
    }
    fail("UMFPACK umfpack_dl_numeric", what);
  }
  m_stats.nnz_factors = m_info[UMFPACK_LNZ] + m_info[UMFPACK_UNZ];
  m_stats.offdiag_pivots = m_info[UMFPACK_NOFF_DIAG];
  ++m_stats.n_factorizations;
}

void UmfpackSolver::solve(const double* b, double* x) {
  if (!m_numeric) fail("UMFPACK solve", "solve() called before a successful factorize()");
  const auto status =
      umfpack_dl_solve(UMFPACK_A, m_csc.col_ptr(), m_csc.row_index(), m_csc.values(), x, b,
                       m_numeric, m_control.data(), m_info.data());
  if (status != UMFPACK_OK) fail("UMFPACK umfpack_dl_solve", umfpack_status_name(status));
}

// --- KLU -------------------------------------------------------------------------------------

struct KluSolver::Impl {
  klu_common common{};
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;
};

KluSolver::KluSolver(double min_rcond) : m_impl(std::make_unique<Impl>()), m_min_rcond(min_rcond) {
  klu_defaults(&m_impl->common);
}

KluSolver::~KluSolver() {
  release();
}

void KluSolver::release() {
  if (m_impl->numeric) klu_free_numeric(&m_impl->numeric, &m_impl->common);
  if (m_impl->symbolic) klu_free_symbolic(&m_impl->symbolic, &m_impl->common);
  m_impl->numeric = nullptr;
  m_impl->symbolic = nullptr;
}

void KluSolver::analyze(const BlockSparseMatrix& A) {
  release();
  if (A.n_scalar() <= 0) fail("KLU analyze", "empty matrix");
  m_csc = CscMap(A);
  // klu_analyze takes non-const pointers but does not modify the pattern.
  m_impl->symbolic = klu_analyze(m_csc.n(), const_cast<int*>(m_csc.col_ptr()),
                                 const_cast<int*>(m_csc.row_index()), &m_impl->common);
  if (!m_impl->symbolic) {
    const int st = m_impl->common.status;
    if (st == KLU_OUT_OF_MEMORY || st == KLU_TOO_LARGE)
      fail_resource("KLU klu_analyze", klu_status_name(st));
    fail("KLU klu_analyze", klu_status_name(st));
  }
  ++m_stats.n_analyses;
  m_stats.n_factorizations = 0;
}

void KluSolver::factorize(const BlockSparseMatrix& A) {
  if (!m_impl->symbolic) fail("KLU factorize", "factorize() called before analyze()");
  check_pattern(m_csc, A, "KLU factorize");
  m_csc.scatter(A);
  int* Ap = const_cast<int*>(m_csc.col_ptr());
  int* Ai = const_cast<int*>(m_csc.row_index());
  double* Ax = const_cast<double*>(m_csc.values());
  klu_common* c = &m_impl->common;
  bool need_full = m_impl->numeric == nullptr;
  if (!need_full) {
    const int ok = klu_refactor(Ap, Ai, Ax, m_impl->symbolic, m_impl->numeric, c);
    if (!ok || c->status != KLU_OK) {
      need_full = true;
    } else {
      klu_rcond(m_impl->symbolic, m_impl->numeric, c);
      need_full = !(c->rcond >= m_min_rcond);
    }
  }
  if (need_full) {
    if (m_impl->numeric) klu_free_numeric(&m_impl->numeric, c);
    m_impl->numeric = klu_factor(Ap, Ai, Ax, m_impl->symbolic, c);
    if (!m_impl->numeric || c->status != KLU_OK) {
      if (m_impl->numeric) klu_free_numeric(&m_impl->numeric, c);
      m_impl->numeric = nullptr;
      if (c->status == KLU_OUT_OF_MEMORY || c->status == KLU_TOO_LARGE)
        fail_resource("KLU klu_factor", klu_status_name(c->status));
      fail("KLU klu_factor", klu_status_name(c->status));
    }
    ++m_full;
  }
  m_stats.nnz_factors =
      static_cast<double>(m_impl->numeric->lnz) + m_impl->numeric->unz + m_impl->numeric->nzoff;
  ++m_stats.n_factorizations;
}

void KluSolver::solve(const double* b, double* x) {
  if (!m_impl->numeric) fail("KLU solve", "solve() called before a successful factorize()");
  std::memcpy(x, b, sizeof(double) * static_cast<std::size_t>(m_csc.n()));
  if (!klu_solve(m_impl->symbolic, m_impl->numeric, m_csc.n(), 1, x, &m_impl->common))
    fail("KLU klu_solve", klu_status_name(m_impl->common.status));
}

}  // namespace linalg
