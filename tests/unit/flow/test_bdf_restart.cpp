// Restart with the kept preconditioner factorization (NewtonKrylovSolver::factorized_matrix,
// restore_factorization; BdfIntegrator forwards them): a run continued on a fresh integrator
// from its levels, its refactorization history and the factorized matrix repeats the
// uninterrupted run bit for bit, also when the restart step reuses a factorization made steps
// earlier. Without the factorization the continuation refactors at the restart state and
// differs (to the Newton tolerance).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "ale/motion.hpp"
#include "mesh/structured.hpp"
#include "solver/time/bdf.hpp"
#include "tests/unit/flow/flow_case.hpp"

namespace {

using flow::ftest::same_bits;

Eigen::VectorXd initial(const flow::ftest::MovingBox& s) {
  return flow::ftest::bumped_freestream(*s.fv, s.mesh, 0.05);
}

flow::TimeOptions options(const std::string& linear_solver = "umfpack") {
  flow::TimeOptions o;
  o.scheme = "bdf2";
  o.dt = 0.05;
  o.newton = flow::SteadyOptions::unsteady_defaults();  // factorization kept across steps
  o.newton.linear_solver = linear_solver;
  return o;
}

}  // namespace

class BdfRestartWith : public ::testing::TestWithParam<std::string> {};

TEST_P(BdfRestartWith, KeptFactorizationMakesTheContinuationBitwiseIdentical) {
  const int n_first = 3, n_more = 4;
  auto a = flow::ftest::make_moving_box();
  flow::BdfIntegrator full(*a->fv, a->mesh, options(GetParam()), {});
  full.initialize(0.0, initial(*a));
  for (int n = 0; n < n_first; ++n) full.step(0.05, flow::ftest::wave_motion(*a));
  // What a checkpoint carries.
  const flow::BdfLevels levels = full.levels();
  const flow::RefactorHistory hist = full.refactor_history();
  const std::vector<double> matrix = full.factorized_matrix();
  ASSERT_TRUE(hist.have_factorization);
  ASSERT_EQ(matrix.size(), full.factorized_matrix_values());
  std::vector<Eigen::VectorXd> expected;
  int refactored_after = 0;
  for (int n = 0; n < n_more; ++n) {
    const flow::BdfStepReport r = full.step(0.05, flow::ftest::wave_motion(*a));
    if (n == 0) refactored_after = r.factorizations;
    expected.push_back(full.state());
  }
  // Otherwise the test would not exercise a kept factorization.
  ASSERT_EQ(refactored_after, 0) << "the step after the restart point refactored";

  // Restarted with the factorization: identical to the last bit.
  auto b = flow::ftest::make_moving_box();
  flow::BdfIntegrator cont(*b->fv, b->mesh, options(GetParam()), {});
  cont.initialize(0.0, b->fv->freestream_field());
  cont.restore(levels);
  cont.restore_factorization(hist, matrix);
  for (int n = 0; n < n_more; ++n) {
    cont.step(0.05, flow::ftest::wave_motion(*b));
    EXPECT_TRUE(same_bits(cont.state(), expected[n])) << "step " << n_first + n + 1;
  }

  // Restarted without it: the first step refactors at the restart state and the result differs
  // within the Newton tolerance (each step stops after a 3-order drop of its residual: measured
  // 1.4e-5 against |U| up to 45, i.e. 3e-7 relative), which is what the kept factorization
  // avoids.
  auto c = flow::ftest::make_moving_box();
  flow::BdfIntegrator cold(*c->fv, c->mesh, options(GetParam()), {});
  cold.initialize(0.0, c->fv->freestream_field());
  cold.restore(levels);
  const flow::BdfStepReport r = cold.step(0.05, flow::ftest::wave_motion(*c));
  EXPECT_EQ(r.factorizations, 1);
  EXPECT_FALSE(same_bits(cold.state(), expected[0]));
  EXPECT_LT((cold.state() - expected[0]).lpNorm<Eigen::Infinity>(),
            1e-5 * expected[0].lpNorm<Eigen::Infinity>());
}

// The exact LU and the two-subdomain Schwarz preconditioner (whose factorization is the
// subdomain LUs of the same kept matrix).
INSTANTIATE_TEST_SUITE_P(Flow, BdfRestartWith, ::testing::Values("umfpack", "schwarz"));

TEST(BdfRestart, RestoreFactorizationRejectsInconsistentInput) {
  auto a = flow::ftest::make_moving_box();
  flow::BdfIntegrator integ(*a->fv, a->mesh, options(), {});
  integ.initialize(0.0, initial(*a));
  const std::size_t n = integ.factorized_matrix_values();
  flow::RefactorHistory h;
  h.have_factorization = true;
  h.cfl_at_factorization = 1e12;
  EXPECT_THROW(integ.restore_factorization(h, std::vector<double>(n - 1, 1.0)),
               std::invalid_argument);
  std::vector<double> m(n, 1.0);
  m[7] = std::nan("");
  EXPECT_THROW(integ.restore_factorization(h, m), std::invalid_argument);
  h.have_factorization = false;
  EXPECT_THROW(integ.restore_factorization(h, std::vector<double>(n, 1.0)), std::invalid_argument);
  // A rejected restore leaves no factorization behind.
  EXPECT_FALSE(integ.refactor_history().have_factorization);
  EXPECT_TRUE(integ.factorized_matrix().empty());
}

TEST(RefactorHistoryCodec, RoundTripsAndNamesBadEntries) {
  flow::RefactorHistory h;
  h.have_factorization = true;
  h.last_step_failed = false;
  h.cfl_at_factorization = 1e12;
  h.steps_since_factorization = 17;
  h.last_gmres_iterations = 9;
  h.last_gmres_converged = true;
  h.time_scale_at_factorization = 50.0;
  std::vector<double> reals;
  std::vector<std::int64_t> ints;
  flow::encode_refactor_history(h, reals, ints);
  const flow::RefactorHistory g = flow::decode_refactor_history(reals, ints);
  EXPECT_EQ(g.have_factorization, h.have_factorization);
  EXPECT_EQ(g.last_step_failed, h.last_step_failed);
  EXPECT_EQ(g.cfl_at_factorization, h.cfl_at_factorization);
  EXPECT_EQ(g.steps_since_factorization, h.steps_since_factorization);
  EXPECT_EQ(g.last_gmres_iterations, h.last_gmres_iterations);
  EXPECT_EQ(g.last_gmres_converged, h.last_gmres_converged);
  EXPECT_EQ(g.time_scale_at_factorization, h.time_scale_at_factorization);

  const auto message = [](std::vector<double> r, std::vector<std::int64_t> i) {
    try {
      flow::decode_refactor_history(r, i);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message({1.0}, ints).find("expected 2"), std::string::npos);
  auto bad = ints;
  bad[0] = 2;
  EXPECT_NE(message(reals, bad).find("have_factorization = 2 (allowed: 0 or 1)"),
            std::string::npos);
  bad = ints;
  bad[2] = -1;
  EXPECT_NE(message(reals, bad).find("steps_since_factorization = -1"), std::string::npos);
  EXPECT_NE(message({0.0, 50.0}, ints).find("cfl_at_factorization"), std::string::npos);
  EXPECT_NE(message({1e12, std::nan("")}, ints).find("time_scale_at_factorization"),
            std::string::npos);
  // The offending value is printed in full (a small negative one is not rounded to -0.000000).
  EXPECT_NE(message({1e12, -1e-9}, ints).find("time_scale_at_factorization = -1e-09 (must be"),
            std::string::npos);
}
