/// Pseudo-transient Newton-Krylov solver (equations, policies and references in steady.hpp).
#include "solver/time/steady.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace flow {

// ---------------------------------------------------------------------------------------------
// Options

SteadyOptions SteadyOptions::unsteady_defaults() {
  SteadyOptions d;
  d.cfl_initial = 1e12;
  d.reuse_across_steps = true;
  // 5 orders: over 40 time units of the level-0 bleed case (open-loop input steps 0 -> 0.25 ->
  // 0.5 -> 0, and the PCACi closed loop) the histories of CL, CD and the sensor stay within
  // 1.8e-5 of runs converged to the round-off floor at the same dt (with the forcing cap below;
  // 2.9e-5 with the old cap 1e-3); 4 orders missed 1e-4 by 24x in CL after the channel reopens
  // (2.4e-3), 3 orders by 23x (docs/time-and-ale.md, "Newton stop rule").
  d.orders = 5.0;
  d.max_iterations = 30;
  d.gmres_restart = 60;
  d.gmres_max_iterations = 120;
  // Forcing term between 1e-4 (near the stop rule: the first Newton iterate of a developed step
  // then usually meets the 3-order rule alone) and 1e-3 (far from it: the impulsive start).
  // Measured on the quick PCACi case, 50 steps from the developed flow: fixed 1e-4 took 50
  // Newton and 703 GMRES iterations in 29 s, fixed 1e-3 104 and 1290 in 52 s; the first step of
  // the impulsive start took 26 Newton / 1242 GMRES / 30 factorizations with fixed 1e-4 against
  // 9 / 285 / 4 with fixed 1e-3 (docs/time-and-ale.md).
  d.gmres_tolerance = 1e-4;
  // Loosest 0.1 (1e-3 until session 20): the rule asks for 0.1 target / rms[Rho], which is
  // above 1e-3 only within two orders of the target. With the 5-order rule the second iterate of
  // a developed level-1 step ends 4.6-5 orders down, and the third, capped at 1e-3, took 11-17
  // GMRES iterations to gain the few per cent left; at 0.1 it takes 3-4 (PCACi from t = 40,
  // 2 threads: median 1.29 -> 0.83 s per step; docs/performance.md, session 20).
  d.gmres_tolerance_max = 0.1;
  // The time term keeps the diagonal large, so the difference's rounding noise does not stall
  // GMRES here; the exact product took the same iterations and 8 % more time per step on the
  // quick open case (docs/numerics-steady.md, section 1).
  d.jacobian_vector = "finite_difference";
  d.gmres_density_check = true;
  // Measured on the level-1 closed loop (PCACi, 10 steps from t = 0.78 and from t = 40): the
  // first Newton iterate's update leaves a nonlinear remainder of about 1e-3 of rms[Rho], so
  // the check's extra GMRES passes (to 1e-4) bought nothing; the gate skips them (2.50 -> 1.73 s
  // per step, docs/performance.md). On the open flow the remainder is 4e-5 and the check
  // keeps saving the second iterate.
  d.gmres_density_check_remainder = true;
  // Without a budget a continuation pass ran to gmres_max_iterations (120) twice in those
  // 10 steps (24 s each) with no gain; 10 per pass: 113 -> 71 s.
  d.gmres_density_check_iterations = 10;
  d.line_search = 4;
  d.line_search_cfl = 0.0;
  d.refactor_interval = 50;
  // Off here: the unsteady runs' documented results were measured without it (the time term's
  // diagonal already dominates lambda / CFL there).
  d.refactor_cfl_saturation = 0.0;
  return d;
}

SteadyOptions SteadyOptions::parse(core::Section s) {
  return parse(std::move(s), SteadyOptions{});
}

