#include "solver/app/closed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace app {

namespace {

/// n with |x - n dt| tiny (the sample period and the start time must sit on the step grid).
std::optional<long> whole_steps(double x, double dt) {
  const double q = x / dt;
  const double n = std::round(q);
  if (std::abs(q - n) > 1e-9 * std::max(1.0, std::abs(q))) return std::nullopt;
  return static_cast<long>(n);
}

}  // namespace

SetpointConfig SetpointConfig::parse(core::Section s) {
  SetpointConfig c;
  c.kind = s.choice("kind", {"constant", "steps", "table"}, std::nullopt,
                    "Setpoint command: constant (value), steps (piecewise constant: values[i] "
                    "from times[i] on, values[0] before times[0]) or table (piecewise linear "
                    "in time, held beyond the first and last time)");
  c.reference = s.choice("reference", {"absolute", "initial"}, std::nullopt,
                         "absolute: the values are sensor pressures; initial: the values are "
                         "changes from the sensor value measured at the controller sample at "
                         "control.start_time");
  if (c.kind == "constant") {
    c.value = s.number("value", std::nullopt, core::Range::any(),
                       "Setpoint (kind = constant): sensor pressure, or its change for "
                       "reference = initial (p_inf = 1/(gamma M^2))");
    if (s.has("times") || s.has("values"))
      s.fail(s.has("times") ? "times" : "values", "only for kind = steps or table",
             "value (kind = constant)");
  } else {
    if (s.has("value")) s.fail("value", "only for kind = constant", "times and values");
    c.times = s.numbers("times", std::nullopt, core::Range::any(),
                        "Command times (kind = steps | table), strictly increasing (chord / "
                        "freestream speed, counted from the start of this run)");
    c.values = s.numbers("values", std::nullopt, core::Range::any(),
                         "Command values at `times` (kind = steps | table)");
    if (c.times.empty()) s.fail("times", "needs at least one time", "a non-empty array");
    if (c.values.size() != c.times.size())
      s.fail("values",
             fmt::format("has {} entries but times has {}", c.values.size(), c.times.size()),
             "one value per time");
    for (std::size_t i = 1; i < c.times.size(); ++i)
      if (!(c.times[i] > c.times[i - 1]))
        s.fail("times",
               fmt::format("times[{}] = {} does not follow times[{}] = {}", i, c.times[i], i - 1,
                           c.times[i - 1]),
               "strictly increasing times");
  }
  s.finish();
  return c;
}

double SetpointConfig::at(double t, double base) const {
  double v = value;
  if (kind == "steps") {
    std::size_t i = 0;
    while (i + 1 < times.size() && t >= times[i + 1]) ++i;
    v = values[i];
  } else if (kind == "table") {
    if (t <= times.front()) {
      v = values.front();
    } else if (t >= times.back()) {
      v = values.back();
    } else {
      std::size_t i = 0;
      while (t >= times[i + 1]) ++i;
      const double s = (t - times[i]) / (times[i + 1] - times[i]);
      v = values[i] + s * (values[i + 1] - values[i]);
    }
  }
  return reference == "initial" ? base + v : v;
}

InitialConfig InitialConfig::parse(core::Section s) {
  InitialConfig c;
  c.where = s.pos("from_case");
  c.from_case =
      s.file("from_case", "", true,
             "Case that produces the initial flow (relative to this file); this run starts at "
             "t = 0 from its final checkpoint, which the runner produces first when it is "
             "missing. Empty: start from the freestream");
  c.checkpoint = s.file("checkpoint", "", false,
                        "Checkpoint of from_case (relative to this file); empty: "
                        "<parent of --out>/<its case.name>/checkpoint.h5");
  c.mesh = s.choice(
      "mesh", {"same", "interpolate"}, std::string("same"),
      "same: from_case runs on this case's mesh (equal [mesh] sections) and its final state is "
      "used as it is; interpolate: from_case may use another mesh (another level) and its final "
      "state is interpolated onto this mesh (second-order reconstruction at the cell centroids; "
      "the first time steps remove the interpolation error)");
  if (c.from_case.empty() && c.mesh != "same")
    s.fail("mesh", "needs from_case (the case whose flow is interpolated)",
           "set initial.from_case");
  if (c.from_case.empty() && !c.checkpoint.empty())
    s.fail("checkpoint", "needs from_case (the case that produced it)", "set initial.from_case");
  s.finish();
  return c;
}

namespace {

/// The controller of the CFD loop: its output is used one sample later than for a plant whose
/// input is held over a sample (control::Controller activates the output u_{k+1} when t_{k+1}
/// >= start_time): with the actuator ramp, u_{k+1} is reached at t_{k+1} only after ramping from
/// t_k, so the first command must come from the sample at start_time for u to stay at u_init
/// up to start_time.
control::ControllerConfig ramped(control::ControllerConfig c) {
  c.start_time += c.sample_period;
  return c;
}

}  // namespace

