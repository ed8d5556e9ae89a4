#pragma once
/// Implicit time integration on a moving mesh: BDF1 / variable-step BDF2 with an ALE
/// geometric-conservation-law-exact grid flux.
///
/// Time-level convention: output k is the state at t_k; in the step n -> n+1 the mesh motion,
/// boundary values and actuator commands are evaluated at t^{n+1}. The semi-discrete system
/// d/dt(A U) + R(U, x, G) = 0 is discretised as
///
///     F(U^{n+1}) = (a A^{n+1} U^{n+1} + b A^n U^n + c A^{n-1} U^{n-1}) / dt_n
///                  + R(U^{n+1}; x^{n+1}, G^{n+1}) = 0
///
/// with the BDF coefficients of ale::BdfCoefficients (BDF1 for the first step, then BDF2 with
/// omega = dt_n / dt_{n-1}), and the face grid fluxes G built from the swept areas of the two
/// last mesh motions so that a uniform flow is preserved to round-off (ale/grid_flux.hpp). The
/// walls carry the face grid velocity in the no-slip condition. Each step is solved by the
/// Newton-Krylov solver with the time term (c, g) of flow::TimeTerm.
///
/// A failed step (the Newton solver throws, or does not reach its stop rule when
/// `require_convergence`) is retried as two half steps, recursively, at most `max_halvings`
/// deep, so the step always ends at t^n + dt (the controller's sample times stay on the grid);
/// then BdfStepError is thrown with the integrator left at the last good state.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ale/grid_flux.hpp"
#include "mesh/mesh2d.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/time/steady.hpp"

namespace flow {

/// Options of the time integrator ([time] section).
struct TimeOptions {
  std::string scheme = "bdf2";  ///< bdf1 | bdf2 (first step always BDF1)
  double dt = 0.03;             ///< physical time step (chord / freestream speed)
  int max_halvings = 4;         ///< depth of the recursive step halving on failure
  /// The run's first step from a single time level (an impulsive start) is taken as
  /// 2^first_step_halvings equal sub-steps without first trying the full step; failure
  /// halving then continues below that depth, up to max_halvings more.
  int first_step_halvings = 0;
  bool require_convergence = true;  ///< a step that misses the Newton stop rule is a failure
  /// Newton's initial guess of a BDF2 step: "none" (U^n) or "linear" (the extrapolation
  /// U^n + (dt_n / dt_{n-1}) (U^n - U^{n-1}), kept only when its residual is below U^n's). The
  /// stop rule is measured from U^n's residual either way (NewtonKrylovSolver::solve_from).
  std::string predictor = "none";
  SteadyOptions newton = SteadyOptions::unsteady_defaults();  ///< Newton solve of each step
  double t_end = 40.0;                                        ///< end time of the run
  /// Parses [time] (scheme is required: a regime key) and its [time.newton] sub-table.
  static TimeOptions parse(core::Section s);
};

/// Thrown when a step fails after all halvings; the integrator keeps the last good state.
class BdfStepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The last attempt that failed (for the diagnostic output of a run that stops): its target
/// time and step size, the state Newton ended with, the node positions of that attempt and its
/// unsteady residual (empty when it could not be evaluated).
struct FailedAttempt {
  double time = 0.0, dt = 0.0;
  Eigen::VectorXd U;
  std::vector<mesh::Vec2> x;
  Eigen::VectorXd residual;
  int worst_cell = -1;  ///< largest |density residual| / area, or the first inadmissible cell
  std::string reason;
};

/// Node positions at time t (nullptr: fixed mesh).
using MotionFunction = std::function<void(double t, std::vector<mesh::Vec2>& x)>;

/// Figures of one completed step (summed over its sub-steps when it was halved).
struct BdfStepReport {
  int substeps = 1;
  int newton_iterations = 0;
  int linear_iterations = 0;
  int factorizations = 0;
  int predictor_used = 0;       ///< sub-steps that started from the predictor
  int predictor_abandoned = 0;  ///< ... and went back to U^n after a relaxed or failed iterate
  /// Density residual of the predictor over U^n's (last sub-step; 0 without a predictor)
  double predictor_ratio = 0.0;
  bool converged = true;
  std::vector<double> rms;  ///< final unsteady residual per equation (last sub-step)
};

/// The time levels the integrator owns (what a checkpoint must carry).
struct BdfLevels {
  double time = 0.0;
  long step = 0;
  bool has_previous = false;  ///< U^{n-1}, x^{n-1} valid (BDF2 possible)
  double dt_previous = 0.0;
  Eigen::VectorXd U, U_previous;          ///< U^n, U^{n-1}
  std::vector<mesh::Vec2> x, x_previous;  ///< node positions at n, n-1
  std::vector<double> area_previous;      ///< A^{n-1}
  std::vector<double> swept_previous;     ///< face swept areas n-1 -> n
};

class BdfIntegrator {
 public:
  /// `mesh` is the mesh the FiniteVolume was built on (its nodes are moved here); both must
  /// outlive the integrator. `wall_tags` are recomputed for the wall distance after motion.
  /// `preconditioner` replaces the Newton solver's options.newton.linear_solver when given.
  BdfIntegrator(FiniteVolume& fv, mesh::Mesh2D& mesh, TimeOptions options,
                std::vector<std::string> wall_tags,
                std::unique_ptr<linalg::LinearSolver> preconditioner = nullptr);

