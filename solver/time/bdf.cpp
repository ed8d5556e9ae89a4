#include "solver/time/bdf.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace flow {

TimeOptions TimeOptions::parse(core::Section s) {
  TimeOptions o;
  o.scheme =
      s.choice("scheme", {"bdf1", "bdf2"}, std::nullopt,
               "Time scheme: bdf1 (implicit Euler) or bdf2 (second order; its first step is BDF1)");
  o.dt = s.number("dt", 0.03, core::Range::positive(),
                  "Physical time step (chord / freestream speed)");
  o.t_end = s.number("t_end", 40.0, core::Range::positive(),
                     "End time of the run (chord / freestream speed)");
  o.max_halvings =
      static_cast<int>(s.integer("max_halvings", 4, core::Range::closed(0, 12),
                                 "A failed step is retried as two half steps, at most this deep"));
  o.first_step_halvings = static_cast<int>(
      s.integer("first_step_halvings", 0, core::Range::closed(0, 12),
                "The run's first step from a single time level (an impulsive start) is taken as "
                "2^N equal sub-steps at once, without first trying the full step"));
  o.require_convergence =
      s.boolean("require_convergence", true,
                "Treat a step whose Newton iteration misses its stop rule as failed");
  o.predictor = s.choice(
      "predictor", {"none", "linear"}, std::string("none"),
      "Initial guess of Newton in a BDF2 step: none (the last state U^n) or linear (the "
      "extrapolation from U^(n-1) and U^n, used when its residual is below that of U^n; the stop "
      "rule is measured from U^n's residual either way)");
  o.newton = SteadyOptions::parse(s.sub("newton", "Newton-Krylov solve of each physical time step"),
                                  SteadyOptions::unsteady_defaults());
  s.finish();
  return o;
}

BdfIntegrator::BdfIntegrator(FiniteVolume& fv, mesh::Mesh2D& mesh, TimeOptions options,
                             std::vector<std::string> wall_tags,
                             std::unique_ptr<linalg::LinearSolver> preconditioner)
    : m_fv(fv),
      m_mesh(mesh),
      m_opt(std::move(options)),
      m_wall_tags(std::move(wall_tags)),
      m_newton(preconditioner ? NewtonKrylovSolver(fv, m_opt.newton, std::move(preconditioner))
                              : NewtonKrylovSolver(fv, m_opt.newton)) {
  if (m_opt.scheme != "bdf1" && m_opt.scheme != "bdf2")
    throw std::invalid_argument("time integrator: scheme must be bdf1 or bdf2, got " +
                                m_opt.scheme);
  if (!(m_opt.dt > 0.0)) throw std::invalid_argument("time integrator: dt must be > 0");
}

void BdfIntegrator::initialize(double t0, const Eigen::VectorXd& U0) {
  if (U0.size() != m_fv.n_unknowns())
    throw std::invalid_argument("time integrator: initial state has the wrong size");
  m_lv = {};
  m_lv.time = t0;
  m_lv.U = U0;
  m_lv.x = m_mesh.nodes;
  m_lv.swept_previous.assign(m_mesh.n_faces(), 0.0);
}

void BdfIntegrator::restore(const BdfLevels& levels) {
  if (levels.U.size() != m_fv.n_unknowns() ||
      static_cast<int>(levels.x.size()) != m_mesh.n_nodes() ||
      static_cast<int>(levels.swept_previous.size()) != m_mesh.n_faces())
    throw std::invalid_argument("time integrator: restored levels do not match the mesh");
  m_lv = levels;
  set_mesh(m_lv.x);
}

void BdfIntegrator::set_mesh(const std::vector<mesh::Vec2>& x) {
  m_mesh.nodes = x;
  m_mesh.update_geometry();
  if (!m_wall_tags.empty()) m_mesh.compute_wall_distance(m_wall_tags);
  m_fv.update_geometry();
}

