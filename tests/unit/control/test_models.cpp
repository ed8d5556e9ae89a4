// RLS (convergence, batch least squares of cost (4), VRF behaviour) and the l-step predictor
// (forward simulation, explicit F_p/G_p/F_d/G_d matrices, BOCF).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "control/predictor.hpp"
#include "control/rls.hpp"

using namespace control;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

ArxModel random_model(std::mt19937_64& g, int n, int p, int m, double scale) {
  std::normal_distribution<double> N(0.0, 1.0);
  VectorXd th(theta_size(n, p, m));
  for (auto& v : th) v = scale * N(g);
  return ArxModel::from_theta(th, n, p, m);
}

// One step of the ARX recursion from newest-first histories.
VectorXd arx_step(const ArxModel& md, const std::vector<VectorXd>& y_nf,
                  const std::vector<VectorXd>& u_nf) {
  VectorXd y = md.G[0] * u_nf[0];
  for (int i = 1; i <= md.n; ++i) y += -md.F[i - 1] * y_nf[i - 1] + md.G[i] * u_nf[i];
  return y;
}

struct ArxSim {
  int n, p, m;
  std::vector<VectorXd> y, u;  // newest first; y: y_{k-1}.., u: u_k..
  ArxSim(int n_, int p_, int m_)
      : n(n_), p(p_), m(m_), y(n_, VectorXd::Zero(p_)), u(n_ + 1, VectorXd::Zero(m_)) {}
  // Applies u_k and returns (phi_k, y_k).
  std::pair<MatrixXd, VectorXd> step(const ArxModel& md, const VectorXd& uk) {
    u.insert(u.begin(), uk);
    u.pop_back();
    const MatrixXd phi = Rls::regressor(y, u, n, p, m);
    const VectorXd yk = arx_step(md, y, u);
    y.insert(y.begin(), yk);
    y.pop_back();
    return {phi, yk};
  }
};

}  // namespace

TEST(Rls, RegressorTimesThetaIsModelOutput) {
  std::mt19937_64 g(1);
  const int n = 3, p = 2, m = 2;
  VectorXd th = VectorXd::Random(theta_size(n, p, m));
  const ArxModel md = ArxModel::from_theta(th, n, p, m);
  std::vector<VectorXd> y(n), u(n + 1);
  for (auto& v : y) v = VectorXd::Random(p);
  for (auto& v : u) v = VectorXd::Random(m);
  EXPECT_LT((Rls::regressor(y, u, n, p, m) * th - arx_step(md, y, u)).norm(), 1e-14);
}

TEST(Rls, ConvergesToTrueCoefficientsNoiseFree) {
  std::mt19937_64 g(2);
  std::normal_distribution<double> N(0.0, 1.0);
  // y_k = 0.5 y_{k-1} - 0.1 y_{k-2} + u_{k-1} - 0.4 u_{k-2}: F = [-0.5, 0.1], G = [0, 1, -0.4]
  VectorXd truth(5);
  truth << -0.5, 0.1, 0.0, 1.0, -0.4;
  const ArxModel md = ArxModel::from_theta(truth, 2, 1, 1);
  for (Forgetting fg : {Forgetting::none, Forgetting::constant, Forgetting::vrf}) {
    RlsOptions o;
    o.n = 2;
    o.theta0 = VectorXd::Constant(5, 0.01);
    o.forgetting = fg;
    o.lambda = 0.98;
    o.p0 = fg == Forgetting::none ? 1e8 : 1000;
    Rls rls(o);
    ArxSim sim(2, 1, 1);
    for (int k = 0; k < 2000; ++k) {
      auto [phi, y] = sim.step(md, VectorXd::Constant(1, N(g)));
      rls.update(y, phi);
    }
    EXPECT_LT((rls.theta() - truth).lpNorm<Eigen::Infinity>(), 1e-8) << static_cast<int>(fg);
    EXPECT_LT((rls.P() - rls.P().transpose()).norm(), 1e-12 * rls.P().norm());
  }
}

TEST(Rls, IllConditionedUpdateIsSkippedAndReported) {
  RlsOptions o;
  o.n = 2;
  o.theta0 = VectorXd::Constant(5, 0.01);
  o.forgetting = Forgetting::none;
  o.p0 = 1e300;  // phi P phi^T overflows for a regressor of size ~1e5
  Rls rls(o);
  MatrixXd phi = MatrixXd::Constant(1, 5, 1e5);
  const VectorXd theta0 = rls.theta();
  const MatrixXd P0 = rls.P();
  rls.update(VectorXd::Constant(1, 1.0), phi);
  EXPECT_TRUE(rls.last_update_skipped());
  EXPECT_EQ(rls.theta(), theta0);
  EXPECT_EQ(rls.P(), P0);
  // A well-posed update afterwards is taken and clears the flag.
  Rls ok(RlsOptions{2, 1, 1, 1000, VectorXd::Constant(5, 0.01)});
  ok.update(VectorXd::Constant(1, 1.0), MatrixXd::Constant(1, 5, 0.5));
  EXPECT_FALSE(ok.last_update_skipped());
  EXPECT_NE(ok.theta(), theta0);
}