SteadyOptions SteadyOptions::parse(core::Section s, const SteadyOptions& d) {
  using core::Range;
  SteadyOptions o;
  o.cfl_initial = s.number("cfl_initial", d.cfl_initial, Range::positive(),
                           "initial pseudo-time CFL number CFL_0 of the SER ramp");
  o.cfl_min = s.number("cfl_min", d.cfl_min, Range::positive(),
                       "lower clamp of the CFL; a failed step at cfl_min stops the solver");
  o.cfl_max = s.number("cfl_max", d.cfl_max, Range::positive(),
                       "upper clamp of the CFL (large values give Newton's method)");
  o.ser_exponent =
      s.number("ser_exponent", d.ser_exponent, Range::closed(0.0, 4.0),
               "beta in CFL = CFL_0 (|R_0|/|R_n|)^beta (switched evolution relaxation)");
  o.cfl_cut = s.number("cfl_cut", d.cfl_cut, Range::open(0.0, 1.0),
                       "factor applied to the CFL after a failed or inadmissible step");
  o.cfl_recovery = s.number("cfl_recovery", d.cfl_recovery, Range::at_least(1.0),
                            "growth of the failure penalty per accepted step (capped at 1)");
  o.max_retries =
      static_cast<int>(s.integer("max_retries", d.max_retries, Range::closed(0, 1000),
                                 "consecutive failed steps before the solver gives up"));
  o.min_relaxation =
      s.number("min_relaxation", d.min_relaxation, Range{0.0, 1.0, true, false},
               "smallest under-relaxation factor of the positivity search (halving from 1)");
  o.residual_growth_limit =
      s.number("residual_growth_limit", d.residual_growth_limit,
               Range{1.0, std::numeric_limits<double>::infinity(), true, false},
               "a step that multiplies the density residual norm by more than this is rejected");
  o.max_iterations = static_cast<int>(
      s.integer("max_iterations", d.max_iterations, Range::closed(1, 1e9), "pseudo-time steps"));
  o.orders = s.number("orders", d.orders, Range::positive(),
                      "required drop of the L2 norm of the density residual, orders of magnitude");
  o.residual_reference =
      s.choice("residual_reference", {"max", "first"}, d.residual_reference,
               "reference of the stop rule: the largest density residual seen so far (max) or "
               "the initial one (first); the SER CFL always uses the largest");
  o.residual_floor =
      s.number("residual_floor", d.residual_floor, Range::non_negative(),
               "absolute floor on rms[Rho] (units of the residual: mass per time); 0 disables");
  o.line_search = static_cast<int>(
      s.integer("line_search", d.line_search, Range::closed(0, 30),
                "when an update increases the density residual, halve it up to this many times "
                "and keep the first trial that decreases it (0 = off)"));
  o.line_search_cfl =
      s.number("line_search_cfl", d.line_search_cfl, Range::non_negative(),
               "the line search acts only on steps whose CFL is at least this (0 = on every step)");
  o.linear_solver = s.choice(
      "linear_solver", linalg::linear_solver_names(), d.linear_solver,
      "preconditioner of the Newton systems, built on A/dt + J1: umfpack (exact LU), klu (exact "
      "LU), ilu0 (block ILU(0)), schwarz (restricted additive Schwarz: UMFPACK on "
      "schwarz_parts overlapping subdomains, factored and solved concurrently, one thread each)");
  o.schwarz_parts = static_cast<int>(
      s.integer("schwarz_parts", d.schwarz_parts, Range::closed(1, 64),
                "schwarz: number of subdomains, a power of two (the cells are split by recursive "
                "METIS node bisection); results do not depend on the thread count"));
  if (o.schwarz_parts & (o.schwarz_parts - 1))
    s.fail("schwarz_parts",
           "schwarz_parts = " + std::to_string(o.schwarz_parts) + " is not a power of two",
           "1, 2, 4, 8, 16, 32 or 64");
  o.schwarz_overlap =
      static_cast<int>(s.integer("schwarz_overlap", d.schwarz_overlap, Range::closed(0, 16),
                                 "schwarz: layers of neighbour cells added to each subdomain"));
  o.gmres_restart = static_cast<int>(s.integer("gmres_restart", d.gmres_restart,
                                               Range::closed(1, 1000), "GMRES Krylov dimension"));
  o.gmres_max_iterations =
      static_cast<int>(s.integer("gmres_max_iterations", d.gmres_max_iterations,
                                 Range::closed(1, 100000), "GMRES iterations per linear solve"));
  o.gmres_tolerance = s.number("gmres_tolerance", d.gmres_tolerance, Range::open(0.0, 1.0),
                               "GMRES relative residual tolerance (inexact Newton forcing term); "
                               "with gmres_tolerance_max > 0 the tightest one");
  o.gmres_tolerance_max = s.number(
      "gmres_tolerance_max", d.gmres_tolerance_max, core::Range::closed(0.0, 0.5),
      "loosest forcing term, 0 = fixed gmres_tolerance; otherwise each GMRES solve uses "
      "clamp(0.1 target / rms[Rho], gmres_tolerance, gmres_tolerance_max) with target the "
      "residual of the stop rule: loose far from it, tight on the iterate that should meet it");
  o.row_scaling = s.choice(
      "row_scaling", {"residual", "unknown"}, d.row_scaling,
      "row scaling of the linear system: unknown = each equation's rows divided by the rms of its "
      "unknown, like the columns; residual = divided by the rms of its current residual (every "
      "equation with the same weight; measured worse at impulsive starts, docs/time-and-ale.md)");
  o.jacobian_vector = s.choice(
      "jacobian_vector", {"exact", "finite_difference"}, d.jacobian_vector,
      "Jacobian-vector products of the second-order residual inside GMRES: exact = forward-mode "
      "dual numbers (falls back to finite_difference with the Venkatakrishnan limiter); "
      "finite_difference = (R(U + eps v) - R(U)) / eps, whose rounding noise (about 1e-8 of "
      "the face fluxes) stalls GMRES at large CFL on grids with large far-field faces "
      "(docs/verification-steady.md)");
  o.gmres_density_check = s.boolean(
      "gmres_density_check", d.gmres_density_check,
      "after each GMRES solve whose forcing term is at its tightest (gmres_tolerance), compare "
      "the density rows of its final residual with the forcing term times rms[Rho], and continue "
      "GMRES (at most twice, within gmres_max_iterations) when they miss it");
  o.gmres_density_check_iterations = static_cast<int>(s.integer(
      "gmres_density_check_iterations", d.gmres_density_check_iterations, Range::closed(0, 100000),
      "GMRES iterations per continuation pass of the density check, 0 = only "
      "gmres_max_iterations bounds it; a pass that runs out of them without halving the density "
      "part ends the check"));
  o.gmres_density_check_remainder = s.boolean(
      "gmres_density_check_remainder", d.gmres_density_check_remainder,
      "before the density check continues GMRES, evaluate the residual at the update of its "
      "first pass: skip the check when that update already meets the stop rule, or when the "
      "part of the density residual the linear model misses (the nonlinear remainder) is "
      "itself above the check's goal, so no linear solve can reach it (one residual evaluation)");
  o.refactor_cfl_ratio =
      s.number("refactor_cfl_ratio", d.refactor_cfl_ratio, Range::at_least(1.0),
               "refactor the preconditioner when the CFL changed by more than this factor");
  o.refactor_cfl_saturation = s.number(
      "refactor_cfl_saturation", d.refactor_cfl_saturation, Range::at_least(0.0),
      "CFL above which a change of the CFL no longer triggers a refactorization (the "
      "pseudo-time diagonal lambda/CFL is then negligible against the Jacobian's); 0 = every "
      "change by more than refactor_cfl_ratio refactors");
  o.refactor_interval =
      static_cast<int>(s.integer("refactor_interval", d.refactor_interval, Range::closed(1, 1e9),
                                 "refactor the preconditioner at least every this many steps"));
  o.refactor_gmres_iterations = static_cast<int>(
      s.integer("refactor_gmres_iterations", d.refactor_gmres_iterations, Range::closed(1, 1e9),
                "refactor after a linear solve that needed more GMRES iterations than this"));
  o.reuse_across_steps = s.boolean(
      "reuse_across_steps", d.reuse_across_steps,
      "keep the preconditioner factorization from one physical time step to the next (the policy "
      "above continues; a change of dt or of the BDF order refactors)");
  if (o.cfl_min > o.cfl_max) {
    s.fail("cfl_min",
           "cfl_min = " + std::to_string(o.cfl_min) +
               " exceeds cfl_max = " + std::to_string(o.cfl_max),
           "cfl_min <= cfl_max");
  }
  if (o.gmres_tolerance_max > 0.0 && o.gmres_tolerance_max < o.gmres_tolerance) {
    s.fail("gmres_tolerance_max",
           "gmres_tolerance_max = " + std::to_string(o.gmres_tolerance_max) +
               " is below gmres_tolerance = " + std::to_string(o.gmres_tolerance),
           "0, or gmres_tolerance <= gmres_tolerance_max <= 0.5");
  }
  if (o.cfl_initial < o.cfl_min || o.cfl_initial > o.cfl_max) {
    s.fail("cfl_initial",
           "cfl_initial = " + std::to_string(o.cfl_initial) + " lies outside [cfl_min, cfl_max]",
           "cfl_min <= cfl_initial <= cfl_max");
  }
  s.finish();
  return o;
}

