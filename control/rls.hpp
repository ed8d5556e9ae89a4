#pragma once
/// Recursive least squares with variable-rate forgetting (seed paper eqs. 1-13; docs/pcac.md).
///
/// Model (p outputs, m inputs, order n):
///   yhat_k = -sum_{i=1..n} F_i y_{k-i} + sum_{i=0..n} G_i u_{k-i},
///   theta = vec[F_1 ... F_n G_0 ... G_n] (column-major, N = p (n p + (n+1) m) entries),
///   phi_k = [-y_{k-1}^T ... -y_{k-n}^T u_k^T ... u_{k-n}^T] (x) I_p, so phi_k theta = yhat_k.
/// Update with forgetting factor lambda_k in (0, 1]:
///   L = P_k / lambda_k,  P_{k+1} = L - L phi^T (I_p + phi L phi^T)^{-1} phi L,
///   theta_{k+1} = theta_k + P_{k+1} phi^T (y_k - phi theta_k).
/// theta_{k+1} minimises the paper's cost (4):
///   J(theta) = sum_i w_i |y_i - phi_i theta|^2 + w_{-1} (theta - theta_0)^T P_0^{-1} (theta -
///   theta_0), w_i = prod_{j=i+1..k} lambda_j, w_{-1} = prod_{j=0..k} lambda_j.
/// Variable-rate forgetting (Bruce, Goel, Bernstein, Automatica 2020), with z_i = y_i - phi_i
/// theta_i:
///   g_k = RMS(z over the last tau_n samples) / RMS(z over the last tau_d samples) - 1,
///   lambda_k = 1 / (1 + eta g_k) if g_k > g0, else 1;  lambda = 1 until tau_d residuals exist and
///   when the long-window RMS is zero. A ratio within 64 machine epsilons of 1 counts as g = 0, so
///   a constant residual gives lambda = 1 exactly.
/// Robustness: P is symmetrised after every update; forgetting is suspended (lambda = 1) when
/// trace(P)/N would exceed p_max (covariance wind-up guard); a non-finite update is rejected and
/// the previous (theta, P) kept.
#include <Eigen/Dense>
#include <cstdint>
#include <deque>
#include <vector>

namespace control {

/// Forgetting rule.
enum class Forgetting { none, constant, vrf };

/// RLS settings.
struct RlsOptions {
  int n = 2;               ///< model order n_hat
  int p = 1;               ///< outputs
  int m = 1;               ///< inputs
  double p0 = 1000;        ///< P_0 = p0 I
  Eigen::VectorXd theta0;  ///< initial theta (size N)
  Forgetting forgetting = Forgetting::vrf;
  double lambda = 1.0;  ///< constant forgetting factor
  double eta = 0.1;     ///< VRF gain
  int tau_n = 5;        ///< VRF short window (samples)
  int tau_d = 25;       ///< VRF long window (samples)
  double g0 = 0.0;      ///< VRF dead zone
  double p_max = 1e8;   ///< wind-up guard on trace(P)/N
};

/// Size of theta for order n, p outputs, m inputs.
inline int theta_size(int n, int p, int m) {
  return p * (n * p + (n + 1) * m);
}

/// Variable-rate forgetting rule on a stream of residuals.
class VrfRule {
 public:
  VrfRule(double eta, int tau_n, int tau_d, double g0);
  /// Adds residual z_k (any dimension) and returns lambda_k.
  double update(const Eigen::VectorXd& z);
  /// Last g_k (0 before tau_d residuals exist).
  double g() const { return m_g; }
  void save(std::vector<double>& r, std::vector<int64_t>& i) const;
  void restore(const double*& r, const int64_t*& i);

 private:
  double m_eta, m_g0;
  int m_tau_n, m_tau_d;
  std::deque<double> m_sq;  // |z|^2 of the last tau_d residuals, oldest first
  double m_g = 0.0;
};

/// Recursive least squares identification of theta.
class Rls {
 public:
  explicit Rls(const RlsOptions& o);
  /// Builds phi_k (p x N) from y_{k-1..k-n} (ypast[0] = y_{k-1}) and u_{k..k-n} (upast[0] = u_k).
  static Eigen::MatrixXd regressor(const std::vector<Eigen::VectorXd>& ypast,
                                   const std::vector<Eigen::VectorXd>& upast, int n, int p, int m);
  /// One update with measurement y_k and regressor phi_k. Returns lambda_k used.
  double update(const Eigen::VectorXd& y, const Eigen::MatrixXd& phi);
  /// Update with a given forgetting factor (bypasses the rule; used by tests).
  void update_with_lambda(const Eigen::VectorXd& y, const Eigen::MatrixXd& phi, double lambda);

  const Eigen::VectorXd& theta() const { return m_theta; }
  const Eigen::MatrixXd& P() const { return m_P; }
  double lambda() const { return m_lambda; }
  /// True when the last update was skipped (innovation covariance not positive definite, or a
  /// non-finite covariance or estimate): theta and P kept their previous values.
  bool last_update_skipped() const { return m_skipped; }
  /// A-priori residual of the last update.
  const Eigen::VectorXd& residual() const { return m_z; }
  /// F_i (i = 1..n) and G_i (i = 0..n), p x p and p x m, from theta.
  static Eigen::MatrixXd F(const Eigen::VectorXd& theta, int i, int n, int p, int m);
  static Eigen::MatrixXd G(const Eigen::VectorXd& theta, int i, int n, int p, int m);

  void save(std::vector<double>& r, std::vector<int64_t>& i) const;
  void restore(const double*& r, const int64_t*& i);

 private:
  RlsOptions m_o;
  Eigen::VectorXd m_theta;
  Eigen::MatrixXd m_P;
  Eigen::VectorXd m_z;
  double m_lambda = 1.0;
  bool m_skipped = false;
  VrfRule m_vrf;
};

}  // namespace control