bool BdfIntegrator::attempt(double dt, const MotionFunction& motion, BdfStepReport& rep,
                            std::string& why) {
  const bool bdf2 = m_opt.scheme == "bdf2" && m_lv.has_previous;
  const ale::BdfCoefficients k =
      bdf2 ? ale::BdfCoefficients::bdf2(dt / m_lv.dt_previous) : ale::BdfCoefficients::bdf1();
  const int nc = m_fv.n_cells(), nv = m_fv.n_var();
  m_area_now = m_mesh.cell_area;  // A^n

  if (motion) {
    motion(m_lv.time + dt, m_x_new);
    if (static_cast<int>(m_x_new.size()) != m_mesh.n_nodes())
      throw std::invalid_argument("time integrator: the motion returned the wrong number of nodes");
    ale::swept_areas(m_mesh, m_lv.x, m_x_new, m_swept);
    set_mesh(m_x_new);
    ale::grid_flux(k, dt, m_swept, m_lv.swept_previous, m_grid_flux);
    ale::face_velocity(m_mesh, k, dt, m_x_new, m_lv.x, m_lv.x_previous, m_face_velocity);
    m_fv.set_face_grid_speed(m_grid_flux);
    m_fv.set_face_grid_velocity(m_face_velocity);
  } else {
    m_swept.assign(m_mesh.n_faces(), 0.0);
  }

  const std::vector<double>& a_new = m_mesh.cell_area;
  m_term.diag.resize(nc * nv);
  m_term.rhs.resize(nc * nv);
  m_term.scale = k.a / dt;
  for (int i = 0; i < nc; ++i) {
    const double ci = k.a * a_new[i] / dt;
    const double bn = k.b * m_area_now[i] / dt;
    const double cn = bdf2 ? k.c * m_lv.area_previous[i] / dt : 0.0;
    for (int v = 0; v < nv; ++v) {
      const int j = i * nv + v;
      m_term.diag[j] = ci;
      m_term.rhs[j] = bn * m_lv.U[j] + (bdf2 ? cn * m_lv.U_previous[j] : 0.0);
    }
  }

  m_U = m_lv.U;
  bool ok = true;
  try {
    SteadyResult r;
    if (bdf2 && m_opt.predictor == "linear") {
      const double w = dt / m_lv.dt_previous;
      m_guess = m_lv.U + w * (m_lv.U - m_lv.U_previous);
      r = m_newton.solve_from(m_U, m_guess, &m_term, m_monitor);
    } else {
      r = m_newton.solve(m_U, &m_term, m_monitor);
    }
    rep.predictor_used += r.predictor_used ? 1 : 0;
    rep.predictor_abandoned += r.predictor_abandoned ? 1 : 0;
    rep.predictor_ratio = r.predictor_ratio;
    rep.newton_iterations += r.iterations;
    rep.linear_iterations += r.linear_iterations;
    rep.factorizations += r.factorizations;
    rep.rms = r.rms;
    rep.converged = r.converged;
    if (!r.converged && m_opt.require_convergence) {
      ok = false;
      why = fmt::format(
          "Newton did not reach its stop rule in {} iterations (density residual dropped to {:.3g} "
          "of "
          "its first value)",
          r.iterations, r.relative_drop);
    }
  } catch (const SteadyResourceError& e) {
    ok = false;
    why = e.what();
    m_resource_failure = true;
  } catch (const std::exception& e) {
    ok = false;
    why = e.what();
  }
  if (!ok) {
    // Kept cheaply here (a halving may still succeed); diagnose_failure evaluates it.
    m_failure = FailedAttempt{m_lv.time + dt, dt, m_U, m_mesh.nodes, {}, -1, why};
    if (motion) set_mesh(m_lv.x);  // back to the last good geometry
    return false;
  }
  m_lv.U_previous = std::move(m_lv.U);
  m_lv.U = m_U;
  m_lv.area_previous = m_area_now;
  m_lv.x_previous = m_lv.x;
  m_lv.x = m_mesh.nodes;
  m_lv.swept_previous = m_swept;
  m_lv.dt_previous = dt;
  m_lv.has_previous = true;
  m_lv.time += dt;
  return true;
}

