#pragma once
/// Newton-Krylov solver with pseudo-transient continuation (PTC) for F(U) = 0, where
///
///     F(U) = c .* U + g + R(U),
///
/// R is the semi-discrete residual of a flow::DiscreteSystem and (c, g) an optional linear
/// "time term" (c = 0, g = 0 for a steady state; for BDF2 dual time stepping
/// c_i = 3 A_i^{n+1} / (2 dt), g_i = -(4 A_i^n U_i^n - A_i^{n-1} U_i^{n-1}) / (2 dt)).
///
/// Each pseudo-time step solves the linearised implicit-Euler system
///
///     (D + c + J) dU = -F(U),     D_i = A_i / dtau_i = lambda_i / CFL,
///
/// with local pseudo-time steps dtau_i = CFL A_i / lambda_i (lambda_i from
/// DiscreteSystem::spectral_radius), J = dR/dU of the full second-order scheme applied
/// matrix-free (`jacobian_vector`): exactly, by DiscreteSystem::jacobian_vector (dual numbers;
/// the [steady] default), or as a forward finite-difference directional derivative
///
///     J v ~ (R(U + eps v) - R(U)) / eps,   eps = sqrt(eps_mach) (1 + ||U||_2) / ||v||_2
///
/// (Knoll & Keyes, J. Comput. Phys. 193:357-397, 2004, eq. 14; the [time.newton] default), by
/// restarted right-preconditioned GMRES (linalg::Gmres). The difference carries rounding noise
/// of about eps_mach / eps of each cell's face fluxes, which stalls GMRES at large CFL on grids
/// with large far-field faces (docs/numerics-steady.md, section 1).
///
/// Variable scaling: the unknowns differ by orders of magnitude (RANS-SA: rho ~ 1, rho E ~ 50,
/// rho nu_tilde ~ 1e-7 .. 1e-4), so GMRES solves the similar system
///
///     (D^-1 A S) y = -D^-1 F,   dU = S y,   S = diag(s_k) per equation (scale_unknowns),
///
/// D = diag(d_k) the row scaling (`row_scaling`): by default d_k = rms over the cells of the
/// row scaling `row_scaling`: "unknown" (default) D = S; "residual" d_k = rms over the cells of
/// the current residual of equation k (scale_rows), every equation with the same weight in the
/// GMRES norm. With D = S the norm is dominated by the SA rows: on the peer mesh a forcing term
/// of 1e-4 ended GMRES after 2 iterations with the density residual of the linear system down
/// by only 2.2e-3, so developed steps needed a second Newton iterate. D = residual fixes that
/// (quick PCACi case, 100 developed steps: 907 -> 642 GMRES iterations, 35.1 -> 25.7 s) but
/// breaks the impulsive start (level-0 open case, first step: Newton stagnates at a drop of
/// 1.4e-3 and needs 5 sub-steps, 394 s against 79 s): it amplifies the rows whose residual is
/// small against their fluxes, where the finite-difference products carry rounding noise of
/// about 1e-8 of the fluxes. The default keeps D = S and adds the density check
/// (`gmres_density_check`): after GMRES, the density rows of its true final residual, which it
/// returns, are compared with eta rms[Rho] and GMRES continues when they miss it. The
/// preconditioner is S^-1 M^-1 D and the finite-difference step taken in scaled
/// variables, eps = sqrt(eps_mach) (1 + ||S^-1 U||) / ||y||. Without it the step, sized by
/// ||U|| (dominated by rho E), changes rho nu_tilde by more than its own size (a switch of the
/// SA branches inside J v), and the GMRES tolerance only sees the energy equation: on the TMR
/// NACA 0012 225x65 grid GMRES then stalls at 100 iterations from the first step. S = I gives
/// the unscaled method back. The preconditioner is a sparse LU (UMFPACK by default, KLU or block
/// ILU(0) by name) of M = D + c + J1, J1 = the exact Jacobian of the first-order scheme
/// (DiscreteSystem::jacobian); the symbolic analysis is done once per pattern.
///
/// CFL ramp: switched evolution relaxation (SER, Mulder & van Leer, J. Comput. Phys. 59:232-246,
/// 1985), measured against the largest residual seen so far,
///
///     CFL_n = clamp(phi_n CFL_0 (||F_rho||_max,n / ||F_rho,n||)^beta, cfl_min, cfl_max),
///     ||F_rho||_max,n = max_{k <= n} ||F_rho,k||.
///
/// The running maximum matters for impulsive starts: from a uniform freestream the first residual
/// is non-zero only next to walls and inflow/outflow boundaries, grows by orders of magnitude
/// while the boundary layer forms, and SER referred to ||F_rho,0|| would then drive the CFL to
/// cfl_min and keep it there (the 2DZP flat plate: ||F_1|| = 26 ||F_0||, CFL 0.33 for hundreds
/// of steps). Measured from the peak, the CFL never falls below phi_n CFL_0 and grows as
/// (peak/current)^beta once the residual decays, the usual behaviour of SER after a transient.
///
/// where phi_n is a penalty factor: multiplied by `cfl_cut` on a failed step (non-finite or
/// inadmissible state, residual blow-up, singular preconditioner, non-finite update) and
/// multiplied by `cfl_recovery` (capped at 1) after each accepted step. A failed step is retried
/// from the same state with the smaller CFL; after `max_retries` consecutive failures, or when
/// a failed step was already taken at cfl_min (to a relative 1e-9), the solver throws
/// SteadySolverError.
///
/// Positivity: the update is U + alpha dU with alpha = 1, halved while U + alpha dU is not
/// admissible (DiscreteSystem::admissible) down to `min_relaxation`; below that the step fails.
///
/// Refactorization policy (deterministic: a pure function of the iteration history, see
/// refactor_due()): the preconditioner is refactored at the first step and after a failed
/// step; when CFL_n / CFL_f or CFL_f / CFL_n exceeds `refactor_cfl_ratio` (CFL_f = CFL of the
/// last factorization; both taken at most `refactor_cfl_saturation`); when `refactor_interval`
/// steps have passed since the last one; and when the previous GMRES solve needed more than
/// `refactor_gmres_iterations` iterations or did not converge.
///
/// Convergence: ||F_rho,n||_2 <= 10^-orders ||F_rho||_ref (density equation, k = 0), with
/// ||F_rho||_ref the running maximum (residual_reference = "max", default) or the first value
/// (residual_reference = "first"), or the RMS of the density residual <= `residual_floor`
/// (absolute floor), or max_iterations reached (converged = false; not an error).
#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/core/config.hpp"
#include "solver/linear/block_sparse_matrix.hpp"
#include "solver/linear/gmres.hpp"
#include "solver/linear/linear_solver.hpp"
#include "solver/numerics/system.hpp"

