// TimeOptions::first_step_halvings: the run's first step from a single time level is taken as
// 2^N equal sub-steps from the outset. The result must be exactly that of N levels of halving
// done by hand (BDF1 on the first quarter, BDF2 with equal steps after it), land on the time
// grid, and leave every later step (two time levels) alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "mesh/structured.hpp"
#include "solver/time/bdf.hpp"
#include "tests/unit/flow/failing_preconditioner.hpp"
#include "tests/unit/flow/flow_case.hpp"

namespace {

struct Setup {
  mesh::Mesh2D mesh;
  std::unique_ptr<flow::FiniteVolume> fv;
};

std::unique_ptr<Setup> make() {
  auto s = std::make_unique<Setup>();
  s->mesh = mesh::box(1.0, 8, mesh::CellPattern::mixed, 0.2);
  s->fv = flow::ftest::make_laminar_box_case(s->mesh);
  return s;
}

Eigen::VectorXd initial(const Setup& s) {
  return flow::ftest::bumped_freestream(*s.fv, s.mesh, 0.1);
}

flow::TimeOptions options(int first_step_halvings) {
  flow::TimeOptions o;
  o.scheme = "bdf2";
  o.dt = 0.08;
  o.first_step_halvings = first_step_halvings;
  return o;
}

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

TEST(BdfStart, FirstStepHalvingsSplitsOnlyTheFirstStepIntoEqualSubSteps) {
  const double dt = 0.08;
  auto a = make();
  flow::BdfIntegrator split(*a->fv, a->mesh, options(2), {});
  split.initialize(0.0, initial(*a));
  const flow::BdfStepReport first = split.step(dt, {});
  EXPECT_EQ(first.substeps, 4);
  EXPECT_EQ(split.step_index(), 1);
  EXPECT_EQ(split.time(), dt);  // on the time grid
  EXPECT_EQ(split.levels().dt_previous, 0.25 * dt);
  const flow::BdfStepReport second = split.step(dt, {});
  EXPECT_EQ(second.substeps, 1);  // two time levels now: the option no longer applies

  // By hand: four quarter steps (the first BDF1, then BDF2 with equal steps), then dt.
  auto b = make();
  flow::BdfIntegrator manual(*b->fv, b->mesh, options(0), {});
  manual.initialize(0.0, initial(*b));
  for (int k = 0; k < 4; ++k) EXPECT_EQ(manual.step(0.25 * dt, {}).substeps, 1);
  EXPECT_EQ(manual.time(), dt);
  manual.step(dt, {});
  EXPECT_TRUE(same_bits(split.state(), manual.state()));
  EXPECT_EQ(split.levels().dt_previous, manual.levels().dt_previous);
}

TEST(BdfStart, WithoutTheOptionTheFirstStepIsTriedWhole) {
  auto a = make();
  flow::BdfIntegrator whole(*a->fv, a->mesh, options(0), {});
  whole.initialize(0.0, initial(*a));
  EXPECT_EQ(whole.step(0.08, {}).substeps, 1);
  EXPECT_EQ(whole.time(), 0.08);
}

// A step whose factorization runs out of memory is not halved (a shorter step has the same
// matrix pattern and fill): one attempt, an error that says so, the state kept. A plain
// factorization failure is halved max_halvings times first.
TEST(BdfStart, OutOfMemoryIsNotHalved) {
  for (const bool resource : {true, false}) {
    auto a = make();
    const Eigen::VectorXd U0 = initial(*a);
    flow::TimeOptions o = options(0);
    o.max_halvings = 2;
    o.newton.max_retries = 0;
    auto prec = std::make_unique<flow::ftest::FailingPreconditioner>(resource, -1);
    flow::ftest::FailingPreconditioner& p = *prec;
    flow::BdfIntegrator integ(*a->fv, a->mesh, o, {}, std::move(prec));
    integ.initialize(0.0, U0);
    std::string msg;
    try {
      integ.step(o.dt, {});
    } catch (const flow::BdfStepError& e) {
      msg = e.what();
    }
    if (resource) {
      EXPECT_EQ(p.calls(), 1);
      EXPECT_NE(msg.find("failed for lack of resources, which no halving changes"),
                std::string::npos)
          << msg;
    } else {
      EXPECT_EQ(p.calls(), 3);  // dt, then dt/2 and dt/4 (the first half fails, ending the step)
      EXPECT_NE(msg.find("failed after 2 halvings"), std::string::npos) << msg;
    }
    EXPECT_TRUE(same_bits(integ.levels().U, U0));
  }
}