  /// Start from U0 at t0 on the current mesh (first step will be BDF1).
  void initialize(double t0, const Eigen::VectorXd& U0);
  /// Restore all levels (checkpoint); moves the mesh to levels.x.
  void restore(const BdfLevels& levels);

  /// Advance from t^n to t^n + dt. `motion` (may be empty) gives node positions at any time.
  BdfStepReport step(double dt, const MotionFunction& motion);

  const BdfLevels& levels() const { return m_lv; }
  double time() const { return m_lv.time; }
  long step_index() const { return m_lv.step; }
  const Eigen::VectorXd& state() const { return m_lv.U; }
  const TimeOptions& options() const { return m_opt; }
  /// The kept preconditioner factorization and its policy state, for a checkpoint
  /// (NewtonKrylovSolver::factorized_matrix, refactor_history).
  const RefactorHistory& refactor_history() const { return m_newton.refactor_history(); }
  const std::vector<double>& factorized_matrix() const { return m_newton.factorized_matrix(); }
  /// Number of values of factorized_matrix() on this mesh.
  std::size_t factorized_matrix_values() { return m_newton.matrix_values(); }
  /// After restore(): rebuild the factorization a checkpoint kept (see
  /// NewtonKrylovSolver::restore_factorization), so the next steps repeat the run that wrote it.
  void restore_factorization(const RefactorHistory& history, const std::vector<double>& matrix) {
    m_newton.restore_factorization(history, matrix);
  }
  /// The last failed attempt since construction (nullptr if none).
  const FailedAttempt* last_failure() const { return m_failure ? &*m_failure : nullptr; }
  /// Move the mesh to the geometry of the last failed attempt, for a diagnostic output; the
  /// time levels stay the last good ones (step() is not to be called afterwards).
  void show_failure();
  /// Called after every accepted Newton iteration of every (sub-)step (diagnostics).
  void set_newton_monitor(SteadyMonitor monitor) { m_monitor = std::move(monitor); }

 private:
  /// One attempt of a single step; false on failure (levels unchanged).
  bool attempt(double dt, const MotionFunction& motion, BdfStepReport& rep, std::string& why);
  void set_mesh(const std::vector<mesh::Vec2>& x);
  /// After the last halving failed: the residual and the worst cell of the kept failed
  /// attempt (evaluated on its geometry); appends the worst cell to `why`.
  void diagnose_failure(std::string& why);

  FiniteVolume& m_fv;
  mesh::Mesh2D& m_mesh;
  TimeOptions m_opt;
  std::vector<std::string> m_wall_tags;
  NewtonKrylovSolver m_newton;
  SteadyMonitor m_monitor;
  BdfLevels m_lv;
  std::optional<FailedAttempt> m_failure;
  bool m_resource_failure = false;  ///< the last step failed for lack of memory (no halving)
  // workspace
  std::vector<mesh::Vec2> m_x_new, m_face_velocity;
  std::vector<double> m_swept, m_grid_flux, m_area_now;
  TimeTerm m_term;
  Eigen::VectorXd m_U, m_guess;
};

}  // namespace flow