TEST(Rls, EqualsBatchLeastSquaresOfCost4) {
  // MIMO (p = 2, m = 2), noisy data, VRF so that the lambda_k vary.
  std::mt19937_64 g(3);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 2, p = 2, m = 2, Nt = theta_size(n, p, m);
  const ArxModel md = random_model(g, n, p, m, 0.2);
  RlsOptions o;
  o.n = n, o.p = p, o.m = m, o.p0 = 10.0, o.eta = 0.5;
  o.theta0 = VectorXd::LinSpaced(Nt, -0.1, 0.1);
  Rls rls(o);
  ArxSim sim(n, p, m);
  std::vector<MatrixXd> phis;
  std::vector<VectorXd> ys;
  std::vector<double> lambdas;
  int forgetting_steps = 0;
  for (int k = 0; k < 200; ++k) {
    VectorXd u(m);
    for (auto& v : u) v = N(g);
    auto [phi, y] = sim.step(md, u);
    if (k == 120) y.array() += 3.0;  // an outlier burst to trigger forgetting
    for (auto& v : y) v += 0.05 * N(g);
    rls.update(y, phi);
    phis.push_back(phi), ys.push_back(y), lambdas.push_back(rls.lambda());
    forgetting_steps += rls.lambda() < 1.0;
  }
  ASSERT_GT(forgetting_steps, 0);
  const int K = static_cast<int>(ys.size());
  MatrixXd A = MatrixXd::Zero(Nt, Nt);
  VectorXd b = VectorXd::Zero(Nt);
  double rho = 1.0;
  for (int i = K - 1; i >= 0; --i) {  // w_i = prod_{j > i} lambda_j
    A += rho * phis[i].transpose() * phis[i];
    b += rho * phis[i].transpose() * ys[i];
    rho *= lambdas[i];
  }
  A += rho / o.p0 * MatrixXd::Identity(Nt, Nt);
  b += rho / o.p0 * o.theta0;
  const VectorXd batch = A.ldlt().solve(b);
  EXPECT_LT((rls.theta() - batch).norm() / batch.norm(), 1e-10);
}

TEST(Vrf, LambdaExactlyOneOnZeroOrConstantResidual) {
  for (double c : {0.0, 1e-7, 0.3, 123.0}) {
    VrfRule v(0.5, 5, 25, 0.0);
    for (int k = 0; k < 200; ++k)
      EXPECT_EQ(v.update(VectorXd::Constant(1, c)), 1.0) << c << " " << k;
  }
  VrfRule v(0.5, 5, 25, 0.0);
  for (int k = 0; k < 24; ++k) EXPECT_EQ(v.update(VectorXd::Constant(1, k % 2 ? 5.0 : -3.0)), 1.0);
}

TEST(Vrf, DropsAfterPlantChangeAndThetaReconverges) {
  std::mt19937_64 g(4);
  std::normal_distribution<double> N(0.0, 1.0);
  VectorXd a(5), b(5);
  a << -0.5, 0.1, 0.0, 1.0, -0.4;
  b << -0.2, 0.3, 0.0, -0.5, 0.2;
  RlsOptions o;
  o.n = 2, o.eta = 0.5;
  o.theta0 = VectorXd::Constant(5, 0.01);
  Rls rls(o);
  ArxSim sim(2, 1, 1);
  double min_after = 1.0;
  for (int k = 0; k < 2000; ++k) {
    const ArxModel md = ArxModel::from_theta(k < 1000 ? a : b, 2, 1, 1);
    auto [phi, y] = sim.step(md, VectorXd::Constant(1, N(g)));
    rls.update(y, phi);
    if (k == 999) {
      EXPECT_LT((rls.theta() - a).lpNorm<Eigen::Infinity>(), 1e-8);
    }
    if (k >= 1000 && k < 1010) min_after = std::min(min_after, rls.lambda());
  }
  EXPECT_LT(min_after, 0.9);
  EXPECT_LT((rls.theta() - b).lpNorm<Eigen::Infinity>(), 1e-8);
  std::cout << "[vrf] min lambda in the 10 samples after the change: " << min_after << "\n";
}

