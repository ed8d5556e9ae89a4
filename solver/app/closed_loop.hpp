#pragma once
/// The closed loop of the case runner: setpoint commands, the controller's sampling, and the
/// actuator ramp between samples.
///
/// Timing (docs/time-and-ale.md, "The closed loop"). The controller samples every
/// `control.sample_period` T, an integer number S of flow steps dt, from the start of the run:
/// sample k is taken at t_k = k T from the state at t_k (output row n = k S, before the step
/// n -> n+1). It reads the sensor y_k (the first probe), asks the controller for u_{k+1} with the
/// commands r(t_k), r(t_k + T), ..., r(t_k + l T), and the actuator ramps the channel input
/// linearly in time from u_k at t_k to u_{k+1} at t_{k+1}:
///     u(t) = u_k + (u_{k+1} - u_k) (t - t_k) / T,   t_k <= t <= t_{k+1},
/// so the width w = w0 (1 - u) ramps linearly too, and the plunge amplitude h(t) =
/// ChannelActuator::amplitude(u(t)) is exact (not linearised). Identification runs from the
/// first sample; the first command comes from the sample at `control.start_time` (a whole number
/// of samples), so u = control.u_init (0 by default: fully open) up to start_time.
///
/// Setpoint commands ([setpoint]): a constant, piecewise-constant steps, or a piecewise-linear
/// table of (time, value) pairs, either as absolute sensor values or as changes from the
/// sensor value measured at the sample at control.start_time (reference = "initial").
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ale/actuator.hpp"
#include "control/controller.hpp"
#include "solver/core/config.hpp"
#include "solver/io/checkpoint.hpp"

namespace app {

/// The [setpoint] section.
struct SetpointConfig {
  std::string kind = "constant";       ///< constant | steps | table
  std::string reference = "absolute";  ///< absolute | initial (change from y at the first sample)
  double value = 0.0;                  ///< kind = constant
  std::vector<double> times, values;   ///< kind = steps | table (times strictly increasing)
  /// Command at time t relative to `base` (the sensor value at the first sample for
  /// reference = "initial", otherwise ignored).
  double at(double t, double base) const;
  static SetpointConfig parse(core::Section s);
};

/// The [initial] section: the flow a closed-loop (or any unsteady) case starts from.
struct InitialConfig {
  /// Case file that produces the initial flow (relative to this config file); empty: start
  /// from the freestream.
  std::filesystem::path from_case;
  /// Its checkpoint; empty: <parent of this run's output directory>/<its case.name>/checkpoint.h5.
  std::filesystem::path checkpoint;
  /// "same": from_case runs on this case's mesh (its [mesh] section must be equal) and its
  /// state is taken as it is; "interpolate": from_case may use another mesh (e.g. another
  /// level) and its final state is interpolated onto this one (flow::transfer_state).
  std::string mesh = "same";
  core::SourcePos where;  ///< position of from_case (for errors found later)
  static InitialConfig parse(core::Section s);
};

/// Sampling schedule and actuator state of a closed-loop run.
class ClosedLoop {
 public:
  /// `dt`: the flow step. Throws core::ConfigError at `where` (the [control] table) when the
  /// sample period or the start time is not a whole number of flow steps.
  /// Without a setpoint (an open-loop schedule) the commands equal the measurement and the
  /// recorded setpoint is NaN.
  ClosedLoop(const control::ControllerConfig& cfg, std::optional<SetpointConfig> setpoint,
             double dt, const core::SourcePos& where);

  const control::Controller& controller() const { return *m_ctl; }
  /// Whether a sample is due at the start of step `n` (state at t_n).
  bool sample_due(long n) const;
  /// Takes sample k at time t (= t_k) from the sensor value y; returns u_{k+1}. Updates the
  /// ramp: from now on u(t) ramps from the current input to u_{k+1}.
  double sample(double t, double y);
  /// The channel input at time t (the ramp; u_init before the first sample).
  double input_at(double t) const;
  /// Setpoint at time t (NaN before the first sample when the reference is the initial value).
  double setpoint_at(double t) const;

  long samples() const { return m_k; }
  double u_current() const { return m_u0; }  ///< input at the last sample time (ramp start)
  double u_next() const { return m_u1; }     ///< input at the next sample time (ramp end)
  double last_sample_time() const { return m_t0; }
  /// Setpoint base (sensor value at the sample at start_time; NaN before it).
  double base() const { return m_base; }

  /// Copies the controller's state and the ramp into `ck` (has_controller, loop fields).
  void save(io::Checkpoint& ck) const;
  /// Restores from `ck`; throws io::CheckpointError naming `file` when the checkpoint's
  /// controller was configured differently or its loop state does not fit this schedule.
  void restore(const io::Checkpoint& ck, const std::string& file);

 private:
  control::ControllerConfig m_cfg;
  std::optional<SetpointConfig> m_sp;
  std::unique_ptr<control::Controller> m_ctl;
  double m_dt = 0.0;
  long m_steps_per_sample = 1, m_start_sample = 0;
  long m_k = 0;       // samples taken
  double m_t0 = 0.0;  // time of the last sample (ramp start)
  double m_u0 = 0.0;  // u at m_t0
  double m_u1 = 0.0;  // u at m_t0 + T
  double m_base = std::nan("");
};

}  // namespace app
