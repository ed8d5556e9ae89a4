// Tests of the pseudo-transient Newton-Krylov solver (solver/time/steady.hpp) on a synthetic
// DiscreteSystem: a 1-D nonlinear convection-diffusion-reaction system with block size 2,
//
//   d/dx f(U) - nu d2U/dx2 + s(U) = q(x) on (0, 1),  U = (u, w),
//   f = (u^2/2, u w),  s = (u^3 + (u - w)/2, w^3 + (w - u)/2),  q = (2 + sin 2 pi x, 1 + cos 2 pi
//   x),
//
// Dirichlet values at both ends, N cells of width h. Face flux: Rusanov with a constant
// dissipation speed a (smooth in U), plus the central diffusion flux -nu (U_R - U_L)/h. The
// "second-order" residual reconstructs U_L, U_R with the unlimited kappa = 1/3 MUSCL formula;
// the first-order residual uses the cell values. jacobian() is the exact (analytic) Jacobian
// of the first-order residual, checked below against finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "solver/core/config.hpp"
#include "solver/time/steady.hpp"
#include "tests/unit/flow/failing_preconditioner.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

class CdrSystem : public flow::DiscreteSystem {
 public:
  explicit CdrSystem(int n, double nu = 0.02, bool second_order = true)
      : m_n(n), m_h(1.0 / n), m_nu(nu), m_second(second_order), m_area(n, 1.0 / n) {}

  int n_cells() const override { return m_n; }
  int n_var() const override { return 2; }

  void residual(const Eigen::VectorXd& U, Eigen::VectorXd& R) override {
    R.setZero(U.size());
    for (int f = 0; f <= m_n; ++f) {
      double ul[2], ur[2];
      face_states(U, f, ul, ur);
      double fl[2];
      flux(ul, ur, fl);
      if (f > 0)
        for (int k = 0; k < 2; ++k) R[2 * (f - 1) + k] += fl[k];
      if (f < m_n)
        for (int k = 0; k < 2; ++k) R[2 * f + k] -= fl[k];
    }
    for (int i = 0; i < m_n; ++i) {
      const double x = (i + 0.5) * m_h, u = U[2 * i], w = U[2 * i + 1];
      R[2 * i] += m_h * (u * u * u + 0.5 * (u - w) - (2.0 + std::sin(2 * kPi * x)));
      R[2 * i + 1] += m_h * (w * w * w + 0.5 * (w - u) - (1.0 + std::cos(2 * kPi * x)));
    }
  }

  linalg::BlockSparseMatrix pattern() const override {
    std::vector<std::array<int, 2>> edges;
    for (int i = 0; i + 1 < m_n; ++i) edges.push_back({i, i + 1});
    return linalg::BlockSparseMatrix::from_edges(m_n, 2, edges);
  }

  void jacobian(const Eigen::VectorXd& U, linalg::BlockSparseMatrix& J) override {
    J.zero();
    // Face f between cells f-1 (left) and f (right), first-order states.
    for (int f = 0; f <= m_n; ++f) {
      double dl[4], dr[4];
      const double* ul = f > 0 ? &U[2 * (f - 1)] : kLeft;
      const double* ur = f < m_n ? &U[2 * f] : kRight;
      flux_derivatives(ul, ur, dl, dr);
      if (f > 0) {
        J.add_block(f - 1, f - 1, dl);
        if (f < m_n) J.add_block(f - 1, f, dr);
      }
      if (f < m_n) {
        double ndl[4], ndr[4];
        for (int k = 0; k < 4; ++k) {
          ndl[k] = -dl[k];
          ndr[k] = -dr[k];
        }
        J.add_block(f, f, ndr);
        if (f > 0) J.add_block(f, f - 1, ndl);
      }
    }
    for (int i = 0; i < m_n; ++i) {
      const double u = U[2 * i], w = U[2 * i + 1];
      const double ds[4] = {m_h * (3 * u * u + 0.5), -0.5 * m_h, -0.5 * m_h,
                            m_h * (3 * w * w + 0.5)};
      J.add_block(i, i, ds);
    }
  }

  const std::vector<double>& cell_area() const override { return m_area; }

  void spectral_radius(const Eigen::VectorXd& /*U*/, std::vector<double>& lambda) override {
    lambda.assign(m_n, 2.0 * (kA + 2.0 * m_nu / m_h));
  }

  bool admissible(const Eigen::VectorXd& U, int* worst_cell) const override {
    for (int i = 0; i < m_n; ++i) {
      if (!(U[2 * i] > 0.0) || !std::isfinite(U[2 * i + 1])) {
        if (worst_cell) *worst_cell = i;
        return false;
      }
    }
    return true;
  }

  /// Initial guess: linear interpolation of the boundary values.
  Eigen::VectorXd initial() const {
    Eigen::VectorXd U(2 * m_n);
    for (int i = 0; i < m_n; ++i) {
      const double x = (i + 0.5) * m_h;
      for (int k = 0; k < 2; ++k) U[2 * i + k] = (1 - x) * kLeft[k] + x * kRight[k];
    }
    return U;
  }

  static constexpr double kA = 3.0;
  static constexpr double kLeft[2] = {1.0, 0.5};
  static constexpr double kRight[2] = {1.2, 0.2};

 private:
  const double* cell(const Eigen::VectorXd& U, int i) const {
    if (i < 0) return kLeft;
    if (i >= m_n) return kRight;
    return &U[2 * i];
  }
  void face_states(const Eigen::VectorXd& U, int f, double* ul, double* ur) const {
    const double* a = cell(U, f - 1);
    const double* b = cell(U, f);
    for (int k = 0; k < 2; ++k) {
      ul[k] = a[k];
      ur[k] = b[k];
    }
    if (!m_second || f == 0 || f == m_n) return;
    const double* am = cell(U, f - 2);
    const double* bp = cell(U, f + 1);
    const double kap = 1.0 / 3.0;
    for (int k = 0; k < 2; ++k) {
      ul[k] += 0.25 * ((1 - kap) * (a[k] - am[k]) + (1 + kap) * (b[k] - a[k]));
      ur[k] -= 0.25 * ((1 - kap) * (bp[k] - b[k]) + (1 + kap) * (b[k] - a[k]));
    }
  }
  void flux(const double* ul, const double* ur, double* f) const {
    const double fl[2] = {0.5 * ul[0] * ul[0], ul[0] * ul[1]};
    const double fr[2] = {0.5 * ur[0] * ur[0], ur[0] * ur[1]};
    for (int k = 0; k < 2; ++k)
      f[k] = 0.5 * (fl[k] + fr[k]) - 0.5 * kA * (ur[k] - ul[k]) - m_nu * (ur[k] - ul[k]) / m_h;
  }
  void flux_derivatives(const double* ul, const double* ur, double* dl, double* dr) const {
    const double c = 0.5 * kA + m_nu / m_h;
    // f'(U) = [[u, 0], [w, u]], row-major.
    dl[0] = 0.5 * ul[0] + c;
    dl[1] = 0.0;
    dl[2] = 0.5 * ul[1];
    dl[3] = 0.5 * ul[0] + c;
    dr[0] = 0.5 * ur[0] - c;
    dr[1] = 0.0;
    dr[2] = 0.5 * ur[1];
    dr[3] = 0.5 * ur[0] - c;
  }