TEST(Vrf, StationaryNoiseDistributionWithAndWithoutDeadZone) {
  for (double g0 : {0.0, 0.25, 0.5}) {
    std::mt19937_64 g(5);
    std::normal_distribution<double> N(0.0, 1.0);
    VrfRule v(0.3, 5, 25, g0);
    std::vector<double> lam;
    for (int k = 0; k < 20000; ++k) {
      const double l = v.update(VectorXd::Constant(1, N(g)));
      if (k >= 25) lam.push_back(l);
    }
    std::sort(lam.begin(), lam.end());
    const double frac = static_cast<double>(std::count_if(lam.begin(), lam.end(),
                                                          [](double x) { return x < 1.0; })) /
                        static_cast<double>(lam.size());
    double mean = 0;
    for (double x : lam) mean += x / static_cast<double>(lam.size());
    std::cout << "[vrf] eta 0.3, g0 " << g0 << ": lambda < 1 in " << 100 * frac
              << " % of samples, mean " << mean << ", 1 % quantile " << lam[lam.size() / 100]
              << ", 10 % quantile " << lam[lam.size() / 10] << "\n";
    if (g0 == 0.0) {
      EXPECT_GT(frac, 0.25);
      EXPECT_LT(frac, 0.55);
    } else {
      EXPECT_LT(frac, 0.25);
    }
  }
}

TEST(Predictor, EqualsForwardSimulationAndExplicitMatricesAndBocf) {
  std::mt19937_64 g(6);
  for (auto [n, p, m] :
       {std::tuple{1, 1, 1}, std::tuple{2, 1, 1}, std::tuple{3, 2, 2}, std::tuple{4, 1, 3}}) {
    const int ell = 12;
    const ArxModel md = random_model(g, n, p, m, 0.3);
    // Past data y_{k-n+1..k} (only n needed by the predictor) plus u_{k-n+1..k}; the true
    // history one step further back enters only through y, which is what the model uses.
    VectorXd ypast = VectorXd::Random(n * p), upast = VectorXd::Random(n * m),
             U = VectorXd::Random(ell * m);
    const Prediction pr = predict(md, ypast, upast, ell);
    const VectorXd Y = pr.Gamma + pr.T * U;
    // forward simulation of the ARX recursion
    std::vector<VectorXd> yh, uh;  // newest first
    for (int i = n - 1; i >= 0; --i) yh.push_back(ypast.segment(i * p, p));
    for (int i = n - 1; i >= 0; --i) uh.push_back(upast.segment(i * m, m));
    uh.push_back(VectorXd::Zero(m));  // u_{k-n}: multiplied by G_n only for y_k, never needed
    VectorXd Ysim(ell * p);
    for (int i = 0; i < ell; ++i) {
      uh.insert(uh.begin(), U.segment(i * m, m));
      uh.pop_back();
      const VectorXd y = arx_step(md, yh, uh);
      yh.insert(yh.begin(), y);
      yh.pop_back();
      Ysim.segment(i * p, p) = y;
    }
    EXPECT_LT((Y - Ysim).norm(), 1e-12 * (1.0 + Ysim.norm())) << n << p << m;
    // explicit F_p, G_p, F_d, G_d (F_p solved by forward substitution)
    const PredictorMatrices M = predictor_matrices(md, ell);
    const VectorXd rhs = -M.Fd * ypast + M.Gd * upast + M.Gp * U;
    const VectorXd Ymat = M.Fp.triangularView<Eigen::UnitLower>().solve(rhs);
    EXPECT_LT((Y - Ymat).norm(), 1e-12 * (1.0 + Y.norm()));
    EXPECT_LT((pr.T - M.Fp.triangularView<Eigen::UnitLower>().solve(M.Gp)).norm(),
              1e-12 * (1.0 + pr.T.norm()));
    // BOCF: reproduces y_k from its state, then predicts the same Y
    Bocf b = bocf(md, ypast, upast);
    const VectorXd uk = upast.tail(m);
    EXPECT_LT((b.C * b.x + b.D * uk - ypast.tail(p)).norm(), 1e-13);
    VectorXd x = b.A * b.x + b.B * uk, Yb(ell * p);
    for (int i = 0; i < ell; ++i) {
      const VectorXd ui = U.segment(i * m, m);
      Yb.segment(i * p, p) = b.C * x + b.D * ui;
      x = b.A * x + b.B * ui;
    }
    EXPECT_LT((Y - Yb).norm(), 1e-12 * (1.0 + Y.norm()));
  }
}