namespace flow {

/// Options of the pseudo-transient Newton-Krylov solver ([steady] section).
struct SteadyOptions {
  double cfl_initial = 10.0;           ///< CFL_0 of the SER ramp
  double cfl_min = 0.1;                ///< lower clamp of the CFL
  double cfl_max = 1e12;               ///< upper clamp of the CFL (Newton near the end)
  double ser_exponent = 1.0;           ///< beta in CFL_0 (||F_0||/||F_n||)^beta
  double cfl_cut = 0.1;                ///< penalty factor applied on a failed step, in (0, 1)
  double cfl_recovery = 2.0;           ///< penalty recovery factor per accepted step, >= 1
  int max_retries = 10;                ///< consecutive failed steps before giving up
  double min_relaxation = 1.0 / 64.0;  ///< smallest under-relaxation alpha of the positivity search
  double residual_growth_limit = 1e3;  ///< reject a step when ||F_rho|| grows by more than this
  /// Backtracking on the residual: when the update (after the positivity search) increases
  /// ||F_rho||, halve it up to this many times and take the first trial that decreases it (or
  /// the smallest of the trials). 0 = off.
  int line_search = 3;
  /// The line search acts only on steps whose CFL is at least this (0: on every step): the
  /// terminal, Newton-like phase of the pseudo-time continuation, where it stops the period-2
  /// cycles and the bursts after a jump of the SER CFL (docs/numerics-steady.md, section 2);
  /// earlier, pseudo-time steps may rightly grow the residual.
  double line_search_cfl = 1e3;
  int max_iterations = 500;  ///< pseudo-time steps (accepted ones)
  double orders = 10.0;      ///< required drop of ||F_rho||_2 in orders of magnitude
  /// Reference of the stop rule and of relative_drop: "max" (running maximum of ||F_rho||) or
  /// "first" (the initial residual). SER always uses the running maximum.
  std::string residual_reference = "max";
  /// A density-residual norm the reference starts from: the running maximum (and the "first"
  /// reference) is at least this (not a config key: a run started from another state sets the
  /// freestream's, so that 10 orders mean the same as from the freestream; 0 = none).
  double reference_norm = 0.0;
  double residual_floor = 1e-15;          ///< absolute floor on rms[Rho] (units of R)
  std::string linear_solver = "umfpack";  ///< preconditioner (umfpack, klu, ilu0, schwarz)
  int schwarz_parts = 2;                  ///< schwarz: subdomains (a power of two)
  int schwarz_overlap = 2;                ///< schwarz: overlap layers of neighbour cells
  int gmres_restart = 30;                 ///< Krylov dimension per GMRES cycle
  int gmres_max_iterations = 100;         ///< inner iterations per linear solve
  double gmres_tolerance = 1e-3;          ///< GMRES relative tolerance (forcing term)
  /// Loosest forcing term (0: fixed gmres_tolerance). Otherwise each linear solve asks for
  /// eta = clamp(0.1 target / rms[Rho], gmres_tolerance, gmres_tolerance_max), target being the
  /// stop rule's residual: loose far from it, tight on the iterate that should meet it.
  double gmres_tolerance_max = 0.0;
  /// Row scaling of the linear system (file comment): "unknown" divides the rows of equation k
  /// by the unknown scale s_k (the column scaling); "residual" by the rms of its current
  /// residual, every equation with the same weight in the GMRES norm (measured worse at
  /// impulsive starts, file comment).
  std::string row_scaling = "unknown";
  /// The Jacobian-vector products inside GMRES (file comment): "exact" (dual numbers, when the
  /// system provides them; DiscreteSystem::jacobian_vector) or "finite_difference".
  std::string jacobian_vector = "exact";
  /// Density check of the linear solves whose forcing term eta is at its tightest
  /// (gmres_tolerance; file comment): when the density rows of the final linear residual exceed
  /// eta * rms[Rho], continue GMRES from its solution with a tolerance tightened by the missing
  /// factor, at most twice and within gmres_max_iterations, stopping when a pass does not halve
  /// the density part.
  bool gmres_density_check = false;
  /// GMRES iterations per continuation pass of the density check (0: only gmres_max_iterations
  /// bounds it). A pass that runs out of them without halving the density part ends the check.
  int gmres_density_check_iterations = 0;
  /// Gate of the density check (file comment): evaluate the residual at the first pass's update
  /// and skip the check when that update meets the stop rule already, or when the nonlinear
  /// remainder F(U + dU) - (F + A dU) of its density rows exceeds the check's goal.
  bool gmres_density_check_remainder = false;
  double refactor_cfl_ratio = 2.0;  ///< refactor when CFL changed by more than this factor
  /// CFL above which CFL changes no longer trigger a refactorization: the ratio test compares
  /// min(CFL, saturation) (0 = off). At CFL 1e6 the pseudo-time diagonal lambda/CFL is 1e-6 of
  /// the spectral radius; TMR NACA 0012 225x65, alpha = 10: 33 -> 25 factorizations, the same
  /// 60 steps; 1e4 cost the NACA 4412 case 80 more steps (docs/numerics-steady.md, section 3).
  double refactor_cfl_saturation = 1e6;
  int refactor_interval = 5;           ///< refactor at least every this many steps
  int refactor_gmres_iterations = 25;  ///< refactor after a solve needing more iterations
  /// Keep the factorization and the policy history from one solve() to the next (time steps);
  /// a change of the time-term diagonal (dt, BDF order) then forces a refactorization.
  bool reuse_across_steps = false;

