#pragma once
/// Discrete-time SISO test plants and the closed-loop driver of `bleedfoil control`.
///
/// Transfer function in powers of z^-1 with an integer input delay d:
///   y_k = -sum_{i=1..na} a_i y_{k-i} + sum_{i=0..nb} b_i u_{k-d-i}   (a_0 = 1).
/// Sampled first-order plus dead time tau dy/dt = -y + K u(t - theta), u held over each sample
/// (exact zero-order-hold): with theta = (d + f) T, 0 <= f < 1, a = exp(-T/tau),
///   y_{k+1} = a y_k + K (1 - a^{1-f}) u_{k-d} + K (a^{1-f} - a) u_{k-d-1}.
/// State space x_{k+1} = A x_k + B u_k, y_k = C x_k + D u_k.
/// u_k is applied over [k, k+1); y_k is measured at t_k. History before k = 0 is the equilibrium
/// at u_init; the measured output is y + output_offset + disturbances + noise.
#include <toml++/toml.h>

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "control/config_reader.hpp"
#include "control/controller.hpp"

namespace control {

/// One plant model as a transfer function (all kinds are converted to this or to state space).
struct PlantModel {
  bool state_space = false;
  std::vector<double> num, den;  ///< b_0.., a_0 = 1, ...
  int delay = 0;
  Eigen::MatrixXd A, B, C, D;
};

struct PlantConfig {
  PlantModel model;
  double output_offset = 0.0;
  double noise_std = 0.0;
  std::uint64_t seed = 1;
  std::vector<std::pair<long, double>> disturbances;  ///< (k, step added to y from k on)
  long change_step = -1;  ///< the model switches to `changed` from this step on (-1 = never)
  PlantModel changed;
};

struct LoopConfig {
  long steps = 100;
  std::vector<std::pair<long, double>> setpoint;  ///< (k, r) pieces, r held until the next k
  double r_at(long k) const;
};

/// Exact ZOH discretisation of K e^{-theta s} / (tau s + 1) at sample period T.
PlantModel fopdt_model(double gain, double tau, double dead_time, double T);

/// Parses [plant]; `sample_period` of the controller is checked against an fopdt plant's.
PlantConfig parse_plant_config(const toml::table* table, toml::table& resolved,
                               std::vector<KeyDoc>* docs, double sample_period);
/// Parses [loop].
LoopConfig parse_loop_config(const toml::table* table, toml::table& resolved,
                             std::vector<KeyDoc>* docs);

/// The three tables of a `bleedfoil control` case.
struct CaseConfig {
  ControllerConfig control;
  PlantConfig plant;
  LoopConfig loop;
  toml::table resolved;  ///< keys "control", "plant", "loop" with every default filled in
};
/// Parses [control], [plant] and [loop] of `root` (other top-level keys are left to the caller).
CaseConfig parse_case(const toml::table& root, std::vector<KeyDoc>* docs);

/// A running plant.
class Plant {
 public:
  Plant(const PlantConfig& c, double u_init);
  /// Output y_k measured at t_k when u_k is applied over [k, k+1). Call once per k, then advance().
  double measure(double u_k);
  /// Moves to k + 1.
  void advance();
  long k() const { return m_k; }

 private:
  double model_output(const PlantModel& m) const;
  PlantConfig m_c;
  long m_k = 0;
  std::vector<double> m_u, m_y;  // newest first: u_{k-1}, ...; y_{k-1}, ...
  Eigen::VectorXd m_x;
  std::mt19937_64 m_rng;
};

/// One row of the closed-loop record.
struct LoopRow {
  long k;
  double t, r, y, e, u, lambda;
  Eigen::VectorXd theta;
  std::string qp_status;
  int qp_iterations;
  std::string event;  ///< what the controller did about a fault (Diagnostics::note), or empty
};

/// control.csv, the closed-loop record of `bleedfoil control` and of `bleedfoil run`: header
/// "k,t,r,y,e,u,lambda[,theta_1..theta_N],qp_status,qp_iterations,event" (theta columns for PCAC
/// and PCACi: N = theta_size(n_hat, p, m)), and one row per sample (doubles with 17 digits).
/// `event` is empty unless the controller met a fault (a failed QP, a skipped RLS update, a
/// non-finite measurement) and says what it did; commas and quotes in it become ';' and '\''.
std::string loop_csv_header(const ControllerConfig& c);
std::string loop_csv_row(const LoopRow& r);

/// Runs the loop for `steps` samples, calling `on_row` after each. `u_k` in a row is the input
/// applied over [k, k+1). If `stop_after` >= 0, returns after that many rows (for restart tests).
void run_loop(Plant& plant, Controller& ctl, const LoopConfig& loop, long first_k,
              const std::function<void(const LoopRow&)>& on_row, double& u_now,
              long stop_after = -1);

}  // namespace control