// ---------------------------------------------------------------------------------------------
// Pure policies

bool refactor_due(const RefactorHistory& h, double cfl, const SteadyOptions& o, double time_scale) {
  if (!h.have_factorization || h.last_step_failed) return true;
  if (std::abs(time_scale - h.time_scale_at_factorization) >
      1e-9 * std::max(std::abs(time_scale), std::abs(h.time_scale_at_factorization)))
    return true;
  // Above the saturation CFL the pseudo-time diagonal (lambda / CFL) is too small against the
  // Jacobian's to change the preconditioner: CFLs beyond it count as equal.
  const double cap = o.refactor_cfl_saturation > 0.0 ? o.refactor_cfl_saturation
                                                     : std::numeric_limits<double>::infinity();
  const double c1 = std::min(cfl, cap), c0 = std::min(h.cfl_at_factorization, cap);
  const double ratio = c1 > c0 ? c1 / c0 : c0 / c1;
  if (ratio > o.refactor_cfl_ratio) return true;
  if (h.steps_since_factorization >= o.refactor_interval) return true;
  if (!h.last_gmres_converged || h.last_gmres_iterations > o.refactor_gmres_iterations) return true;
  return false;
}

void encode_refactor_history(const RefactorHistory& h, std::vector<double>& reals,
                             std::vector<std::int64_t>& ints) {
  reals = {h.cfl_at_factorization, h.time_scale_at_factorization};
  ints = {h.have_factorization ? 1 : 0, h.last_step_failed ? 1 : 0, h.steps_since_factorization,
          h.last_gmres_iterations, h.last_gmres_converged ? 1 : 0};
}

RefactorHistory decode_refactor_history(const std::vector<double>& reals,
                                        const std::vector<std::int64_t>& ints) {
  if (reals.size() != 2 || ints.size() != 5)
    throw std::invalid_argument(
        "the refactorization history has " + std::to_string(reals.size()) + " reals and " +
        std::to_string(ints.size()) +
        " integers, expected 2 (cfl_at_factorization, time_scale_at_factorization) and 5 "
        "(have_factorization, last_step_failed, steps_since_factorization, "
        "last_gmres_iterations, last_gmres_converged)");
  const char* flag_names[] = {"have_factorization", "last_step_failed", nullptr, nullptr,
                              "last_gmres_converged"};
  for (int k : {0, 1, 4})
    if (ints[k] != 0 && ints[k] != 1)
      throw std::invalid_argument(std::string(flag_names[k]) + " = " + std::to_string(ints[k]) +
                                  " (allowed: 0 or 1)");
  const char* count_names[] = {nullptr, nullptr, "steps_since_factorization",
                               "last_gmres_iterations"};
  for (int k : {2, 3})
    if (ints[k] < 0 || ints[k] > std::numeric_limits<int>::max())
      throw std::invalid_argument(std::string(count_names[k]) + " = " + std::to_string(ints[k]) +
                                  " (allowed: 0 to " +
                                  std::to_string(std::numeric_limits<int>::max()) + ")");
  RefactorHistory h;
  h.have_factorization = ints[0] == 1;
  h.last_step_failed = ints[1] == 1;
  h.steps_since_factorization = static_cast<int>(ints[2]);
  h.last_gmres_iterations = static_cast<int>(ints[3]);
  h.last_gmres_converged = ints[4] == 1;
  h.cfl_at_factorization = reals[0];
  h.time_scale_at_factorization = reals[1];
  if (!std::isfinite(reals[0]) || reals[0] < 0.0 || (h.have_factorization && reals[0] == 0.0))
    throw std::invalid_argument(
        "cfl_at_factorization = " + fmt::format("{}", reals[0]) +
        (h.have_factorization ? " (must be finite and > 0)" : " (must be finite and >= 0)"));
  if (!std::isfinite(reals[1]) || reals[1] < 0.0)
    throw std::invalid_argument("time_scale_at_factorization = " + fmt::format("{}", reals[1]) +
                                " (must be finite and >= 0)");
  return h;
}

double ser_cfl(double norm_ref, double norm, double penalty, const SteadyOptions& o) {
  double cfl = o.cfl_max;
  if (std::isfinite(norm) && norm > 0.0) {
    cfl = penalty * o.cfl_initial * std::pow(norm_ref / norm, o.ser_exponent);
  } else {
    cfl = penalty * o.cfl_max;
  }
  if (!std::isfinite(cfl)) cfl = o.cfl_max;
  return std::clamp(cfl, o.cfl_min, o.cfl_max);
}

