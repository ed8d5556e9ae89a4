// Newton's initial guess in a BDF2 step (TimeOptions::predictor, NewtonKrylovSolver::solve_from):
// the linear extrapolation from U^(n-1), U^n starts Newton closer to U^(n+1), so a step needs
// fewer iterates to reach the same absolute target (the stop rule is measured from U^n's
// residual, not the guess's); a guess that is not admissible is refused and the solve is the
// plain one bit for bit; a guess outside Newton's basin is abandoned after one iterate; a
// restarted run with the predictor repeats the uninterrupted one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "ale/motion.hpp"
#include "mesh/structured.hpp"
#include "solver/time/bdf.hpp"
#include "tests/unit/flow/flow_case.hpp"

namespace {

constexpr double kDt = 0.01;

using flow::ftest::same_bits;

// An implicit relaxation towards the freestream, (U - U_inf) / 0.05 added to the residual: a
// time term without a BDF history, for calling solve_from directly.
flow::TimeTerm relaxing_term(const flow::ftest::MovingBox& s) {
  flow::TimeTerm term;
  const int n = s.fv->n_unknowns();
  term.diag = Eigen::VectorXd::Constant(n, 20.0);
  term.rhs = -20.0 * s.fv->freestream_field();
  term.scale = 20.0;
  return term;
}

flow::TimeOptions options(const std::string& predictor) {
  flow::TimeOptions o;
  o.scheme = "bdf2";
  o.dt = kDt;
  o.newton = flow::SteadyOptions::unsteady_defaults();
  o.predictor = predictor;
  return o;
}

struct Trace {
  int newton = 0, used = 0;
  std::vector<Eigen::VectorXd> states;
  std::vector<double> ratio;  // predictor residual / U^n's, per step
};

Trace run(const std::string& predictor, int steps) {
  auto s = flow::ftest::make_moving_box();
  flow::BdfIntegrator integ(*s->fv, s->mesh, options(predictor), {});
  integ.initialize(0.0, flow::ftest::bumped_freestream(*s->fv, s->mesh, 0.05));
  Trace r;
  for (int n = 0; n < steps; ++n) {
    const flow::BdfStepReport rep = integ.step(kDt, flow::ftest::wave_motion(*s));
    r.newton += rep.newton_iterations;
    r.used += rep.predictor_used;
    r.states.push_back(integ.state());
    r.ratio.push_back(rep.predictor_ratio);
  }
  return r;
}

/// One unknown, R(u) = u^3 - 2u + 2: from u = 1 plain Newton cycles (1 -> 0 -> 1), the line
/// search then ends at |R|'s local minimum near u = sqrt(2/3) where R' = 0; the root is
/// -1.7693, whose basin holds u = -1.5. So u = 1 has the smaller residual (1 against 1.625)
/// but lies outside the basin.
class CycleSystem : public flow::DiscreteSystem {
 public:
  int n_cells() const override { return 1; }
  int n_var() const override { return 1; }
  void residual(const Eigen::VectorXd& U, Eigen::VectorXd& R) override {
    R.resize(1);
    R[0] = U[0] * U[0] * U[0] - 2.0 * U[0] + 2.0;
  }
  linalg::BlockSparseMatrix pattern() const override {
    return linalg::BlockSparseMatrix::from_edges(1, 1, {});
  }
  void jacobian(const Eigen::VectorXd& U, linalg::BlockSparseMatrix& J) override {
    J.zero();
    const double d = 3.0 * U[0] * U[0] - 2.0;
    J.add_block(0, 0, &d);
  }
  const std::vector<double>& cell_area() const override { return m_area; }
  void spectral_radius(const Eigen::VectorXd&, std::vector<double>& l) override {
    l.assign(1, 1.0);
  }
  bool admissible(const Eigen::VectorXd& U, int*) const override { return std::isfinite(U[0]); }