  /// Parses a [steady] section with the strict reader (records docs, rejects unknown keys
  /// with "did you mean", checks ranges; cfl_min <= cfl_initial <= cfl_max is enforced with a
  /// ConfigError naming cfl_initial).
  static SteadyOptions parse(core::Section s);
  /// The same with other defaults (e.g. unsteady_defaults() for [time.newton]).
  static SteadyOptions parse(core::Section s, const SteadyOptions& defaults);
  /// Defaults of the Newton solve inside a physical time step ([time.newton]): the physical
  /// time term makes the system well conditioned, so the pseudo-time term starts negligible
  /// (cfl_initial 1e12 = cfl_max: Newton's method; the CFL only drops after a failed iterate),
  /// the factorization is kept across steps (reuse_across_steps), and a step stops after a 3-order
  /// drop of its density residual or 30 iterations; a longer Krylov space (restart 60, 120
  /// iterations) because the first-order preconditioner is farther from the second-order Jacobian
  /// without the pseudo-time diagonal.
  static SteadyOptions unsteady_defaults();
};

/// Thrown when the solver cannot make progress (repeated failed steps); the message names the
/// iteration, the CFL, the reason of the last failure and the offending cell/equation.
class SteadySolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A SteadySolverError from a lack of resources (the preconditioner's factorization ran out of
/// memory: linalg::LinearSolverResourceError). Thrown at once, without the retries at smaller
/// CFL, and not worth a smaller time step either.
class SteadyResourceError : public SteadySolverError {
 public:
  using SteadySolverError::SteadySolverError;
};

/// The linear time term of F(U) = c .* U + g + R(U); both vectors have n_unknowns() entries
/// (cell-major, like U). Empty vectors mean zero.
struct TimeTerm {
  Eigen::VectorXd diag;  ///< c, units of area / time
  Eigen::VectorXd rhs;   ///< g, units of R
  /// Scale of the time term that decides refactorization (a / dt of the BDF formula; 0: the
  /// sum of diag). A moving mesh changes diag every step through the cell areas, which does not
  /// call for a new factorization; a change of dt or of the BDF order does.
  double scale = 0.0;
};

/// History of the preconditioner factorizations, input of refactor_due().
struct RefactorHistory {
  bool have_factorization = false;           ///< a factorization exists for the current pattern
  bool last_step_failed = false;             ///< the previous attempt was rejected
  double cfl_at_factorization = 0.0;         ///< CFL of the last factorization
  int steps_since_factorization = 0;         ///< linear solves since the last factorization
  int last_gmres_iterations = 0;             ///< iterations of the previous solve
  bool last_gmres_converged = true;          ///< convergence flag of the previous solve
  double time_scale_at_factorization = 0.0;  ///< sum of the time-term diagonal then (0: none)
};

/// The history as two flat vectors (a checkpoint's /policy/reals and /policy/ints): reals =
/// {cfl_at_factorization, time_scale_at_factorization}, ints = {have_factorization,
/// last_step_failed, steps_since_factorization, last_gmres_iterations, last_gmres_converged}.
void encode_refactor_history(const RefactorHistory& h, std::vector<double>& reals,
                             std::vector<std::int64_t>& ints);
/// The inverse of encode_refactor_history. Throws std::invalid_argument naming the entry for a
/// wrong length, a flag other than 0 or 1, a negative count, or a non-finite or negative real
/// (a kept factorization needs cfl_at_factorization > 0).
RefactorHistory decode_refactor_history(const std::vector<double>& reals,
                                        const std::vector<std::int64_t>& ints);

/// The refactorization policy (file comment): true when the preconditioner must be refactored
/// before solving with pseudo-time CFL `cfl`. Pure function.
/// `time_scale` is the sum of the time-term diagonal of this solve (0 without one): a
/// relative change of more than 1e-9 since the factorization (dt or BDF coefficients changed;
/// mesh motion keeps the total area) forces a refactorization.
bool refactor_due(const RefactorHistory& h, double cfl, const SteadyOptions& o,
                  double time_scale = 0.0);

/// The SER CFL: clamp(penalty * cfl_initial * (norm_ref/norm)^ser_exponent, cfl_min, cfl_max);
/// the solver passes norm_ref = the running maximum of the density residual norm.
/// A zero or non-finite `norm` gives penalty * cfl_max (norm_ref > 0). Pure function.
double ser_cfl(double norm_ref, double norm, double penalty, const SteadyOptions& o);

/// Unknown scaling of the linear solves (file comment): scale_i = s_k for unknown i of equation
/// k = i mod n_var, s_k = RMS over cells of U_k (for n_var = 4 or 5 the two momentum components
/// share the RMS of |rho u|), floored at 1e-14 max_k s_k. Pure function.
void scale_unknowns(const Eigen::VectorXd& U, int n_var, Eigen::VectorXd& scale);
/// Row scaling "residual" (file comment): scale_i = d_k = rms over the cells of F for equation
/// k of unknown i, floored at 1e-300 + 1e-14 max_k d_k (an equation already at zero keeps a
/// finite weight); all ones when every residual is zero.
void scale_rows(const Eigen::VectorXd& F, int n_var, Eigen::VectorXd& scale);

/// SU2-style names of the per-equation residual columns: "rms[Rho]", "rms[RhoU]", "rms[RhoV]",
/// "rms[RhoE]", "rms[nu]" for n_var = 4 or 5, "rms[Eq<k>]" otherwise.
std::vector<std::string> residual_names(int n_var);

/// What the GMRES density check (SteadyOptions::gmres_density_check) did on one linear solve.
enum class DensityCheck {
  off,                ///< not applied (option off, or the forcing term not at its tightest)
  not_needed,         ///< the first pass already met the goal
  ran,                ///< continuation passes ran
  skipped_met,        ///< gate: the first pass's update meets the stop rule already
  skipped_remainder,  ///< gate: the nonlinear remainder is above the goal
};

/// One accepted pseudo-time step (iteration 0 = the initial state), for the monitor.
struct SteadyIterate {
  int iteration = 0;             ///< accepted steps so far
  double cfl = 0.0;              ///< CFL used for this step
  std::vector<double> rms;       ///< rms over cells of F per equation (names: residual_names)
  double relative_drop = 1.0;    ///< ||F_rho,n|| / ||F_rho||_ref (residual_reference)
  double drop_from_first = 1.0;  ///< ||F_rho,n|| / ||F_rho,0||
  double drop_from_max = 1.0;    ///< ||F_rho,n|| / max_{k<=n} ||F_rho,k||
  int linear_iterations = 0;     ///< GMRES iterations of this step
  double forcing = 0.0;          ///< GMRES forcing term eta of this step's linear solve
  /// rms of the density rows of that solve's final linear residual over rms[Rho] before the
  /// step (the density check asks for at most `forcing`)
  double linear_density_ratio = 0.0;
  /// What the density check did on this iterate's solve.
  DensityCheck density_check = DensityCheck::off;
  /// Density rms of the nonlinear remainder of the first pass's update over rms[Rho] (0 when
  /// the gate did not evaluate it).
  double density_remainder_ratio = 0.0;
  int linear_iterations_first = 0;          ///< GMRES iterations before the density check
  double linear_density_ratio_first = 0.0;  ///< linear_density_ratio before the density check
  bool refactored = false;                  ///< the preconditioner was refactored for this step
  double relaxation = 1.0;                  ///< under-relaxation alpha of the accepted update
  int failed_attempts = 0;                  ///< rejected attempts before this step was accepted
  double wall_time = 0.0;                   ///< seconds since solve() started
  /// Iteration 0 of solve_from: the predictor's density residual over U's (0: none tried).
  double predictor_ratio = 0.0;
  /// This iterate, started from the predictor, needed under-relaxation or failed: it was not
  /// accepted and Newton went on from U (NewtonKrylovSolver::solve_from).
  bool predictor_abandoned = false;
};

/// Called after every accepted step (and once for the initial state).
using SteadyMonitor = std::function<void(const SteadyIterate&)>;
/// Called with the state after every accepted step; returns true when it changed the system
/// (e.g. fed the new lift coefficient to a point-vortex far field), so that the solver
/// evaluates the residual of that state again.
using SystemUpdate = std::function<bool(const Eigen::VectorXd& U)>;

/// Outcome of NewtonKrylovSolver::solve.
struct SteadyResult {
  bool converged = false;               ///< the orders or the floor were reached
  int iterations = 0;                   ///< accepted steps
  int failed_steps = 0;                 ///< rejected attempts in total
  int factorizations = 0;               ///< numeric factorizations of the preconditioner
  int linear_iterations = 0;            ///< GMRES iterations in total
  int residual_evaluations = 0;         ///< calls of DiscreteSystem::residual
  int jacobian_vector_evaluations = 0;  ///< exact Jacobian-vector products (jacobian_vector)
  double relative_drop = 1.0;           ///< final ||F_rho|| / ||F_rho||_ref (residual_reference)
  double drop_from_first = 1.0;         ///< final ||F_rho|| / ||F_rho,0||
  double drop_from_max = 1.0;           ///< final ||F_rho|| / max_k ||F_rho,k||
  bool predictor_used = false;          ///< solve_from started from its `start` state
  bool predictor_abandoned = false;     ///< ... and went back to U (SteadyIterate)
  double predictor_ratio = 0.0;         ///< ||F_rho(start)|| / ||F_rho(U)|| (solve_from only)
  std::vector<double> rms;              ///< final rms per equation
  std::vector<SteadyIterate> history;   ///< every monitor record
};

/// Pseudo-transient Newton-Krylov solver bound to one DiscreteSystem (not owned; must outlive
/// the solver). The pattern, the symbolic analysis and the GMRES workspace are kept across
/// solve() calls, so an unsteady integrator can call solve() once per physical time step.
class NewtonKrylovSolver {
 public:
  /// Throws std::invalid_argument for an unknown linear solver name (listing the allowed ones).
  NewtonKrylovSolver(DiscreteSystem& system, SteadyOptions options);
  /// The same with a given preconditioner in place of options.linear_solver's (not null).
  NewtonKrylovSolver(DiscreteSystem& system, SteadyOptions options,
                     std::unique_ptr<linalg::LinearSolver> preconditioner);

  /// Solves F(U) = c .* U + g + R(U) = 0 from the initial guess U (updated in place; on an
  /// exception U holds the last accepted state). `time` may be null (steady: F = R).
  /// Throws SteadySolverError after repeated failures, std::invalid_argument on wrong sizes.
  SteadyResult solve(Eigen::VectorXd& U, const TimeTerm* time = nullptr,
                     const SteadyMonitor& monitor = {});
  /// The same from the initial guess `start` (a predictor), with U the state the stop rule is
  /// measured from: the reference ||F_rho,0|| is that of U, so a good guess does not tighten
  /// the absolute target. Newton starts from `start` when it is admissible and its density
  /// residual is below U's, otherwise from U (SteadyResult::predictor_used says which). An
  /// iterate from the predictor that needs under-relaxation (the line search or positivity) or
  /// fails is not accepted: Newton goes back to U once and continues from there, so a guess
  /// outside Newton's basin costs one iterate, not a failed step. On return U holds the
  /// solution, as in solve(U, ...).
  SteadyResult solve_from(Eigen::VectorXd& U, const Eigen::VectorXd& start, const TimeTerm* time,
                          const SteadyMonitor& monitor = {});

  /// See SystemUpdate (empty: none).
  void set_system_update(SystemUpdate update) { m_update = std::move(update); }
  const SteadyOptions& options() const { return m_opt; }
  /// Policy state carried between solves (reuse_across_steps).
  const RefactorHistory& refactor_history() const { return m_hist; }
  /// The matrix the kept factorization was computed from: the block values of the pattern()
  /// (first-order Jacobian plus the pseudo-time and time-term diagonal), empty when no
  /// factorization is kept. With refactor_history() it is what a checkpoint needs so that a
  /// restarted run repeats the solves of an uninterrupted one bit for bit.
  const std::vector<double>& factorized_matrix() const;
  /// Number of values of a factorized_matrix() of this system (pattern blocks x n_var^2).
  std::size_t matrix_values();
  /// Continue from a checkpoint: factor `matrix` (as factorized_matrix() gave it) and take
  /// `history` as the policy state. `matrix` must be empty when history.have_factorization is
  /// false (the next solve then refactors) and have matrix_values() finite values otherwise.
  /// Throws std::invalid_argument for a size or flag mismatch or a non-finite value,
  /// linalg::LinearSolverError when the factorization fails.
  void restore_factorization(const RefactorHistory& history, const std::vector<double>& matrix);

 private:
  /// R(U) into R and F(U) = c U + g + R into F; false when a value of F is not finite (the
  /// first offending cell and equation in *where).
  bool evaluate(const Eigen::VectorXd& U, const TimeTerm* time, Eigen::VectorXd& F,
                Eigen::VectorXd& R, std::string* where);
  void rms_per_equation(const Eigen::VectorXd& F, std::vector<double>& rms) const;
  /// solve() and solve_from(): `start` null for solve().
  SteadyResult solve_impl(Eigen::VectorXd& U, const Eigen::VectorXd* start, const TimeTerm* time,
                          const SteadyMonitor& monitor);
  /// Builds the pattern and its symbolic analysis on first use.
  void ensure_analyzed();

  DiscreteSystem& m_sys;
  SteadyOptions m_opt;
  std::unique_ptr<linalg::LinearSolver> m_prec;
  linalg::Gmres m_gmres;
  linalg::BlockSparseMatrix m_jac;
  bool m_analyzed = false;
  RefactorHistory m_hist;
  SystemUpdate m_update;
  int m_residual_evals = 0;
  int m_jacobian_vector_evals = 0;
  Eigen::VectorXd m_r, m_rp, m_up, m_diag, m_dU, m_rhs, m_trial, m_ftrial, m_scale, m_row, m_v;
  Eigen::VectorXd m_trial2, m_ftrial2, m_rp2;  // backtracking line search
  Eigen::VectorXd m_base;                      // solve_from: the state the predictor replaced
  std::vector<double> m_lambda;
};

/// Convenience: steady state of `system` from the initial guess U (F = R).
SteadyResult solve_steady(DiscreteSystem& system, Eigen::VectorXd& U, const SteadyOptions& options,
                          const SteadyMonitor& monitor = {}, const SystemUpdate& update = {});

}  // namespace flow