std::vector<std::string> residual_names(int n_var) {
  if (n_var == 4) return {"rms[Rho]", "rms[RhoU]", "rms[RhoV]", "rms[RhoE]"};
  if (n_var == 5) return {"rms[Rho]", "rms[RhoU]", "rms[RhoV]", "rms[RhoE]", "rms[nu]"};
  std::vector<std::string> v;
  for (int k = 0; k < n_var; ++k) v.push_back("rms[Eq" + std::to_string(k) + "]");
  return v;
}

// ---------------------------------------------------------------------------------------------
// Solver

namespace {

linalg::GmresOptions gmres_options(const SteadyOptions& o) {
  linalg::GmresOptions g;
  g.restart = o.gmres_restart;
  g.max_iterations = o.gmres_max_iterations;
  g.rel_tol = o.gmres_tolerance;
  g.abs_tol = 0.0;
  return g;
}

/// The forcing term of this linear solve (SteadyOptions::gmres_tolerance_max).
double forcing_term(const SteadyOptions& o, double norm, double target) {
  if (o.gmres_tolerance_max <= 0.0 || !(norm > 0.0)) return o.gmres_tolerance;
  return std::clamp(0.1 * target / norm, o.gmres_tolerance, o.gmres_tolerance_max);
}

bool all_finite(const Eigen::VectorXd& v) {
  return v.allFinite();
}

/// M_s^{-1} = S^{-1} M^{-1} D for the column (unknown) scaling S and the row scaling D.
class ScaledPreconditioner final : public linalg::LinearSolver {
 public:
  ScaledPreconditioner(linalg::LinearSolver& m, const Eigen::VectorXd& scale,
                       const Eigen::VectorXd& row)
      : m_m(m), m_s(scale), m_d(row), m_t(scale.size()) {}
  void analyze(const linalg::BlockSparseMatrix& A) override { m_m.analyze(A); }
  void factorize(const linalg::BlockSparseMatrix& A) override { m_m.factorize(A); }
  void solve(const double* b, double* x) override {
    const Eigen::Index n = m_s.size();
    Eigen::Map<const Eigen::VectorXd> bb(b, n);
    m_t = m_d.cwiseProduct(bb);
    m_m.solve(m_t.data(), x);
    Eigen::Map<Eigen::VectorXd> xx(x, n);
    xx.array() /= m_s.array();
  }
  std::string name() const override { return m_m.name(); }
  linalg::FactorStats stats() const override { return m_m.stats(); }

 private:
  linalg::LinearSolver& m_m;
  const Eigen::VectorXd& m_s;
  const Eigen::VectorXd& m_d;
  Eigen::VectorXd m_t;
};

}  // namespace

namespace {

/// Per-equation rms over the cells of v (cell-major, n_var per cell); with `merge_momentum` the
/// two momentum components share the rms of the vector. Also returns the largest of them.
std::vector<double> equation_rms(const Eigen::VectorXd& v, int n_var, bool merge_momentum,
                                 double& largest) {
  const Eigen::Index nc = n_var > 0 ? v.size() / n_var : 0;
  std::vector<double> s(n_var, 0.0);
  for (Eigen::Index i = 0; i < nc; ++i)
    for (int k = 0; k < n_var; ++k) s[k] += v[i * n_var + k] * v[i * n_var + k];
  if (merge_momentum && (n_var == 4 || n_var == 5)) s[1] = s[2] = s[1] + s[2];
  largest = 0.0;
  for (int k = 0; k < n_var; ++k) {
    s[k] = std::sqrt(s[k] / std::max<Eigen::Index>(nc, 1));
    largest = std::max(largest, s[k]);
  }
  return s;
}

/// scale_i = max(s_k, floor) for unknown i of equation k.
void fill_scale(const std::vector<double>& s, double floor, Eigen::Index n,
                Eigen::VectorXd& scale) {
  const int n_var = static_cast<int>(s.size());
  const Eigen::Index nc = n_var > 0 ? n / n_var : 0;
  scale.resize(n);
  for (Eigen::Index i = 0; i < nc; ++i)
    for (int k = 0; k < n_var; ++k) scale[i * n_var + k] = std::max(s[k], floor);
}

}  // namespace

void scale_unknowns(const Eigen::VectorXd& U, int n_var, Eigen::VectorXd& scale) {
  double smax = 0.0;
  // Momentum components share the magnitude of the vector.
  const std::vector<double> s = equation_rms(U, n_var, true, smax);
  fill_scale(s, smax > 0.0 ? 1e-300 + 1e-14 * smax : 1.0, U.size(), scale);
}

void scale_rows(const Eigen::VectorXd& F, int n_var, Eigen::VectorXd& scale) {
  double dmax = 0.0;
  const std::vector<double> d = equation_rms(F, n_var, false, dmax);
  if (dmax > 0.0)
    fill_scale(d, 1e-300 + 1e-14 * dmax, F.size(), scale);
  else
    scale = Eigen::VectorXd::Ones(F.size());
}

NewtonKrylovSolver::NewtonKrylovSolver(DiscreteSystem& system, SteadyOptions options)
    : NewtonKrylovSolver(system, options,
                         linalg::make_linear_solver(options.linear_solver,
                                                    {.schwarz_parts = options.schwarz_parts,
                                                     .schwarz_overlap = options.schwarz_overlap})) {
}

NewtonKrylovSolver::NewtonKrylovSolver(DiscreteSystem& system, SteadyOptions options,
                                       std::unique_ptr<linalg::LinearSolver> preconditioner)
    : m_sys(system),
      m_opt(std::move(options)),
      m_prec(std::move(preconditioner)),
      m_gmres(gmres_options(m_opt)) {
  if (!m_prec) throw std::invalid_argument("NewtonKrylovSolver: the preconditioner is null");
}