  int m_n;
  double m_h, m_nu;
  bool m_second;
  std::vector<double> m_area;
};

/// Decorator: the residual is NaN (in cell 3, equation 1) when the state is further than
/// `delta` (max norm) from `origin`, for the first `failures` such calls (-1: always).
class NanSystem : public flow::DiscreteSystem {
 public:
  NanSystem(flow::DiscreteSystem& inner, Eigen::VectorXd origin, double delta, int failures)
      : m_in(inner), m_origin(std::move(origin)), m_delta(delta), m_left(failures) {}
  int n_cells() const override { return m_in.n_cells(); }
  int n_var() const override { return m_in.n_var(); }
  void residual(const Eigen::VectorXd& U, Eigen::VectorXd& R) override {
    m_in.residual(U, R);
    if (m_left != 0 && (U - m_origin).lpNorm<Eigen::Infinity>() > m_delta) {
      R[3 * 2 + 1] = std::numeric_limits<double>::quiet_NaN();
      if (m_left > 0) --m_left;
      ++m_nan_calls;
    }
  }
  linalg::BlockSparseMatrix pattern() const override { return m_in.pattern(); }
  void jacobian(const Eigen::VectorXd& U, linalg::BlockSparseMatrix& J) override {
    m_in.jacobian(U, J);
  }
  const std::vector<double>& cell_area() const override { return m_in.cell_area(); }
  void spectral_radius(const Eigen::VectorXd& U, std::vector<double>& l) override {
    m_in.spectral_radius(U, l);
  }
  bool admissible(const Eigen::VectorXd& U, int* c) const override { return m_in.admissible(U, c); }
  int nan_calls() const { return m_nan_calls; }

 private:
  flow::DiscreteSystem& m_in;
  Eigen::VectorXd m_origin;
  double m_delta;
  int m_left;
  int m_nan_calls = 0;
};

/// Decorator: admissible only within `delta` (max norm) of `origin`.
class FenceSystem : public NanSystem {
 public:
  FenceSystem(flow::DiscreteSystem& inner, Eigen::VectorXd origin, double delta)
      : NanSystem(inner, origin, 1e300, 0), m_origin(std::move(origin)), m_delta(delta) {}
  bool admissible(const Eigen::VectorXd& U, int* c) const override {
    if ((U - m_origin).lpNorm<Eigen::Infinity>() > m_delta) {
      if (c) *c = 7;
      return false;
    }
    return NanSystem::admissible(U, c);
  }

 private:
  Eigen::VectorXd m_origin;
  double m_delta;
};

