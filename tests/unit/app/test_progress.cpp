#include <gtest/gtest.h>

#include "solver/app/progress.hpp"

namespace {

TEST(EtaEstimator, NoEstimateBeforeTheFirstStep) {
  app::EtaEstimator e(50);
  EXPECT_EQ(e.eta(100), 0.0);
  e.add(0, 0.0);
  EXPECT_EQ(e.eta(100), 0.0);
  EXPECT_EQ(e.seconds_per_step(), 0.0);
}

TEST(EtaEstimator, FirstStepAloneGivesItsOwnRate) {
  app::EtaEstimator e(50);
  e.add(0, 0.0);
  e.add(1, 20.0);
  EXPECT_DOUBLE_EQ(e.eta(10), 200.0);
}

// An impulsive start: a 20 s first step, then 0.25 s steps. The whole-run mean would still say
// (20 + 99 * 0.25) / 100 = 0.4475 s per step after 100 steps; the windowed rate forgets it.
TEST(EtaEstimator, ForgetsAnExpensiveStartAfterTheWindow) {
  app::EtaEstimator e(50);
  e.add(0, 0.0);
  double wall = 20.0;
  e.add(1, wall);
  for (long n = 2; n <= 100; ++n) {
    wall += 0.25;
    e.add(n, wall);
  }
  EXPECT_NEAR(e.seconds_per_step(), 0.25, 1e-12);
  EXPECT_NEAR(e.eta(1233), 1233 * 0.25, 1e-9);
  EXPECT_EQ(e.eta(0), 0.0);
  EXPECT_EQ(e.eta(-5), 0.0);
}

// Within the window the estimate is the mean since the origin (a restart's first step).
TEST(EtaEstimator, MeanWithinTheWindowCountsFromARestartOrigin) {
  app::EtaEstimator e(50);
  e.add(1000, 0.0);
  e.add(1001, 3.0);
  e.add(1002, 4.0);
  EXPECT_DOUBLE_EQ(e.seconds_per_step(), 2.0);
}

TEST(EtaEstimator, WindowBelowOneIsOne) {
  app::EtaEstimator e(0);
  e.add(0, 0.0);
  e.add(1, 10.0);
  e.add(2, 11.0);
  EXPECT_DOUBLE_EQ(e.seconds_per_step(), 1.0);
}

}  // namespace
