#pragma once
/// Controllers of the bleed channel: PCAC, PCACi (predictive cost adaptive control), PI and an
/// open-loop input schedule (plant step tests), behind one interface (docs/pcac.md,
/// docs/control.md).
///
/// Timing: at sample k the controller receives y_k (u_k is the input it returned at k-1, or
/// u_init) and returns u_{k+1}. PCAC: RLS on (u, y) -> theta_{k+1}; predictor Y = Gamma + T U;
/// QP  min (Y - Rr)^T Q (Y - Rr) + dU^T R dU + eps^T S eps  s.t. Umin <= U <= Umax,
/// dUmin <= dU <= dUmax, ymin - eps <= Y <= ymax + eps, eps >= 0, with dU = D_1 U - [u_k; 0..].
/// PCACi optimises V (U = 1 (x) u_k + (L (x) I) V), weights dV = D_1 V - [v_k; 0..] with R and
/// bounds V by the move limits. PI: velocity form with saturated increment and output.
/// Schedule: sample k is at t_k = k sample_period; u_{k+1} = u(t_{k+1}) with u(t) piecewise
/// constant (u_init before the first row and before start_time, rows[i].u on
/// [rows[i].t, rows[i+1].t)); y and the commands are ignored.
/// On a QP failure the input is held (clipped to the limits) and the reason recorded.
#include <toml++/toml.h>

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "control/config_reader.hpp"
#include "control/qp.hpp"
#include "control/rls.hpp"

namespace control {

enum class ControllerType { pcac, pcaci, pi, schedule };

/// One row of an open-loop schedule: the input is u (m) from time t on.
struct ScheduleRow {
  double t = 0.0;
  Eigen::VectorXd u;
};

/// Every parameter of the [control] table.
struct ControllerConfig {
  ControllerType type = ControllerType::pcac;
  double sample_period = 1.0;  ///< time between samples (time units of the case)
  double start_time = 0.0;     ///< first sample time whose input the controller sets
  int p = 1, m = 1;            ///< outputs, inputs (the config reader sets 1, 1)
  Eigen::VectorXd u_init, u_min, u_max, du_min, du_max;  ///< m each
  Eigen::VectorXd y_min, y_max;                          ///< p each; +-inf = no output constraint
  int n_hat = 2;
  int horizon = 20;
  Eigen::MatrixXd q_bar, p_bar;  ///< p x p
  Eigen::MatrixXd r;             ///< m x m
  double s = 1e4;                ///< slack weight (times I)
  bool preview = false;
  bool y_offset_first_sample = true;
  RlsOptions rls;
  int qp_max_iterations = 0;  ///< 0 = automatic bound
  double kp = 0.0, ki = 0.0;  ///< PI gains per sample
  /// type = schedule: rows with t strictly increasing (time units of the case), every u within
  /// [u_min, u_max] and every change between samples within [du_min, du_max].
  std::vector<ScheduleRow> schedule;
};

/// Parses the [control] table (null = absent). Fills `resolved` with every effective value and
/// appends KeyDocs to `docs`. Throws ConfigError.
ControllerConfig parse_controller_config(const toml::table* table, toml::table& resolved,
                                         std::vector<KeyDoc>* docs,
                                         const std::string& path = "control");

/// FNV-1a fingerprint of a configuration (every field, bit patterns of the doubles).
std::uint64_t config_hash(const ControllerConfig& c);

/// Complete internal state, for checkpoints.
struct ControllerState {
  std::uint64_t config_hash = 0;
  std::vector<double> reals;
  std::vector<std::int64_t> ints;
};

/// What the last update did.
struct Diagnostics {
  Eigen::VectorXd theta;  ///< identified coefficients (empty for PI and schedule)
  double lambda = 1.0;    ///< forgetting factor used
  /// "optimal", "infeasible", ..., "inactive" before start, "pi", "schedule"
  std::string qp_status = "none";
  int qp_iterations = 0;
  Eigen::VectorXd predicted_y;  ///< l p predicted outputs (offset added back)
  Eigen::VectorXd planned_u;    ///< l m planned inputs
  std::string note;             ///< why an input was held
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// y: y_k (p). commands: p x c with column j = r_{k+j} (c >= 1; missing columns hold the
  /// last one). Returns u_{k+1} (m), always finite and within [u_min, u_max].
  virtual Eigen::VectorXd update(const Eigen::VectorXd& y, const Eigen::MatrixXd& commands) = 0;
  virtual const Diagnostics& diagnostics() const = 0;
  virtual ControllerState save() const = 0;
  /// Throws std::invalid_argument if the state was saved with another configuration.
  virtual void restore(const ControllerState& s) = 0;
  virtual const ControllerConfig& config() const = 0;
};

/// Builds the controller selected by c.type.
std::unique_ptr<Controller> make_controller(const ControllerConfig& c);

}  // namespace control