double residual_l2(flow::DiscreteSystem& s, const Eigen::VectorXd& U) {
  Eigen::VectorXd R;
  s.residual(U, R);
  return R.norm();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TimeSteadyTestSystem, AnalyticJacobianMatchesFiniteDifferencesOfFirstOrderResidual) {
  CdrSystem s(12, 0.02, false);
  Eigen::VectorXd U = s.initial();
  for (int j = 0; j < U.size(); ++j) U[j] += 0.1 * std::sin(1.7 * j);
  auto J = s.pattern();
  s.jacobian(U, J);
  const Eigen::MatrixXd Ja = J.to_dense();
  Eigen::VectorXd R0, R1, R2;
  s.residual(U, R0);
  // Central differences: the residual is a cubic polynomial in U, truncation error h^2 |R'''|.
  const double h = 1e-5;
  double max_err = 0.0;
  for (int j = 0; j < U.size(); ++j) {
    Eigen::VectorXd Up = U, Um = U;
    Up[j] += h;
    Um[j] -= h;
    s.residual(Up, R1);
    s.residual(Um, R2);
    max_err = std::max(max_err, ((R1 - R2) / (2 * h) - Ja.col(j)).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(max_err, 1e-8);
}

TEST(TimeSteady, ConvergesTenOrdersWithDefaults) {
  CdrSystem s(64);
  Eigen::VectorXd U = s.initial();
  const double r0 = residual_l2(s, U);
  flow::SteadyOptions o;
  int calls = 0;
  const auto res = flow::solve_steady(s, U, o, [&](const flow::SteadyIterate& it) {
    EXPECT_EQ(it.iteration, calls);
    EXPECT_EQ(it.rms.size(), 2u);
    ++calls;
  });
  EXPECT_TRUE(res.converged);
  EXPECT_LE(res.relative_drop, 1e-10);
  EXPECT_EQ(calls, res.iterations + 1);
  EXPECT_EQ(res.failed_steps, 0);
  EXPECT_LT(res.iterations, 40);
  // The density-equation criterion is met; the whole residual has dropped as well.
  EXPECT_LT(residual_l2(s, U), 1e-9 * r0);
  EXPECT_GT(res.factorizations, 0);
  EXPECT_LT(res.factorizations, res.iterations + 1);
  EXPECT_GT(res.linear_iterations, res.iterations);  // the first-order preconditioner is inexact
}

TEST(TimeSteady, KluIlu0AndSchwarzPreconditioners) {
  for (const std::string name : {"klu", "ilu0", "schwarz"}) {
    CdrSystem s(64);
    Eigen::VectorXd U = s.initial();
    flow::SteadyOptions o;
    o.linear_solver = name;
    const auto res = flow::solve_steady(s, U, o);
    EXPECT_TRUE(res.converged) << name;
    EXPECT_LE(res.relative_drop, 1e-10) << name;
  }
}

TEST(TimeSteady, NewtonConvergesQuadraticallyWithLargeCflAndExactPreconditioner) {
  // First-order system: jacobian() is the exact Jacobian of residual(), so with CFL = 1e12 the
  // preconditioner is (up to the 1e-12 diagonal) the exact Newton matrix.
  CdrSystem s(64, 0.02, false);
  Eigen::VectorXd U = s.initial();
  flow::SteadyOptions o;
  o.cfl_initial = 1e12;
  o.cfl_max = 1e12;
  // The forward-difference product is linear only to ~sqrt(eps_mach) (1 + ||U||) ~ 1e-7
  // relative; with the exact preconditioner GMRES stops after one or two iterations.
  o.gmres_tolerance = 1e-6;
  o.gmres_max_iterations = 20;
  o.refactor_interval = 1;  // a fresh Jacobian every step
  o.orders = 13;
  o.residual_floor = 0.0;
  flow::NewtonKrylovSolver solver(s, o);
  const auto res = solver.solve(U);
  ASSERT_GE(res.history.size(), 4u);
  std::vector<double> r;
  for (const auto& h : res.history) r.push_back(h.relative_drop);
  // Quadratic convergence r_{n+1} = C_n r_n^2 with a bounded C_n (here 0.3 .. 2.3): checked as
  // r_{n+1} <= 10 r_n^2 and as the observed order p_n = log(r_{n+1}/r_n) / log(r_n/r_{n-1})
  // > 1.6 (p_n = 2 + log(C_n/C_{n-1}) / log(r_n/r_{n-1}) drifts from 2 as C_n varies; linear
  // convergence would give p_n ~ 1), over the steps in the asymptotic range (r_n < 1e-1) and
  // above round-off (r_{n+1} > 1e-12).
  int checked = 0;
  for (std::size_t n = 1; n + 1 < r.size(); ++n) {
    if (r[n] < 1e-1 && r[n + 1] > 1e-12) {
      const double p = std::log(r[n + 1] / r[n]) / std::log(r[n] / r[n - 1]);
      EXPECT_GT(p, 1.6) << "step " << n << ": " << r[n - 1] << " " << r[n] << " " << r[n + 1];
      EXPECT_LE(r[n + 1], 10.0 * r[n] * r[n]) << "step " << n;
      ++checked;
    }
  }
  EXPECT_GE(checked, 1);
  EXPECT_LE(res.iterations, 7);
  EXPECT_LE(res.linear_iterations, 3 * res.iterations);
}

TEST(TimeSteady, InexactNewtonWithFirstOrderPreconditionerIsFastAtLargeCfl) {
  // Second-order residual, first-order preconditioner: superlinear, few steps.
  CdrSystem s(64);
  Eigen::VectorXd U = s.initial();
  flow::SteadyOptions o;
  o.cfl_initial = 1e12;
  o.cfl_max = 1e12;
  o.gmres_tolerance = 1e-5;
  o.gmres_restart = 100;
  o.gmres_max_iterations = 200;
  o.orders = 13;
  o.residual_floor = 0.0;
  const auto res = flow::solve_steady(s, U, o);
  EXPECT_TRUE(res.converged);
  EXPECT_LE(res.iterations, 6);
  ASSERT_GE(res.history.size(), 4u);
  EXPECT_LT(res.history[3].relative_drop, 1e-5);
}

TEST(TimeSteady, RepeatedRunsAreBitwiseIdentical) {
  std::vector<Eigen::VectorXd> out;
  std::vector<std::vector<double>> hist;
  for (int run = 0; run < 2; ++run) {
    CdrSystem s(48);
    Eigen::VectorXd U = s.initial();
    flow::SteadyOptions o;
    o.refactor_interval = 3;
    const auto res = flow::solve_steady(s, U, o);
    out.push_back(U);
    std::vector<double> h;
    for (const auto& it : res.history) {
      h.push_back(it.cfl);
      h.push_back(it.rms[0]);
      h.push_back(it.rms[1]);
      h.push_back(it.linear_iterations);
      h.push_back(it.refactored);
    }
    hist.push_back(h);
  }
  EXPECT_EQ(out[0], out[1]);
  EXPECT_EQ(hist[0], hist[1]);
}

TEST(TimeSteady, NanResidualCutsCflAndRetries) {
  CdrSystem inner(48);
  const Eigen::VectorXd U0 = inner.initial();
  NanSystem s(inner, U0, 1e-5, 2);
  Eigen::VectorXd U = U0;
  flow::SteadyOptions o;
  o.cfl_initial = 10.0;
  o.cfl_cut = 0.1;
  o.cfl_min = 0.01;
  const auto res = flow::solve_steady(s, U, o);
  EXPECT_EQ(s.nan_calls(), 2);
  EXPECT_EQ(res.failed_steps, 2);
  ASSERT_GE(res.history.size(), 2u);
  EXPECT_DOUBLE_EQ(res.history[1].cfl, 0.1);  // 10 -> 1 -> 0.1
  EXPECT_EQ(res.history[1].failed_attempts, 2);
  EXPECT_TRUE(res.converged);
}

TEST(TimeSteady, PersistentNanGivesClearError) {
  CdrSystem inner(48);
  const Eigen::VectorXd U0 = inner.initial();
  NanSystem s(inner, U0, 1e-5, -1);
  Eigen::VectorXd U = U0;
  flow::SteadyOptions o;
  o.cfl_initial = 10.0;
  o.cfl_min = 0.1;
  const std::string msg = error_of([&] { flow::solve_steady(s, U, o); });
  EXPECT_NE(msg.find("steady solver: step 1 failed 3 time(s) in a row, last at CFL 0.1"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("non-finite residual at cell 3, equation 1 (Eq1)"), std::string::npos) << msg;
  EXPECT_EQ(U, U0);  // the last accepted state is kept
}

// A factorization that fails for lack of memory stops the solve at once: a smaller CFL has the
// same pattern and fill. Other factorization failures cut the CFL and retry.
TEST(TimeSteady, OutOfMemoryInTheFactorizationStopsWithoutRetries) {
  CdrSystem s(48);
  const Eigen::VectorXd U0 = s.initial();
  flow::SteadyOptions o;
  o.max_retries = 4;
  {
    auto prec = std::make_unique<flow::ftest::FailingPreconditioner>(true, -1);
    flow::ftest::FailingPreconditioner& p = *prec;
    flow::NewtonKrylovSolver solver(s, o, std::move(prec));
    Eigen::VectorXd U = U0;
    bool resource = false;
    std::string msg;
    try {
      solver.solve(U);
    } catch (const flow::SteadyResourceError& e) {
      resource = true;
      msg = e.what();
    }
    EXPECT_TRUE(resource);
    EXPECT_EQ(p.calls(), 1);
    EXPECT_NE(msg.find("step 1: the preconditioner factorization failed for lack of resources"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("UMFPACK_ERROR_out_of_memory"), std::string::npos) << msg;
    EXPECT_EQ(U, U0);
  }
  {
    // The same count of plain failures: retried at smaller CFL, then converged.
    auto prec = std::make_unique<flow::ftest::FailingPreconditioner>(false, 2);
    flow::ftest::FailingPreconditioner& p = *prec;
    flow::NewtonKrylovSolver solver(s, o, std::move(prec));
    Eigen::VectorXd U = U0;
    const auto res = solver.solve(U);
    EXPECT_EQ(res.failed_steps, 2);
    EXPECT_GE(p.calls(), 3);
    EXPECT_TRUE(res.converged);
  }
  EXPECT_THROW(flow::NewtonKrylovSolver(s, o, nullptr), std::invalid_argument);
}

TEST(TimeSteady, InadmissibleUpdateIsUnderRelaxedOrRejected) {
  CdrSystem inner(48);
  const Eigen::VectorXd U0 = inner.initial();
  {
    // Reachable fence: the first full step leaves it, the positivity search halves alpha.
    FenceSystem s(inner, U0, 2e-3);
    Eigen::VectorXd U = U0;
    flow::SteadyOptions o;
    o.cfl_initial = 1.0;
    o.max_iterations = 1;
    const auto res = flow::solve_steady(s, U, o);
    ASSERT_EQ(res.history.size(), 2u);
    EXPECT_LT(res.history[1].relaxation, 1.0);
    EXPECT_GE(res.history[1].relaxation, o.min_relaxation);
    EXPECT_LE((U - U0).lpNorm<Eigen::Infinity>(), 2e-3);
  }
  {
    FenceSystem s(inner, U0, 1e-12);
    Eigen::VectorXd U = U0;
    flow::SteadyOptions o;
    o.max_retries = 2;
    const std::string msg = error_of([&] { flow::solve_steady(s, U, o); });
    EXPECT_NE(msg.find("failed 3 time(s) in a row"), std::string::npos) << msg;
    EXPECT_NE(msg.find("inadmissible state at cell 7"), std::string::npos) << msg;
  }
}

TEST(TimeSteady, InadmissibleInitialStateIsAnError) {
  CdrSystem s(16);
  Eigen::VectorXd U = s.initial();
  U[2 * 5] = -1.0;
  const std::string msg = error_of([&] { flow::solve_steady(s, U, {}); });
  EXPECT_NE(msg.find("initial state is not admissible at cell 5"), std::string::npos) << msg;
}

TEST(TimeSteady, ImplicitEulerTimeTermSolvesTheUnsteadyResidual) {
  // F(U) = A/dt (U - Un) + R(U): one backward-Euler step, the building block of BDF2 dual time.
  CdrSystem s(32);
  const Eigen::VectorXd Un = s.initial();
  const double dt = 0.05;
  flow::TimeTerm tt;
  tt.diag = Eigen::VectorXd::Constant(Un.size(), (1.0 / 32) / dt);
  tt.rhs = -tt.diag.cwiseProduct(Un);
  Eigen::VectorXd U = Un;
  flow::SteadyOptions o;
  o.orders = 12;
  flow::NewtonKrylovSolver solver(s, o);
  const auto res = solver.solve(U, &tt);
  EXPECT_TRUE(res.converged);
  Eigen::VectorXd R;
  s.residual(U, R);
  const Eigen::VectorXd F = tt.diag.cwiseProduct(U) + tt.rhs + R;
  Eigen::VectorXd R0;
  s.residual(Un, R0);
  EXPECT_LT(F.norm(), 1e-11 * R0.norm());
  // The step moved the state, but not to the steady solution (R != 0).
  EXPECT_GT((U - Un).norm(), 1e-3);
  EXPECT_GT(R.norm(), 1e-3 * R0.norm());
  // The same solver object is reused for a second step (analysis kept).
  tt.rhs = -tt.diag.cwiseProduct(U);
  const auto res2 = solver.solve(U, &tt);
  EXPECT_TRUE(res2.converged);
}

TEST(TimeSteadyPolicy, RefactorDueIsAPureFunctionOfTheHistory) {
  flow::SteadyOptions o;
  o.refactor_cfl_ratio = 2.0;
  o.refactor_interval = 5;
  o.refactor_gmres_iterations = 20;
  flow::RefactorHistory h;
  EXPECT_TRUE(flow::refactor_due(h, 10.0, o));  // nothing factorized yet
  h.have_factorization = true;
  h.cfl_at_factorization = 10.0;
  h.steps_since_factorization = 1;
  h.last_gmres_iterations = 5;
  EXPECT_FALSE(flow::refactor_due(h, 19.9, o));
  EXPECT_FALSE(flow::refactor_due(h, 5.01, o));
  EXPECT_TRUE(flow::refactor_due(h, 20.1, o));
  EXPECT_TRUE(flow::refactor_due(h, 4.99, o));
  h.steps_since_factorization = 5;
  EXPECT_TRUE(flow::refactor_due(h, 10.0, o));
  h.steps_since_factorization = 1;
  h.last_gmres_iterations = 21;
  EXPECT_TRUE(flow::refactor_due(h, 10.0, o));
  h.last_gmres_iterations = 5;
  h.last_gmres_converged = false;
  EXPECT_TRUE(flow::refactor_due(h, 10.0, o));
  h.last_gmres_converged = true;
  h.last_step_failed = true;
  EXPECT_TRUE(flow::refactor_due(h, 10.0, o));
  h.last_step_failed = false;
  // Saturation: CFLs above it count as equal in the ratio test.
  o.refactor_cfl_saturation = 1e4;
  h.cfl_at_factorization = 2e4;
  EXPECT_FALSE(flow::refactor_due(h, 1e9, o));
  EXPECT_FALSE(flow::refactor_due(h, 5.01e3, o));
  EXPECT_TRUE(flow::refactor_due(h, 4.99e3, o));
  h.cfl_at_factorization = 3e3;
  EXPECT_TRUE(flow::refactor_due(h, 1e9, o));  // min(1e9, 1e4) / 3e3 = 3.3 > 2
  h.cfl_at_factorization = 6e3;
  EXPECT_FALSE(flow::refactor_due(h, 1e9, o));  // 1e4 / 6e3 = 1.7
  o.refactor_cfl_saturation = 0.0;
  EXPECT_TRUE(flow::refactor_due(h, 1e9, o));
}

TEST(TimeSteadyPolicy, SerCflRampAndClamp) {
  flow::SteadyOptions o;
  o.cfl_initial = 10.0;
  o.cfl_min = 0.5;
  o.cfl_max = 1e4;
  o.ser_exponent = 1.0;
  EXPECT_DOUBLE_EQ(flow::ser_cfl(1.0, 1.0, 1.0, o), 10.0);
  EXPECT_DOUBLE_EQ(flow::ser_cfl(1.0, 0.01, 1.0, o), 1000.0);
  EXPECT_DOUBLE_EQ(flow::ser_cfl(1.0, 1e-6, 1.0, o), 1e4);
  EXPECT_DOUBLE_EQ(flow::ser_cfl(1.0, 10.0, 1.0, o), 1.0);
  EXPECT_DOUBLE_EQ(flow::ser_cfl(1.0, 1e3, 1.0, o), 0.5);
  EXPECT_DOUBLE_EQ(flow::ser_cfl(1.0, 0.01, 0.1, o), 100.0);
  o.ser_exponent = 0.5;
  EXPECT_DOUBLE_EQ(flow::ser_cfl(1.0, 0.01, 1.0, o), 100.0);
  EXPECT_DOUBLE_EQ(flow::ser_cfl(1.0, 0.0, 1.0, o), 1e4);
}

TEST(TimeSteadyConfig, ParsesDefaultsValuesAndRejectsBadInput) {
  {
    auto c = core::Config::parse("", "t.toml");
    auto root = c.root();
    const auto o = flow::SteadyOptions::parse(root.sub("steady", "steady solver"));
    const flow::SteadyOptions d;
    EXPECT_EQ(o.cfl_initial, d.cfl_initial);
    EXPECT_EQ(o.orders, 10.0);
    EXPECT_EQ(o.linear_solver, "umfpack");
    EXPECT_GE(o.cfl_max, 1e4);
  }
  {
    auto c = core::Config::parse(
        "[steady]\ncfl_initial = 5\ncfl_max = 1e6\nser_exponent = 0.8\nmax_iterations = 300\n"
        "orders = 12\nlinear_solver = \"klu\"\ngmres_restart = 40\ngmres_tolerance = 1e-4\n"
        "refactor_interval = 3\n",
        "t.toml");
    auto root = c.root();
    const auto o = flow::SteadyOptions::parse(root.sub("steady", ""));
    EXPECT_EQ(o.cfl_initial, 5.0);
    EXPECT_EQ(o.cfl_max, 1e6);
    EXPECT_EQ(o.ser_exponent, 0.8);
    EXPECT_EQ(o.max_iterations, 300);
    EXPECT_EQ(o.orders, 12.0);
    EXPECT_EQ(o.linear_solver, "klu");
    EXPECT_EQ(o.gmres_restart, 40);
    EXPECT_EQ(o.gmres_tolerance, 1e-4);
    EXPECT_EQ(o.refactor_interval, 3);
  }
  const auto parse_error = [](const std::string& text) {
    auto c = core::Config::parse(text, "t.toml");
    auto root = c.root();
    return error_of([&] { flow::SteadyOptions::parse(root.sub("steady", "")); });
  };
  std::string msg = parse_error("[steady]\ncfl_inital = 5\n");
  EXPECT_NE(msg.find("t.toml:2:1: steady.cfl_inital: unknown key (did you mean 'cfl_initial'?)"),
            std::string::npos)
      << msg;
  msg = parse_error("[steady]\nlinear_solver = \"lu\"\n");
  EXPECT_NE(msg.find("steady.linear_solver"), std::string::npos) << msg;
  EXPECT_NE(msg.find("umfpack"), std::string::npos) << msg;
  msg = parse_error("[steady]\ncfl_initial = 1e13\n");  // above the default cfl_max 1e12
  EXPECT_NE(msg.find("steady.cfl_initial"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cfl_min <= cfl_initial <= cfl_max"), std::string::npos) << msg;
  msg = parse_error("[steady]\norders = -1\n");
  EXPECT_NE(msg.find("steady.orders: value -1 is out of range"), std::string::npos) << msg;
  msg = parse_error("[steady]\ngmres_tolerance = 1e-3\ngmres_tolerance_max = 1e-4\n");
  EXPECT_NE(msg.find("steady.gmres_tolerance_max"), std::string::npos) << msg;
  EXPECT_NE(msg.find("gmres_tolerance <= gmres_tolerance_max"), std::string::npos) << msg;
  msg = parse_error("[steady]\nlinear_solver = \"schwarz\"\nschwarz_parts = 3\n");
  EXPECT_NE(msg.find("t.toml:3:17: steady.schwarz_parts"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a power of two"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1, 2, 4, 8"), std::string::npos) << msg;
  msg = parse_error("[steady]\nschwarz_overlap = 17\n");
  EXPECT_NE(msg.find("steady.schwarz_overlap: value 17 is out of range"), std::string::npos) << msg;
  {
    auto c = core::Config::parse(
        "[steady]\nlinear_solver = \"schwarz\"\nschwarz_parts = 4\nschwarz_overlap = 1\n",
        "t.toml");
    auto root = c.root();
    const auto o = flow::SteadyOptions::parse(root.sub("steady", ""));
    EXPECT_EQ(o.linear_solver, "schwarz");
    EXPECT_EQ(o.schwarz_parts, 4);
    EXPECT_EQ(o.schwarz_overlap, 1);
  }
  // Defaults: fixed forcing term for steady solves, 1e-4 .. 0.1 inside time steps.
  EXPECT_EQ(flow::SteadyOptions{}.gmres_tolerance_max, 0.0);
  EXPECT_EQ(flow::SteadyOptions::unsteady_defaults().gmres_tolerance, 1e-4);
  EXPECT_EQ(flow::SteadyOptions::unsteady_defaults().gmres_tolerance_max, 0.1);
  // The time steps' stop rule, chosen by issue 4's 1e-4 history criterion over 40 time units
  // (docs/time-and-ale.md, "Newton stop rule"; 4 orders missed it).
  EXPECT_EQ(flow::SteadyOptions::unsteady_defaults().orders, 5.0);
}

TEST(TimeSteady, ResidualNamesFollowSu2) {
  EXPECT_EQ(flow::residual_names(5)[4], "rms[nu]");
  EXPECT_EQ(flow::residual_names(4)[0], "rms[Rho]");
  EXPECT_EQ(flow::residual_names(2)[1], "rms[Eq1]");
}

namespace {

/// Impulsive start in miniature: per cell (u, w) with
///   R_u = h (u - w),   R_w = K h (w - 1),
/// started from u = 1e-3, w = 0. The measured (first) equation starts almost converged while w
/// is far off; w then drags u and ||R_u|| grows by ~1e2 before it decays, like the density
/// residual of a boundary layer forming from a uniform freestream. Linear, exact Jacobian.
class ImpulsiveStartSystem : public flow::DiscreteSystem {
 public:
  explicit ImpulsiveStartSystem(int n) : m_n(n), m_h(1.0 / n), m_area(n, 1.0 / n) {}
  int n_cells() const override { return m_n; }
  int n_var() const override { return 2; }
  void residual(const Eigen::VectorXd& U, Eigen::VectorXd& R) override {
    R.resize(U.size());
    for (int i = 0; i < m_n; ++i) {
      R[2 * i] = m_h * (U[2 * i] - U[2 * i + 1]);
      R[2 * i + 1] = kK * m_h * (U[2 * i + 1] - 1.0);
    }
  }
  linalg::BlockSparseMatrix pattern() const override {
    return linalg::BlockSparseMatrix::from_edges(m_n, 2, {});
  }
  void jacobian(const Eigen::VectorXd&, linalg::BlockSparseMatrix& J) override {
    J.zero();
    const double b[4] = {m_h, -m_h, 0.0, kK * m_h};
    for (int i = 0; i < m_n; ++i) J.add_block(i, i, b);
  }
  const std::vector<double>& cell_area() const override { return m_area; }
  void spectral_radius(const Eigen::VectorXd&, std::vector<double>& lambda) override {
    lambda.assign(m_n, 5.0 * m_h);
  }
  bool admissible(const Eigen::VectorXd& U, int* worst) const override {
    if (U.allFinite()) return true;
    if (worst) *worst = 0;
    return false;
  }
  Eigen::VectorXd initial() const {
    Eigen::VectorXd U = Eigen::VectorXd::Zero(2 * m_n);
    for (int i = 0; i < m_n; ++i) U[2 * i] = 1e-3;
    return U;
  }
  static constexpr double kK = 5.0;

 private:
  int m_n;
  double m_h;
  std::vector<double> m_area;
};

}  // namespace

TEST(TimeSteady, SerFromTheRunningMaximumSurvivesAnImpulsiveStart) {
  ImpulsiveStartSystem s(8);
  flow::SteadyOptions o;
  o.cfl_initial = 1.0;
  o.cfl_max = 1e8;
  o.max_iterations = 60;
  Eigen::VectorXd U = s.initial();
  double peak = 0.0, first = 0.0;
  std::vector<double> norms;
  const auto res = flow::solve_steady(s, U, o, [&](const flow::SteadyIterate& it) {
    norms.push_back(it.rms[0]);
    if (it.iteration == 0) first = it.rms[0];
    // The CFL of step n is SER from the peak of steps 0..n-1 at the norm of step n-1: it never
    // falls below cfl_initial without failures (the old rule, norm0/norm, gave 1e-2 here).
    if (it.iteration > 0) {
      EXPECT_DOUBLE_EQ(it.cfl, flow::ser_cfl(peak, norms[norms.size() - 2], 1.0, o));
      EXPECT_GE(it.cfl, o.cfl_initial);
    }
    peak = std::max(peak, it.rms[0]);
    EXPECT_DOUBLE_EQ(it.drop_from_max, it.rms[0] / peak);
    EXPECT_DOUBLE_EQ(it.drop_from_first, it.rms[0] / first);
    EXPECT_DOUBLE_EQ(it.relative_drop, it.drop_from_max);
  });
  EXPECT_GT(peak, 50.0 * first);  // the test really has a transient
  EXPECT_TRUE(res.converged);
  EXPECT_EQ(res.failed_steps, 0);
  EXPECT_LE(res.drop_from_max, 1e-10);
  EXPECT_LT(res.iterations, 25);
  // Exact solution u = w = 1.
  EXPECT_LT((U - Eigen::VectorXd::Ones(U.size())).lpNorm<Eigen::Infinity>(), 1e-8);

  // residual_reference = "first": 10 orders below the (small) initial value.
  o.residual_reference = "first";
  Eigen::VectorXd U2 = s.initial();
  const auto r2 = flow::solve_steady(s, U2, o);
  EXPECT_TRUE(r2.converged);
  EXPECT_LE(r2.drop_from_first, 1e-10);
  EXPECT_DOUBLE_EQ(r2.relative_drop, r2.drop_from_first);
  EXPECT_GE(r2.iterations, res.iterations);
}

TEST(TimeSteady, ReferenceNormCountsTheOrdersFromAnotherState) {
  // A start near the solution (a converged state, perturbed): 10 orders below its own small
  // residual lie under the round-off floor; counted from the freestream-like initial state's
  // residual (SteadyOptions::reference_norm, what [initial] fields sets), it converges at once.
  CdrSystem s(64);
  Eigen::VectorXd U = s.initial();
  const double r_initial = [&] {
    Eigen::VectorXd R(U.size());
    s.residual(U, R);
    double q = 0.0;
    for (Eigen::Index i = 0; i < R.size(); i += s.n_var()) q += R[i] * R[i];
    return std::sqrt(q / s.n_cells());
  }();
  flow::SteadyOptions o;
  ASSERT_TRUE(flow::solve_steady(s, U, o).converged);
  for (Eigen::Index i = 0; i < U.size(); ++i) U[i] *= 1.0 + 1e-6 * std::sin(0.1 * i);
  Eigen::VectorXd U2 = U;
  o.max_iterations = 15;
  const auto own = flow::solve_steady(s, U, o);
  o.reference_norm = r_initial;
  const auto ref = flow::solve_steady(s, U2, o);
  EXPECT_TRUE(ref.converged);
  EXPECT_LE(ref.iterations, 5);
  EXPECT_LE(ref.relative_drop, 1e-10);
  EXPECT_GT(own.iterations, ref.iterations);
  o.residual_reference = "first";  // the "first" reference starts from it too
  Eigen::VectorXd U3 = U2;
  EXPECT_TRUE(flow::solve_steady(s, U3, o).converged);
}

TEST(TimeSteadyConfig, ResidualReferenceIsAChoice) {
  const auto parse = [](const std::string& text) {
    auto c = core::Config::parse(text, "t.toml");
    auto root = c.root();
    return flow::SteadyOptions::parse(root.sub("steady", ""));
  };
  EXPECT_EQ(parse("").residual_reference, "max");
  EXPECT_EQ(parse("[steady]\nresidual_reference = \"first\"\n").residual_reference, "first");
  const std::string msg = error_of([&] { parse("[steady]\nresidual_reference = \"peak\"\n"); });
  EXPECT_NE(msg.find("steady.residual_reference"), std::string::npos) << msg;
  EXPECT_NE(msg.find("first"), std::string::npos) << msg;
}

namespace {

/// R(u) = atan(u - 1) per cell (no coupling): Newton's method from |u - 1| > 1.39 overshoots
/// and diverges, with |R| growing each step; a backtracking line search on |R| converges.
/// One cell, one unknown: residual r(u) and derivative dr(u) from the derived class.
class ScalarSystem : public flow::DiscreteSystem {
 public:
  int n_cells() const override { return 1; }
  int n_var() const override { return 1; }
  void residual(const Eigen::VectorXd& U, Eigen::VectorXd& R) override {
    R.resize(1);
    R[0] = r(U[0]);
  }
  linalg::BlockSparseMatrix pattern() const override {
    return linalg::BlockSparseMatrix::from_edges(1, 1, {});
  }
  void jacobian(const Eigen::VectorXd& U, linalg::BlockSparseMatrix& J) override {
    J.zero();
    const double d = dr(U[0]);
    J.add_block(0, 0, &d);
  }
  const std::vector<double>& cell_area() const override { return m_area; }
  void spectral_radius(const Eigen::VectorXd&, std::vector<double>& lambda) override {
    lambda.assign(1, 1.0);
  }
  bool admissible(const Eigen::VectorXd& U, int*) const override { return std::isfinite(U[0]); }

 private:
  virtual double r(double u) const = 0;
  virtual double dr(double u) const = 0;
  std::vector<double> m_area{1.0};
};

class AtanSystem : public ScalarSystem {
  double r(double u) const override { return std::atan(u - 1.0); }
  double dr(double u) const override { return 1.0 / (1.0 + (u - 1.0) * (u - 1.0)); }
};

}  // namespace

TEST(TimeSteady, LineSearchRescuesAnOvershootingNewtonStep) {
  AtanSystem s;
  flow::TimeTerm tt;  // a negligible time term: Newton's method on atan
  tt.diag = Eigen::VectorXd::Constant(1, 1e-12);
  tt.rhs = Eigen::VectorXd::Zero(1);
  flow::SteadyOptions o = flow::SteadyOptions::unsteady_defaults();
  o.orders = 8;
  EXPECT_EQ(o.line_search, 4);  // the unsteady default
  Eigen::VectorXd U = Eigen::VectorXd::Constant(1, 4.0);
  const auto with = flow::NewtonKrylovSolver(s, o).solve(U, &tt);
  EXPECT_TRUE(with.converged);
  EXPECT_NEAR(U[0], 1.0, 1e-7);
  o.line_search = 0;  // off: plain Newton diverges (|u - 1| grows every step)
  U = Eigen::VectorXd::Constant(1, 4.0);
  const auto without = flow::NewtonKrylovSolver(s, o).solve(U, &tt);
  EXPECT_FALSE(without.converged);
  EXPECT_GT(std::abs(U[0] - 1.0), 3.0);
}

TEST(TimeSteady, LineSearchActsOnlyFromItsCfl) {
  // The steady default: the line search, on in the terminal phase only (CFL >= 1e3).
  EXPECT_EQ(flow::SteadyOptions{}.line_search, 3);
  EXPECT_EQ(flow::SteadyOptions{}.line_search_cfl, 1e3);
  EXPECT_EQ(flow::SteadyOptions::unsteady_defaults().line_search_cfl, 0.0);
  AtanSystem s;
  flow::TimeTerm tt;
  tt.diag = Eigen::VectorXd::Constant(1, 1e-12);
  tt.rhs = Eigen::VectorXd::Zero(1);
  flow::SteadyOptions o = flow::SteadyOptions::unsteady_defaults();  // CFL 1e12 throughout
  o.orders = 8;
  o.line_search = 4;
  o.line_search_cfl = 1e12;  // the steps' CFL reaches it: the search acts, Newton converges
  Eigen::VectorXd U = Eigen::VectorXd::Constant(1, 4.0);
  EXPECT_TRUE(flow::NewtonKrylovSolver(s, o).solve(U, &tt).converged);
  EXPECT_NEAR(U[0], 1.0, 1e-7);
  o.line_search_cfl = 2e12;  // above every step's CFL: the search never acts
  U = Eigen::VectorXd::Constant(1, 4.0);
  EXPECT_FALSE(flow::NewtonKrylovSolver(s, o).solve(U, &tt).converged);
  EXPECT_GT(std::abs(U[0] - 1.0), 3.0);
}

TEST(TimeSteady, LineSearchCflIsParsedAndChecked) {
  auto parse = [](const std::string& text) {
    auto cfg = core::Config::parse(text, "case.toml");
    return flow::SteadyOptions::parse(cfg.root().sub("steady", "steady"));
  };
  EXPECT_EQ(parse("[steady]\nline_search_cfl = 50.0\n").line_search_cfl, 50.0);
  EXPECT_EQ(parse("[steady]\n").line_search_cfl, 1e3);
  const std::string msg = error_of([&] { parse("[steady]\nline_search_cfl = -1.0\n"); });
  EXPECT_NE(msg.find("steady.line_search_cfl"), std::string::npos) << msg;
}

namespace {

// One backward-Euler step of the CDR system (64 cells) from U towards its initial state
// with the unsteady defaults, restart 4 and 8 orders; returns every iterate's record.
std::vector<flow::SteadyIterate> cdr_step(Eigen::VectorXd U, double dt, flow::SteadyOptions o,
                                          Eigen::VectorXd* solution = nullptr) {
  CdrSystem s(64);
  flow::TimeTerm tt;
  tt.diag = Eigen::VectorXd::Constant(U.size(), (1.0 / 64) / dt);
  tt.rhs = -tt.diag.cwiseProduct(s.initial());
  o.gmres_restart = 4;
  o.gmres_max_iterations = 400;
  o.orders = 8;
  o.line_search = 0;
  flow::NewtonKrylovSolver solver(s, o);
  std::vector<flow::SteadyIterate> its;
  const flow::SteadyResult r =
      solver.solve(U, &tt, [&](const flow::SteadyIterate& it) { its.push_back(it); });
  EXPECT_TRUE(r.converged);
  if (solution) *solution = U;
  return its;
}

/// The CDR initial state with w perturbed by 0.5 sin(21 pi x) and u by `u_amplitude` sin(3 pi x).
Eigen::VectorXd cdr_perturbed(double u_amplitude) {
  Eigen::VectorXd U = CdrSystem(64).initial();
  for (int i = 0; i < 64; ++i) {
    U[2 * i] += u_amplitude * std::sin(3.0 * kPi * (i + 0.5) / 64);
    U[2 * i + 1] += 0.5 * std::sin(21.0 * kPi * (i + 0.5) / 64);
  }
  return U;
}

// The density check (SteadyOptions::gmres_density_check) on the CDR system, whose first
// equation plays the density: a backward-Euler step from a state whose w is perturbed, so the
// u rows start with a small share of the residual. GMRES with the forcing term eta on the whole
// (unknown-scaled) system then leaves the u rows above eta times their own size; with the check
// every linear solve brings them to eta (within its two extra passes).
std::vector<flow::SteadyIterate> density_check_run(bool check) {
  flow::SteadyOptions o = flow::SteadyOptions::unsteady_defaults();
  o.gmres_tolerance = 1e-2;
  o.gmres_tolerance_max = 0.0;  // fixed eta: every solve at its tightest
  o.gmres_density_check = check;
  return cdr_step(cdr_perturbed(0.0), 0.05, o);
}

// A backward-Euler step of the CDR system whose start is far from its solution (u perturbed
// too, dt = 0.5), so that the cubic reaction leaves the first Newton update a nonlinear
// remainder well above the density check's goal; `gate` switches the remainder gate
// (SteadyOptions::gmres_density_check_remainder).
std::vector<flow::SteadyIterate> density_gate_run(double amplitude, bool gate,
                                                  Eigen::VectorXd* solution) {
  flow::SteadyOptions o = flow::SteadyOptions::unsteady_defaults();
  o.gmres_density_check_remainder = gate;
  return cdr_step(cdr_perturbed(amplitude), 0.5, o, solution);
}

int total_gmres(const std::vector<flow::SteadyIterate>& its) {
  int n = 0;
  for (const auto& it : its) n += it.linear_iterations;
  return n;
}

}  // namespace

TEST(TimeSteady, DensityCheckGateSkipsWhatTheNonlinearRemainderPutsOutOfReach) {
  Eigen::VectorXd with_gate, without_gate;
  const auto on = density_gate_run(0.6, true, &with_gate);
  const auto off = density_gate_run(0.6, false, &without_gate);
  ASSERT_GT(on.size(), 2u);
  ASSERT_EQ(on.size(), off.size());  // the skipped passes did not change Newton's course
  int skipped = 0;
  for (std::size_t k = 1; k < on.size(); ++k) {
    std::printf(
        "iterate %zu: gate on: check %d, remainder %.3g, GMRES %d, drop %.3g; gate off: "
        "check %d, GMRES %d, drop %.3g\n",
        k, static_cast<int>(on[k].density_check), on[k].density_remainder_ratio,
        on[k].linear_iterations, on[k].relative_drop, static_cast<int>(off[k].density_check),
        off[k].linear_iterations, off[k].relative_drop);
    EXPECT_EQ(off[k].density_remainder_ratio, 0.0);  // no gate, no evaluation
    if (on[k].density_check == flow::DensityCheck::skipped_remainder) {
      ++skipped;
      // Skipped only where the remainder exceeds the goal (eta rms[Rho]), and where the
      // check without the gate did run its passes, in vain: the same drop to 1 %.
      EXPECT_GT(on[k].density_remainder_ratio, on[k].forcing);
      EXPECT_EQ(off[k].density_check, flow::DensityCheck::ran);
      EXPECT_GT(off[k].linear_iterations, on[k].linear_iterations);
      EXPECT_NEAR(on[k].relative_drop, off[k].relative_drop, 0.01 * off[k].relative_drop);
    }
  }
  // Measured: iterates 1-4 skipped (remainders 0.56, 0.14, 0.036, 1.3e-3 of rms[Rho] against
  // the goal 1e-4), 90 GMRES iterations against 101.
  EXPECT_GE(skipped, 3);
  EXPECT_EQ(on[1].density_check, flow::DensityCheck::skipped_remainder);
  EXPECT_LT(total_gmres(on), total_gmres(off));
  EXPECT_LT((with_gate - without_gate).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(TimeSteady, DensityCheckBringsTheDensityRowsToTheForcingTerm) {
  const auto off = density_check_run(false);
  const auto on = density_check_run(true);
  ASSERT_GT(off.size(), 1u);
  ASSERT_GT(on.size(), 1u);
  double worst_off = 0.0, worst_on = 0.0;
  for (std::size_t k = 1; k < off.size(); ++k)
    worst_off = std::max(worst_off, off[k].linear_density_ratio / off[k].forcing);
  for (std::size_t k = 1; k < on.size(); ++k)
    worst_on = std::max(worst_on, on[k].linear_density_ratio / on[k].forcing);
  std::printf("density rows / (eta rms): without the check %.3g, with %.3g; iterates %zu, %zu\n",
              worst_off, worst_on, off.size() - 1, on.size() - 1);
  EXPECT_GT(worst_off, 3.0);  // measured 8.9
  EXPECT_LE(on.size(), off.size());
  EXPECT_LE(worst_on, 1.0);
  EXPECT_EQ(on.front().forcing, 0.0);  // the initial record has no solve
  // The remainder gate (on by default in unsteady_defaults) let the check run: a small step.
  for (std::size_t k = 1; k < on.size(); ++k)
    EXPECT_NE(on[k].density_check, flow::DensityCheck::skipped_remainder) << k;
}

namespace {

/// R(u) = u - p per cell, with p a parameter of the system that a SystemUpdate sets from the
/// state (p = 0.5 u + 1, like a far field that takes the lift of the current iterate): the
/// coupled fixed point is u = 2.
class ParameterSystem : public ScalarSystem {
 public:
  double p = 0.0;

 private:
  double r(double u) const override { return u - p; }
  double dr(double) const override { return 1.0; }
};

}  // namespace

TEST(TimeSteady, SystemUpdateReevaluatesTheResidualOfTheAcceptedState) {
  ParameterSystem s;
  flow::SteadyOptions o;
  o.orders = 10;
  o.residual_floor = 0.0;
  int updates = 0;
  const flow::SystemUpdate update = [&](const Eigen::VectorXd& U) {
    s.p = 0.5 * U[0] + 1.0;
    ++updates;
    return true;
  };
  Eigen::VectorXd U = Eigen::VectorXd::Constant(1, 1.0);
  const flow::SteadyResult r = flow::solve_steady(s, U, o, {}, update);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(U[0], 2.0, 1e-8);
  EXPECT_EQ(updates, r.iterations);
  // The reported residual is that of the final state in the final system, not a stale one.
  Eigen::VectorXd R;
  s.residual(U, R);
  EXPECT_NEAR(r.rms[0], std::abs(R[0]), 1e-15);
  // Without the update the solver converges to the fixed parameter's solution.
  s.p = 0.0;
  U = Eigen::VectorXd::Constant(1, 3.0);
  EXPECT_TRUE(flow::solve_steady(s, U, o).converged);
  EXPECT_NEAR(U[0], 0.0, 1e-8);
}