 private:
  std::vector<double> m_area{1.0};
};

flow::SteadyOptions cycle_options() {
  flow::SteadyOptions o = flow::SteadyOptions::unsteady_defaults();
  o.orders = 10.0;
  o.max_iterations = 20;
  return o;
}

}  // namespace

TEST(BdfPredictor, GuessOutsideTheBasinIsAbandonedAfterOneIterate) {
  CycleSystem sys;
  // From the guess alone Newton does not converge (it stagnates or fails).
  {
    flow::NewtonKrylovSolver s(sys, cycle_options());
    Eigen::VectorXd U = Eigen::VectorXd::Constant(1, 1.0);
    bool converged = false;
    try {
      converged = s.solve(U).converged;
    } catch (const flow::SteadySolverError&) {
    }
    EXPECT_FALSE(converged);
  }
  // With u = -1.5 as the state and u = 1 as the guess: the guess is taken (smaller residual),
  // its first iterate needs the line search, Newton goes back to -1.5 and converges there.
  flow::NewtonKrylovSolver s(sys, cycle_options());
  Eigen::VectorXd U = Eigen::VectorXd::Constant(1, -1.5);
  std::vector<flow::SteadyIterate> its;
  const flow::SteadyResult r =
      s.solve_from(U, Eigen::VectorXd::Constant(1, 1.0), nullptr,
                   [&](const flow::SteadyIterate& it) { its.push_back(it); });
  EXPECT_TRUE(r.predictor_used);
  EXPECT_NEAR(r.predictor_ratio, 1.0 / 1.625, 1e-12);
  EXPECT_TRUE(r.predictor_abandoned);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(U[0], -1.769292354238631, 1e-9);
  ASSERT_GE(its.size(), 3u);
  EXPECT_NEAR(its[0].predictor_ratio, 1.0 / 1.625, 1e-12);
  EXPECT_TRUE(its[1].predictor_abandoned);
  EXPECT_LT(its[1].relaxation, 1.0);
  EXPECT_NEAR(its[1].rms[0], 1.625, 1e-12);  // back at the state's residual
  for (std::size_t k = 2; k < its.size(); ++k) EXPECT_FALSE(its[k].predictor_abandoned);
}

TEST(BdfPredictor, BetterGuessFewerIteratesSameTarget) {
  // The bump sends acoustic waves through the box for the first steps; after them the
  // solution varies smoothly in time and the extrapolation's error, O(dt^2), is well below
  // U^n's, O(dt).
  const int steps = 16, settled = 9;
  const Trace plain = run("none", steps);
  const Trace lin = run("linear", steps);
  EXPECT_EQ(plain.used, 0);
  for (int n = settled; n < steps; ++n) {
    // Measured: 0.17 to 0.35 of U^n's density residual.
    EXPECT_GT(lin.ratio[n], 0.0) << "step " << n + 1;
    EXPECT_LT(lin.ratio[n], 0.5) << "step " << n + 1;
  }
  EXPECT_GE(lin.used, steps - settled);
  // Measured: 15 iterates against 16 (on the bleed airfoil, where the flow varies slowly on the
  // scale of dt, 1.12 against 2.95 per step: docs/time-and-ale.md).
  EXPECT_LE(lin.newton, plain.newton);
  // Both meet the same absolute target (5 orders below U^n's residual), so they agree to the
  // Newton tolerance: 1e-6 relative is still 5x below a 4-order stop.
  for (int n = 0; n < steps; ++n) {
    const double scale = plain.states[n].lpNorm<Eigen::Infinity>();
    EXPECT_LT((lin.states[n] - plain.states[n]).lpNorm<Eigen::Infinity>(), 1e-6 * scale)
        << "step " << n + 1;
  }
  // The first step (BDF1, no U^(n-1)) is the plain one bit for bit.
  EXPECT_TRUE(same_bits(lin.states[0], plain.states[0]));
}