void BdfIntegrator::diagnose_failure(std::string& why) {
  if (!m_failure) return;
  FailedAttempt& f = *m_failure;
  const int nc = m_fv.n_cells(), nv = m_fv.n_var();
  // Evaluate on the geometry of the failed attempt (its time term is still m_term).
  const bool moved = f.x != m_mesh.nodes;
  if (moved) set_mesh(f.x);
  int bad = -1;
  if (!m_fv.admissible(f.U, &bad) && bad >= 0) f.worst_cell = bad;
  try {
    Eigen::VectorXd R;
    m_fv.residual(f.U, R);
    R.array() += m_term.diag.array() * f.U.array();
    R += m_term.rhs;
    f.residual = std::move(R);
  } catch (const std::exception&) {
    f.residual.resize(0);  // not evaluable at this state; the reason already says why
  }
  if (f.worst_cell < 0 && f.residual.size() == static_cast<Eigen::Index>(nc) * nv) {
    double worst = -1.0;
    for (int c = 0; c < nc; ++c) {
      const double r =
          std::abs(f.residual[static_cast<Eigen::Index>(c) * nv]) / m_mesh.cell_area[c];
      if (!std::isfinite(r) || r > worst) {
        worst = std::isfinite(r) ? r : std::numeric_limits<double>::infinity();
        f.worst_cell = c;
        if (!std::isfinite(r)) break;
      }
    }
    if (f.worst_cell >= 0)
      why += fmt::format("; largest density residual ({:.3g} per unit area) at {}", worst,
                         m_fv.describe_cell(f.worst_cell));
  }
  f.reason = why;
  if (moved) set_mesh(m_lv.x);  // back to the last good geometry
}

void BdfIntegrator::show_failure() {
  if (m_failure && static_cast<int>(m_failure->x.size()) == m_mesh.n_nodes())
    set_mesh(m_failure->x);
}

BdfStepReport BdfIntegrator::step(double dt, const MotionFunction& motion) {
  BdfStepReport rep;
  rep.substeps = 0;
  std::string why;
  const double t_start = m_lv.time;
  // An impulsive start that would fail its full step is split from the outset (the failed
  // attempts cost as much as the sub-steps: TimeOptions::first_step_halvings).
  const int forced = m_lv.step == 0 && !m_lv.has_previous ? m_opt.first_step_halvings : 0;
  std::function<bool(double, int)> advance = [&](double h, int depth) {
    if (depth < forced) return advance(0.5 * h, depth + 1) && advance(0.5 * h, depth + 1);
    ++rep.substeps;
    if (attempt(h, motion, rep, why)) return true;
    // Out of memory: a shorter step has the same matrix pattern and fill.
    if (m_resource_failure || depth >= forced + m_opt.max_halvings) return false;
    return advance(0.5 * h, depth + 1) && advance(0.5 * h, depth + 1);
  };
  m_resource_failure = false;
  if (!advance(dt, 0)) {
    diagnose_failure(why);
    if (m_resource_failure)
      throw BdfStepError(fmt::format(
          "time step from t = {:.6g} (dt = {:.3g}) failed for lack of resources, which no "
          "halving changes; the state is kept at t = {:.6g}; reason: {}",
          t_start, dt, m_lv.time, why));
    throw BdfStepError(
        fmt::format("time step from t = {:.6g} (dt = {:.3g}) failed after {} halvings; the state "
                    "is kept at t = {:.6g}; last reason: {}",
                    t_start, dt, m_opt.max_halvings, m_lv.time, why));
  }
  ++m_lv.step;
  return rep;
}

}  // namespace flow