ClosedLoop::ClosedLoop(const control::ControllerConfig& cfg, std::optional<SetpointConfig> setpoint,
                       double dt, const core::SourcePos& where)
    : m_cfg(cfg),
      m_sp(std::move(setpoint)),
      m_ctl(control::make_controller(ramped(cfg))),
      m_dt(dt) {
  const auto sps = whole_steps(cfg.sample_period, dt);
  if (!sps || *sps < 1)
    throw core::ConfigError(
        where, "control.sample_period",
        fmt::format("{} is not a whole number of flow steps (time.dt = {})", cfg.sample_period, dt),
        "a multiple of time.dt");
  const auto ss = whole_steps(cfg.start_time, cfg.sample_period);
  if (!ss || *ss < 0)
    throw core::ConfigError(
        where, "control.start_time",
        fmt::format("{} is not a whole number of samples (control.sample_period "
                    "= {})",
                    cfg.start_time, cfg.sample_period),
        "a multiple of control.sample_period, >= 0");
  m_steps_per_sample = *sps;
  m_start_sample = *ss;
  m_u0 = m_u1 = cfg.u_init(0);
}

bool ClosedLoop::sample_due(long n) const {
  return n % m_steps_per_sample == 0 && n / m_steps_per_sample == m_k;
}

double ClosedLoop::sample(double t, double y) {
  if (m_k == m_start_sample) m_base = y;
  // Before the base is measured, the commands sit at the measurement (zero error).
  const double base = m_k >= m_start_sample ? m_base : y;
  const int ell = m_cfg.horizon;
  Eigen::MatrixXd cmd(1, ell + 1);
  for (int j = 0; j <= ell; ++j)
    cmd(0, j) = !m_sp || (m_k + j < m_start_sample && m_sp->reference == "initial")
                    ? y
                    : m_sp->at(t + j * m_cfg.sample_period, base);
  const Eigen::VectorXd next = m_ctl->update(Eigen::VectorXd::Constant(1, y), cmd);
  // The channel is at u_k now: the end of the previous ramp.
  m_u0 = m_u1;
  m_u1 = next(0);
  m_t0 = t;
  ++m_k;
  return m_u1;
}

double ClosedLoop::input_at(double t) const {
  if (m_k == 0) return m_u0;
  const double s = std::clamp((t - m_t0) / m_cfg.sample_period, 0.0, 1.0);
  return m_u0 + (m_u1 - m_u0) * s;
}

double ClosedLoop::setpoint_at(double t) const {
  if (!m_sp || (m_sp->reference == "initial" && !std::isfinite(m_base))) return std::nan("");
  return m_sp->at(t, m_base);
}

void ClosedLoop::save(io::Checkpoint& ck) const {
  const control::ControllerState s = m_ctl->save();
  ck.has_controller = true;
  ck.controller_config_hash = s.config_hash;
  ck.controller_reals = s.reals;
  ck.controller_ints = s.ints;
  ck.u_current = m_u0;
  ck.u_next = m_u1;
  ck.next_sample_time = static_cast<double>(m_k) * m_cfg.sample_period;
  ck.sample_index = m_k;
  // extra_reals: [time of the last sample, setpoint base]; extra_ints: [base is set].
  const bool has_base = std::isfinite(m_base);
  ck.extra_reals = {m_t0, has_base ? m_base : 0.0};
  ck.extra_ints = {has_base ? 1 : 0};
}

void ClosedLoop::restore(const io::Checkpoint& ck, const std::string& file) {
  if (!ck.has_controller)
    throw io::CheckpointError(file +
                              ": holds no controller state, but this case has a [control] "
                              "section (start a new run instead of --restart)");
  if (ck.extra_reals.size() != 2 || ck.extra_ints.size() != 1)
    throw io::CheckpointError(file +
                              ": datasets /loop/extra_reals, /loop/extra_ints: expected 2 and "
                              "1 entries (closed-loop state of this bleedfoil version)");
  try {
    m_ctl->restore({ck.controller_config_hash, ck.controller_reals, ck.controller_ints});
  } catch (const std::invalid_argument& e) {
    throw io::CheckpointError(file + ": controller state not restored: " + e.what() +
                              " (the [control] section changed since the checkpoint was written)");
  }
  m_k = ck.sample_index;
  m_u0 = ck.u_current;
  m_u1 = ck.u_next;
  m_t0 = ck.extra_reals[0];
  m_base = ck.extra_ints[0] ? ck.extra_reals[1] : std::nan("");
  const double lo = m_cfg.u_min(0), hi = m_cfg.u_max(0);
  if (!(m_u0 >= lo && m_u0 <= hi && m_u1 >= lo && m_u1 <= hi))
    throw io::CheckpointError(
        fmt::format("{}: /loop/u_current = {}, /loop/u_next = {} outside [control.u_min, "
                    "control.u_max] = [{}, {}]",
                    file, m_u0, m_u1, lo, hi));
}

}  // namespace app