TEST(BdfPredictor, AnInadmissibleGuessIsRefusedAndChangesNothing) {
  auto a = flow::ftest::make_moving_box();
  auto b = flow::ftest::make_moving_box();
  const Eigen::VectorXd U0 = flow::ftest::bumped_freestream(*a->fv, a->mesh, 0.05);
  flow::NewtonKrylovSolver sa(*a->fv, flow::SteadyOptions::unsteady_defaults());
  flow::NewtonKrylovSolver sb(*b->fv, flow::SteadyOptions::unsteady_defaults());
  const flow::TimeTerm term = relaxing_term(*a);
  Eigen::VectorXd Ua = U0, Ub = U0;
  const flow::SteadyResult ra = sa.solve(Ua, &term);
  Eigen::VectorXd bad = U0;
  bad[0] = -1.0;  // negative density in cell 0
  const flow::SteadyResult rb = sb.solve_from(Ub, bad, &term);
  EXPECT_FALSE(rb.predictor_used);
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_TRUE(same_bits(Ua, Ub));
  // A start of the wrong size is an error, not a silent fallback.
  Eigen::VectorXd Uc = U0;
  EXPECT_THROW(sb.solve_from(Uc, Eigen::VectorXd::Zero(3), &term), std::invalid_argument);
}

TEST(BdfPredictor, GuessCloserThanTheStartIsUsedAndTheTargetStaysTheStarts) {
  // solve_from with the solution itself as the guess: taken, and it already meets the rule
  // measured from U's residual, so no iterate is needed.
  auto a = flow::ftest::make_moving_box();
  flow::NewtonKrylovSolver s(*a->fv, flow::SteadyOptions::unsteady_defaults());
  const flow::TimeTerm term = relaxing_term(*a);
  const Eigen::VectorXd U0 = flow::ftest::bumped_freestream(*a->fv, a->mesh, 0.05);
  Eigen::VectorXd U = U0;
  flow::SteadyOptions tight = flow::SteadyOptions::unsteady_defaults();
  tight.orders = 8.0;
  flow::NewtonKrylovSolver st(*a->fv, tight);
  const flow::SteadyResult ref = st.solve(U, &term);
  ASSERT_TRUE(ref.converged);
  Eigen::VectorXd V = U0;
  const flow::SteadyResult r = s.solve_from(V, U, &term);
  EXPECT_TRUE(r.predictor_used);
  EXPECT_LT(r.predictor_ratio, 1e-5);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(same_bits(V, U));
}

TEST(BdfPredictor, RestartWithThePredictorIsBitwiseIdentical) {
  const int n_first = 10, n_more = 3;
  auto a = flow::ftest::make_moving_box();
  flow::BdfIntegrator full(*a->fv, a->mesh, options("linear"), {});
  full.initialize(0.0, flow::ftest::bumped_freestream(*a->fv, a->mesh, 0.05));
  for (int n = 0; n < n_first; ++n) full.step(kDt, flow::ftest::wave_motion(*a));
  const flow::BdfLevels levels = full.levels();
  const flow::RefactorHistory hist = full.refactor_history();
  const std::vector<double> matrix = full.factorized_matrix();
  std::vector<Eigen::VectorXd> expected;
  for (int n = 0; n < n_more; ++n) {
    const flow::BdfStepReport r = full.step(kDt, flow::ftest::wave_motion(*a));
    EXPECT_EQ(r.predictor_used, 1);
    expected.push_back(full.state());
  }
  auto b = flow::ftest::make_moving_box();
  flow::BdfIntegrator cont(*b->fv, b->mesh, options("linear"), {});
  cont.initialize(0.0, b->fv->freestream_field());
  cont.restore(levels);
  cont.restore_factorization(hist, matrix);
  for (int n = 0; n < n_more; ++n) {
    cont.step(kDt, flow::ftest::wave_motion(*b));
    EXPECT_TRUE(same_bits(cont.state(), expected[n])) << "step " << n_first + n + 1;
  }
}