bool NewtonKrylovSolver::evaluate(const Eigen::VectorXd& U, const TimeTerm* time,
                                  Eigen::VectorXd& F, Eigen::VectorXd& R, std::string* where) {
  m_sys.residual(U, R);
  ++m_residual_evals;
  F = R;
  if (time) {
    if (time->diag.size() > 0) F.array() += time->diag.array() * U.array();
    if (time->rhs.size() > 0) F += time->rhs;
  }
  if (all_finite(F)) return true;
  if (where) {
    const int nv = m_sys.n_var();
    for (Eigen::Index j = 0; j < F.size(); ++j) {
      if (!std::isfinite(F[j])) {
        const std::string col = residual_names(nv)[j % nv];
        *where = "non-finite residual at " + m_sys.describe_cell(static_cast<int>(j / nv)) +
                 ", equation " + std::to_string(j % nv) + " (" + col.substr(4, col.size() - 5) +
                 ")";
        break;
      }
    }
  }
  return false;
}

void NewtonKrylovSolver::rms_per_equation(const Eigen::VectorXd& F,
                                          std::vector<double>& rms) const {
  const int nv = m_sys.n_var();
  const int nc = m_sys.n_cells();
  rms.assign(nv, 0.0);
  for (int i = 0; i < nc; ++i)
    for (int k = 0; k < nv; ++k) rms[k] += F[i * nv + k] * F[i * nv + k];
  for (int k = 0; k < nv; ++k) rms[k] = std::sqrt(rms[k] / std::max(nc, 1));
}

void NewtonKrylovSolver::ensure_analyzed() {
  if (m_analyzed) return;
  const int nv = m_sys.n_var();
  const int nc = m_sys.n_cells();
  m_jac = m_sys.pattern();
  if (m_jac.n_rows() != nc || m_jac.block_size() != nv)
    throw std::invalid_argument("NewtonKrylovSolver: pattern() is " +
                                std::to_string(m_jac.n_rows()) + " x block " +
                                std::to_string(m_jac.block_size()) + ", expected " +
                                std::to_string(nc) + " x block " + std::to_string(nv));
  m_prec->analyze(m_jac);
  m_analyzed = true;
}

const std::vector<double>& NewtonKrylovSolver::factorized_matrix() const {
  static const std::vector<double> none;
  return m_hist.have_factorization ? m_jac.values() : none;
}

std::size_t NewtonKrylovSolver::matrix_values() {
  ensure_analyzed();
  return m_jac.values().size();
}

void NewtonKrylovSolver::restore_factorization(const RefactorHistory& history,
                                               const std::vector<double>& matrix) {
  ensure_analyzed();
  if (!history.have_factorization) {
    if (!matrix.empty())
      throw std::invalid_argument("a matrix of " + std::to_string(matrix.size()) +
                                  " values without a kept factorization (expected none)");
    m_hist = history;
    return;
  }
  if (matrix.size() != m_jac.values().size())
    throw std::invalid_argument("the factorized matrix has " + std::to_string(matrix.size()) +
                                " values, this system's pattern has " +
                                std::to_string(m_jac.values().size()));
  for (std::size_t i = 0; i < matrix.size(); ++i)
    if (!std::isfinite(matrix[i]))
      throw std::invalid_argument("the factorized matrix has a non-finite value at [" +
                                  std::to_string(i) + "]");
  m_hist = RefactorHistory{};  // no kept factorization until this one succeeds
  m_jac.values() = matrix;
  m_prec->factorize(m_jac);
  m_hist = history;
}

SteadyResult NewtonKrylovSolver::solve(Eigen::VectorXd& U, const TimeTerm* time,
                                       const SteadyMonitor& monitor) {
  return solve_impl(U, nullptr, time, monitor);
}

SteadyResult NewtonKrylovSolver::solve_from(Eigen::VectorXd& U, const Eigen::VectorXd& start,
                                            const TimeTerm* time, const SteadyMonitor& monitor) {
  if (start.size() != U.size())
    throw std::invalid_argument("NewtonKrylovSolver::solve_from: the start state has " +
                                std::to_string(start.size()) + " entries, U has " +
                                std::to_string(U.size()));
  return solve_impl(U, &start, time, monitor);
}

