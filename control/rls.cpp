#include "control/rls.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace control {

VrfRule::VrfRule(double eta, int tau_n, int tau_d, double g0)
    : m_eta(eta), m_g0(g0), m_tau_n(tau_n), m_tau_d(tau_d) {
  if (tau_n < 1 || tau_d <= tau_n) throw std::invalid_argument("VrfRule: need 1 <= tau_n < tau_d");
}

double VrfRule::update(const Eigen::VectorXd& z) {
  m_sq.push_back(z.squaredNorm());
  while (static_cast<int>(m_sq.size()) > m_tau_d) m_sq.pop_front();
  m_g = 0.0;
  if (static_cast<int>(m_sq.size()) < m_tau_d) return 1.0;
  double sd = 0.0, sn = 0.0;
  for (int i = 0; i < m_tau_d; ++i) {
    sd += m_sq[i];
    if (i >= m_tau_d - m_tau_n) sn += m_sq[i];
  }
  if (!(sd > 0.0)) return 1.0;
  const double ratio = std::sqrt((sn / m_tau_n) / (sd / m_tau_d));
  double g = ratio - 1.0;
  if (std::abs(g) <= 64 * std::numeric_limits<double>::epsilon()) g = 0.0;
  m_g = g;
  if (g <= m_g0 || g <= 0.0) return 1.0;
  return 1.0 / (1.0 + m_eta * g);
}

void VrfRule::save(std::vector<double>& r, std::vector<int64_t>& i) const {
  i.push_back(static_cast<int64_t>(m_sq.size()));
  for (double v : m_sq) r.push_back(v);
  r.push_back(m_g);
}

void VrfRule::restore(const double*& r, const int64_t*& i) {
  const int64_t n = *i++;
  m_sq.assign(r, r + n);
  r += n;
  m_g = *r++;
}

Rls::Rls(const RlsOptions& o)
    : m_o(o),
      m_vrf(o.forgetting == Forgetting::vrf ? VrfRule(o.eta, o.tau_n, o.tau_d, o.g0)
                                            : VrfRule(0.0, 1, 2, 0.0)) {
  const int N = theta_size(o.n, o.p, o.m);
  if (o.theta0.size() != N) throw std::invalid_argument("Rls: theta0 has the wrong size");
  m_theta = o.theta0;
  m_P = o.p0 * Eigen::MatrixXd::Identity(N, N);
  m_z = Eigen::VectorXd::Zero(o.p);
}

Eigen::MatrixXd Rls::regressor(const std::vector<Eigen::VectorXd>& ypast,
                               const std::vector<Eigen::VectorXd>& upast, int n, int p, int m) {
  const int len = n * p + (n + 1) * m;
  Eigen::RowVectorXd psi(len);
  for (int i = 0; i < n; ++i) psi.segment(i * p, p) = -ypast[i].transpose();
  for (int i = 0; i <= n; ++i) psi.segment(n * p + i * m, m) = upast[i].transpose();
  // psi (x) I_p
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(p, len * p);
  for (int c = 0; c < len; ++c)
    for (int r = 0; r < p; ++r) phi(r, c * p + r) = psi(c);
  return phi;
}

Eigen::MatrixXd Rls::F(const Eigen::VectorXd& theta, int i, int n, int p, int m) {
  // Theta = [F_1 .. F_n G_0 .. G_n] is p x len, stored column-major in theta.
  Eigen::MatrixXd out(p, p);
  for (int c = 0; c < p; ++c) out.col(c) = theta.segment(((i - 1) * p + c) * p, p);
  return out;
}

Eigen::MatrixXd Rls::G(const Eigen::VectorXd& theta, int i, int n, int p, int m) {
  Eigen::MatrixXd out(p, m);
  for (int c = 0; c < m; ++c) out.col(c) = theta.segment((n * p + i * m + c) * p, p);
  return out;
}

double Rls::update(const Eigen::VectorXd& y, const Eigen::MatrixXd& phi) {
  m_z = y - phi * m_theta;
  double lambda = 1.0;
  if (m_o.forgetting == Forgetting::constant) lambda = m_o.lambda;
  if (m_o.forgetting == Forgetting::vrf) lambda = m_vrf.update(m_z);
  // Wind-up guard: no forgetting while the covariance is already large.
  if (lambda < 1.0 && m_P.trace() / static_cast<double>(m_P.rows()) / lambda > m_o.p_max)
    lambda = 1.0;
  update_with_lambda(y, phi, lambda);
  return m_lambda;
}

void Rls::update_with_lambda(const Eigen::VectorXd& y, const Eigen::MatrixXd& phi, double lambda) {
  const Eigen::VectorXd z = y - phi * m_theta;
  m_z = z;
  const Eigen::MatrixXd L = m_P / lambda;
  const Eigen::MatrixXd Lphit = L * phi.transpose();  // N x p
  Eigen::MatrixXd S = phi * Lphit;
  S.diagonal().array() += 1.0;
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  Eigen::MatrixXd P = L - Lphit * llt.solve(Lphit.transpose());
  P = 0.5 * (P + P.transpose()).eval();
  const Eigen::VectorXd theta = m_theta + P * (phi.transpose() * z);
  m_skipped = llt.info() != Eigen::Success || !P.allFinite() || !theta.allFinite();
  if (m_skipped) return;
  m_P = std::move(P);
  m_theta = theta;
  m_lambda = lambda;
}

void Rls::save(std::vector<double>& r, std::vector<int64_t>& i) const {
  r.insert(r.end(), m_theta.data(), m_theta.data() + m_theta.size());
  r.insert(r.end(), m_P.data(), m_P.data() + m_P.size());
  r.insert(r.end(), m_z.data(), m_z.data() + m_z.size());
  r.push_back(m_lambda);
  m_vrf.save(r, i);
}

void Rls::restore(const double*& r, const int64_t*& i) {
  for (Eigen::Index k = 0; k < m_theta.size(); ++k) m_theta[k] = *r++;
  for (Eigen::Index k = 0; k < m_P.size(); ++k) m_P.data()[k] = *r++;
  for (Eigen::Index k = 0; k < m_z.size(); ++k) m_z[k] = *r++;
  m_lambda = *r++;
  m_vrf.restore(r, i);
}

}  // namespace control