SteadyResult NewtonKrylovSolver::solve_impl(Eigen::VectorXd& U, const Eigen::VectorXd* start,
                                            const TimeTerm* time, const SteadyMonitor& monitor) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const int n = m_sys.n_unknowns();
  const int nv = m_sys.n_var();
  const int nc = m_sys.n_cells();
  if (U.size() != n)
    throw std::invalid_argument("NewtonKrylovSolver::solve: U has " + std::to_string(U.size()) +
                                " entries, the system has " + std::to_string(n) + " unknowns");
  if (time && ((time->diag.size() != 0 && time->diag.size() != n) ||
               (time->rhs.size() != 0 && time->rhs.size() != n)))
    throw std::invalid_argument(
        "NewtonKrylovSolver::solve: time term sizes (" + std::to_string(time->diag.size()) + ", " +
        std::to_string(time->rhs.size()) + ") differ from " + std::to_string(n) + " unknowns");
  int bad_cell = -1;
  if (!m_sys.admissible(U, &bad_cell))
    throw SteadySolverError("steady solver: the initial state is not admissible at " +
                            m_sys.describe_cell(bad_cell));

  ensure_analyzed();
  m_residual_evals = 0;
  m_jacobian_vector_evals = 0;

  SteadyResult res;
  Eigen::VectorXd F(n);
  m_r.resize(n);
  m_rp.resize(n);
  m_up.resize(n);
  m_diag.resize(n);
  m_dU.resize(n);
  m_rhs.resize(n);
  m_trial.resize(n);
  m_ftrial.resize(n);

  std::string where;
  if (!evaluate(U, time, F, m_r, &where))
    throw SteadySolverError("steady solver: the initial residual is not finite (" + where + ")");

  std::vector<double> rms;
  rms_per_equation(F, rms);
  const double norm0 = rms[0];
  double norm = norm0;
  if (start) {
    // The predictor: kept when admissible, finite and below U's density residual. The
    // reference of the stop rule stays norm0 (U's), so the absolute target is unchanged.
    m_trial = *start;
    std::string w;
    bool evaluated = false;
    if (all_finite(m_trial) && m_sys.admissible(m_trial, &bad_cell) &&
        (evaluated = true, evaluate(m_trial, time, m_ftrial, m_rp, &w))) {
      std::vector<double> rms_p;
      rms_per_equation(m_ftrial, rms_p);
      res.predictor_ratio = norm0 > 0.0 ? rms_p[0] / norm0 : 0.0;
      if (rms_p[0] < norm0) {
        res.predictor_used = true;
        m_base = U;
        U = m_trial;
        std::swap(F, m_ftrial);
        std::swap(m_r, m_rp);
        rms = rms_p;
        norm = rms[0];
      }
    }
    // The system keeps per-evaluation state: evaluate U again when the predictor was refused
    // after its evaluation.
    if (!res.predictor_used && evaluated && !evaluate(U, time, F, m_r, &where))
      throw SteadySolverError("steady solver: the initial residual is not finite (" + where + ")");
  }
  const double ref0 = std::max(norm0, m_opt.reference_norm);
  double norm_max = ref0;
  const bool ref_first = m_opt.residual_reference == "first";
  const double factor = std::pow(10.0, -m_opt.orders);
  const auto reference = [&] { return ref_first ? ref0 : norm_max; };
  const auto ratio = [](double a, double b) { return b > 0.0 ? a / b : 0.0; };

  SteadyIterate rec;
  rec.iteration = 0;
  rec.cfl = ser_cfl(norm_max, norm, 1.0, m_opt);
  rec.rms = rms;
  rec.wall_time = elapsed();
  rec.predictor_ratio = res.predictor_ratio;
  res.history.push_back(rec);
  if (monitor) monitor(rec);

  const auto target = [&] { return std::max(factor * reference(), m_opt.residual_floor); };
  const auto done = [&] { return norm <= factor * reference() || norm <= m_opt.residual_floor; };

  if (!m_opt.reuse_across_steps) m_hist = RefactorHistory{};
  RefactorHistory& hist = m_hist;
  const double time_scale = !time                   ? 0.0
                            : time->scale != 0.0    ? time->scale
                            : time->diag.size() > 0 ? time->diag.sum()
                                                    : 0.0;
  double penalty = 1.0;
  int consecutive_failures = 0;
  const double sqrt_eps = std::sqrt(std::numeric_limits<double>::epsilon());

  while (!done() && res.iterations < m_opt.max_iterations) {
    const double cfl = ser_cfl(norm_max, norm, penalty, m_opt);
    std::string failure;

    // Diagonal: lambda_i / CFL (= A_i / dtau_i) plus the time term.
    m_sys.spectral_radius(U, m_lambda);
    for (int i = 0; i < nc && failure.empty(); ++i) {
      if (!(m_lambda[i] > 0.0) || !std::isfinite(m_lambda[i])) {
        failure = "spectral radius " + std::to_string(m_lambda[i]) + " at " +
                  m_sys.describe_cell(i) + " is not positive and finite";
      }
      for (int k = 0; k < nv; ++k) m_diag[i * nv + k] = m_lambda[i] / cfl;
    }
    if (time && time->diag.size() > 0) m_diag += time->diag;

    bool refactored = false;
    if (failure.empty() && refactor_due(hist, cfl, m_opt, time_scale)) {
      m_sys.jacobian(U, m_jac);
      for (int i = 0; i < nc; ++i) {
        double* blk = m_jac.block(m_jac.diag_slot(i));
        for (int k = 0; k < nv; ++k) blk[k * nv + k] += m_diag[i * nv + k];
      }
      try {
        m_prec->factorize(m_jac);
        refactored = true;
        ++res.factorizations;
        hist.have_factorization = true;
        hist.cfl_at_factorization = cfl;
        hist.time_scale_at_factorization = time_scale;
        hist.steps_since_factorization = 0;
      } catch (const linalg::LinearSolverResourceError& e) {
        // Out of memory: a smaller CFL gives a matrix of the same pattern and fill.
        hist.have_factorization = false;
        throw SteadyResourceError(std::string("steady solver: step ") +
                                  std::to_string(res.iterations + 1) +
                                  ": the preconditioner factorization failed for lack of "
                                  "resources, which no retry at a smaller CFL changes: " +
                                  e.what());
      } catch (const linalg::LinearSolverError& e) {
        hist.have_factorization = false;
        failure = std::string("preconditioner factorization failed: ") + e.what();
      }
    }

    int lin_its = 0;
    double step_forcing = 0.0, step_density_ratio = 0.0, first_density_ratio = 0.0;
    double remainder_ratio = 0.0;
    int first_lin_its = 0;
    DensityCheck density_check = DensityCheck::off;
    if (failure.empty()) {
      // Scaled system D^-1 A S y = -D^-1 F, dU = S y (file comment).
      scale_unknowns(U, nv, m_scale);
      if (m_opt.row_scaling == "residual")
        scale_rows(F, nv, m_row);
      else
        m_row = m_scale;
      const double unorm = U.cwiseQuotient(m_scale).norm();
      const bool exact_jv = m_opt.jacobian_vector == "exact";
      const linalg::LinearOperator op = [&](const double* x, double* y) {
        Eigen::Map<const Eigen::VectorXd> ys(x, n);
        Eigen::Map<Eigen::VectorXd> w(y, n);
        const double ynorm = ys.norm();
        if (ynorm == 0.0) {
          w.setZero();
          return;
        }
        m_v = m_scale.cwiseProduct(ys);
        if (exact_jv && m_sys.jacobian_vector(U, m_v, m_rp)) {
          ++m_jacobian_vector_evals;
          w = (m_diag.cwiseProduct(m_v) + m_rp).cwiseQuotient(m_row);
          return;
        }
        const double eps = sqrt_eps * (1.0 + unorm) / ynorm;
        m_up = U + eps * m_v;
        m_sys.residual(m_up, m_rp);
        ++m_residual_evals;
        w = (m_diag.cwiseProduct(m_v) + (m_rp - m_r) / eps).cwiseQuotient(m_row);
      };
      ScaledPreconditioner prec(*m_prec, m_scale, m_row);
      m_rhs = -F.cwiseQuotient(m_row);
      m_dU.setZero();
      const double eta = forcing_term(m_opt, norm, target());
      m_gmres.set_relative_tolerance(eta);
      m_gmres.set_max_iterations(m_opt.gmres_max_iterations);
      linalg::GmresResult g = m_gmres.solve(n, op, &prec, m_rhs.data(), m_dU.data());
      lin_its = g.iterations;
      // rms over the cells of the density rows of the unscaled linear residual D r_s.
      const auto density_part = [&] {
        const double* r = m_gmres.last_residual();
        double sum = 0.0;
        for (int i = 0; i < nc; ++i) {
          const double v = r[static_cast<std::size_t>(i) * nv] * m_row[i * nv];
          sum += v * v;
        }
        return std::sqrt(sum / std::max(nc, 1));
      };
      double achieved = density_part();
      first_lin_its = lin_its;
      first_density_ratio = norm > 0.0 ? achieved / norm : 0.0;
      step_forcing = eta;
      // Only on iterates whose forcing term is at its tightest (those expected to meet the stop
      // rule): far from it (the impulsive start) the check made Newton stagnate (steady.hpp).
      if (m_opt.gmres_density_check && eta <= m_opt.gmres_tolerance) {
        const double goal = eta * norm;
        density_check = achieved > goal ? DensityCheck::ran : DensityCheck::not_needed;
        if (density_check == DensityCheck::ran && m_opt.gmres_density_check_remainder) {
          // Evaluate the first pass's update: its density residual and the part the linear
          // model does not see, F(U + dU) - (F + A dU) = F(U + dU) + D r_s (r_s = GMRES's
          // residual of the scaled system). A remainder above the goal is out of reach of a
          // better linear solve, and an update that already meets the stop rule needs none.
          m_trial = U + m_scale.cwiseProduct(m_dU);
          std::string w;
          if (all_finite(m_trial) && m_sys.admissible(m_trial, &bad_cell) &&
              evaluate(m_trial, time, m_ftrial, m_rp, &w)) {
            const double* r = m_gmres.last_residual();
            double sf = 0.0, sr = 0.0;
            for (int i = 0; i < nc; ++i) {
              const double ft = m_ftrial[static_cast<Eigen::Index>(i) * nv];
              const double rem = ft + r[static_cast<std::size_t>(i) * nv] * m_row[i * nv];
              sf += ft * ft;
              sr += rem * rem;
            }
            const double trial_rms = std::sqrt(sf / std::max(nc, 1));
            const double rem_rms = std::sqrt(sr / std::max(nc, 1));
            remainder_ratio = norm > 0.0 ? rem_rms / norm : 0.0;
            if (trial_rms <= target())
              density_check = DensityCheck::skipped_met;
            else if (rem_rms >= goal)
              density_check = DensityCheck::skipped_remainder;
          }
        }
        for (int pass = 0; pass < 2 && density_check == DensityCheck::ran && achieved > goal &&
                           lin_its < m_opt.gmres_max_iterations;
             ++pass) {
          m_gmres.set_relative_tolerance(std::max(0.5 * goal / achieved, 1e-12));
          int budget = m_opt.gmres_max_iterations - lin_its;
          if (m_opt.gmres_density_check_iterations > 0)
            budget = std::min(budget, m_opt.gmres_density_check_iterations);
          m_gmres.set_max_iterations(budget);
          g = m_gmres.solve(n, op, &prec, m_rhs.data(), m_dU.data());
          lin_its += g.iterations;
          const double now = density_part();
          const bool progress = now <= 0.5 * achieved;
          achieved = now;
          if (!progress) break;  // at the noise floor of the finite-difference products
        }
      }
      step_density_ratio = norm > 0.0 ? achieved / norm : 0.0;
      m_dU.array() *= m_scale.array();
      res.linear_iterations += lin_its;
      hist.steps_since_factorization += 1;
      hist.last_gmres_iterations = lin_its;
      hist.last_gmres_converged = g.converged;
      if (!all_finite(m_dU)) failure = "the Newton update is not finite (GMRES)";
    }

    // Positivity: halve alpha until U + alpha dU is admissible.
    double alpha = 1.0;
    if (failure.empty()) {
      for (;;) {
        m_trial = U + alpha * m_dU;
        if (all_finite(m_trial) && m_sys.admissible(m_trial, &bad_cell)) break;
        alpha *= 0.5;
        if (alpha < m_opt.min_relaxation) {
          failure = "inadmissible state at " + m_sys.describe_cell(bad_cell) +
                    " even with under-relaxation " + std::to_string(2.0 * alpha);
          break;
        }
      }
    }
    double trial_norm = norm;
    std::vector<double> trial_rms;
    if (failure.empty()) {
      // A gate that skipped the density check evaluated this very state (U + dU, alpha = 1).
      const bool evaluated = alpha == 1.0 && (density_check == DensityCheck::skipped_met ||
                                              density_check == DensityCheck::skipped_remainder);
      if (!evaluated && !evaluate(m_trial, time, m_ftrial, m_rp, &where)) {
        failure = where;
      } else {
        rms_per_equation(m_ftrial, trial_rms);
        trial_norm = trial_rms[0];
        // Backtracking: halve the update while it increases the residual; keep the best
        // admissible trial.
        double a2 = alpha;
        bool last_is_best = true;
        // Only in the terminal (Newton) phase of the pseudo-time continuation: early on the
        // residual may rightly grow (an impulsive start), and halving those steps stalls the
        // ramp (flat plate 137x97 with GMRES to 1e-2: 51 -> 93 steps without the gate).
        const bool ls_on = cfl >= m_opt.line_search_cfl;
        for (int ls = 0; ls_on && ls < m_opt.line_search && !(trial_norm < norm); ++ls) {
          a2 *= 0.5;
          m_trial2 = U + a2 * m_dU;
          if (!all_finite(m_trial2) || !m_sys.admissible(m_trial2, &bad_cell)) break;
          std::string w2;
          if (!evaluate(m_trial2, time, m_ftrial2, m_rp2, &w2)) break;
          std::vector<double> rms2;
          rms_per_equation(m_ftrial2, rms2);
          last_is_best = rms2[0] < trial_norm;
          if (last_is_best) {
            alpha = a2;
            std::swap(m_trial, m_trial2);
            std::swap(m_ftrial, m_ftrial2);
            std::swap(m_rp, m_rp2);
            trial_rms = rms2;
            trial_norm = rms2[0];
          }
        }
        // The system keeps per-evaluation state: evaluate the kept trial again if another one
        // was evaluated after it.
        if (!last_is_best && !evaluate(m_trial, time, m_ftrial, m_rp, &where)) failure = where;
        if (failure.empty() && !(trial_norm <= m_opt.residual_growth_limit * norm)) {
          std::ostringstream os;
          os << "the density residual grew from " << norm << " to " << trial_norm
             << " (residual_growth_limit " << m_opt.residual_growth_limit << ")";
          failure = os.str();
        }
      }
    }

    // The monitor record of this iterate (accepted, or abandoned with the predictor).
    const auto record = [&](bool abandoned) {
      rec = SteadyIterate{};
      rec.iteration = res.iterations;
      rec.cfl = cfl;
      rec.rms = rms;
      rec.relative_drop = ratio(norm, reference());
      rec.drop_from_first = ratio(norm, norm0);
      rec.drop_from_max = ratio(norm, norm_max);
      rec.linear_iterations = lin_its;
      rec.forcing = step_forcing;
      rec.linear_density_ratio = step_density_ratio;
      rec.linear_iterations_first = first_lin_its;
      rec.linear_density_ratio_first = first_density_ratio;
      rec.density_check = density_check;
      rec.density_remainder_ratio = remainder_ratio;
      rec.refactored = refactored;
      rec.relaxation = alpha;
      rec.failed_attempts = consecutive_failures;
      rec.predictor_abandoned = abandoned;
      rec.wall_time = elapsed();
      consecutive_failures = 0;
      res.history.push_back(rec);
      if (monitor) monitor(rec);
    };

    if (res.predictor_used && !res.predictor_abandoned && (!failure.empty() || alpha < 1.0)) {
      // The predictor lies outside Newton's basin (an input that changes its ramp, e.g. a
      // channel that stops closing, bends the trajectory the extrapolation follows): go back
      // to U once, at the cost of this iterate, instead of stagnating into a failed step.
      res.predictor_abandoned = true;
      ++res.iterations;
      std::swap(U, m_base);
      if (!evaluate(U, time, F, m_r, &where))
        throw SteadySolverError("steady solver: the residual of the start state is not finite (" +
                                where + ")");
      rms_per_equation(F, rms);
      norm = rms[0];
      penalty = 1.0;
      consecutive_failures = 0;
      record(true);
      continue;
    }

    if (!failure.empty()) {
      ++res.failed_steps;
      ++consecutive_failures;
      hist.last_step_failed = true;
      if (consecutive_failures > m_opt.max_retries || cfl <= m_opt.cfl_min * (1.0 + 1e-9)) {
        std::ostringstream os;
        os << "steady solver: step " << res.iterations + 1 << " failed " << consecutive_failures
           << " time(s) in a row, last at CFL " << cfl << " (cfl_min " << m_opt.cfl_min
           << ", max_retries " << m_opt.max_retries << "): " << failure;
        throw SteadySolverError(os.str());
      }
      penalty *= m_opt.cfl_cut;
      continue;
    }

    // Accept.
    std::swap(U, m_trial);
    std::swap(F, m_ftrial);
    std::swap(m_r, m_rp);
    norm = trial_norm;
    norm_max = std::max(norm_max, norm);
    rms = trial_rms;
    penalty = std::min(1.0, penalty * m_opt.cfl_recovery);
    hist.last_step_failed = false;
    ++res.iterations;
    if (m_update && m_update(U)) {
      // The system changed with the state (a point-vortex far field took the new CL): the
      // residual of the accepted state is evaluated again, so the stop rule and the next step
      // see the current system.
      std::string w;
      if (!evaluate(U, time, F, m_r, &w))
        throw SteadySolverError(
            "steady solver: the residual after the system update is not "
            "finite (" +
            w + ")");
      rms_per_equation(F, rms);
      norm = rms[0];
      norm_max = std::max(norm_max, norm);
    }

    record(false);
  }

  res.converged = done();
  res.rms = rms;
  res.relative_drop = ratio(norm, reference());
  res.drop_from_first = ratio(norm, norm0);
  res.drop_from_max = ratio(norm, norm_max);
  res.residual_evaluations = m_residual_evals;
  res.jacobian_vector_evaluations = m_jacobian_vector_evals;
  return res;
}

SteadyResult solve_steady(DiscreteSystem& system, Eigen::VectorXd& U, const SteadyOptions& options,
                          const SteadyMonitor& monitor, const SystemUpdate& update) {
  NewtonKrylovSolver solver(system, options);
  solver.set_system_update(update);
  return solver.solve(U, nullptr, monitor);
}

}  // namespace flow
