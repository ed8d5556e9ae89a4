// The closed loop of the runner: setpoint commands, the sampling schedule, the actuator ramp and
// the checkpointed state (solver/app/closed_loop.hpp).
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>

#include "solver/app/closed_loop.hpp"

namespace {

using app::ClosedLoop;
using app::SetpointConfig;

SetpointConfig parse_setpoint(const std::string& body) {
  core::Config c = core::Config::parse("[setpoint]\n" + body, "t.toml");
  return SetpointConfig::parse(c.root().sub("setpoint", "test"));
}

std::string error_of(const std::string& body) {
  try {
    (void)parse_setpoint(body);
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

control::ControllerConfig pi_config(double start_time) {
  toml::table t = toml::parse(
      "type = \"pi\"\nsample_period = 0.06\nu_min = 0.0\nu_max = 0.5\nkp = -2.0\nki = -0.5\n");
  t.insert_or_assign("start_time", start_time);
  toml::table resolved;
  return control::parse_controller_config(&t, resolved, nullptr);
}

TEST(Setpoint, ConstantStepsAndTable) {
  const SetpointConfig c =
      parse_setpoint("kind = \"constant\"\nreference = \"absolute\"\nvalue = 17.2\n");
  EXPECT_EQ(c.at(0.0, 99.0), 17.2);
  EXPECT_EQ(c.at(50.0, 99.0), 17.2);
  const SetpointConfig s = parse_setpoint(
      "kind = \"steps\"\nreference = \"absolute\"\ntimes = [1.0, 2.0]\nvalues = [5.0, 6.0]\n");
  EXPECT_EQ(s.at(0.5, 0.0), 5.0);  // before the first time: the first value
  EXPECT_EQ(s.at(1.0, 0.0), 5.0);
  EXPECT_EQ(s.at(1.999, 0.0), 5.0);
  EXPECT_EQ(s.at(2.0, 0.0), 6.0);
  EXPECT_EQ(s.at(9.0, 0.0), 6.0);
  const SetpointConfig t = parse_setpoint(
      "kind = \"table\"\nreference = \"initial\"\ntimes = [1.0, 3.0]\nvalues = [0.0, -0.02]\n");
  EXPECT_DOUBLE_EQ(t.at(0.0, 17.0), 17.0);
  EXPECT_DOUBLE_EQ(t.at(2.0, 17.0), 16.99);
  EXPECT_DOUBLE_EQ(t.at(5.0, 17.0), 16.98);
}

TEST(Setpoint, BadInputNamesTheKey) {
  EXPECT_NE(error_of("reference = \"absolute\"\nvalue = 1.0\n").find("setpoint.kind"),
            std::string::npos);
  EXPECT_NE(error_of("kind = \"constant\"\nvalue = 1.0\n").find("setpoint.reference"),
            std::string::npos);
  EXPECT_NE(error_of("kind = \"steps\"\nreference = \"absolute\"\ntimes = [1.0, 2.0]\nvalues = "
                     "[1.0]\n")
                .find("setpoint.values"),
            std::string::npos);
  const std::string order = error_of(
      "kind = \"table\"\nreference = \"absolute\"\ntimes = [1.0, 1.0]\nvalues = [1.0, 2.0]\n");
  EXPECT_NE(order.find("setpoint.times"), std::string::npos) << order;
  EXPECT_NE(order.find("strictly increasing"), std::string::npos) << order;
  EXPECT_NE(error_of("kind = \"constant\"\nreference = \"absolute\"\nvalue = 1.0\ntimes = [1.0]\n")
                .find("setpoint.times"),
            std::string::npos);
  EXPECT_NE(error_of("kind = \"constant\"\nreference = \"absolute\"\nvalue = 1.0\nvalu = 2\n")
                .find("setpoint.valu"),
            std::string::npos);
}

TEST(RunnerLoop, SamplePeriodAndStartMustSitOnTheGrid) {
  const SetpointConfig sp =
      parse_setpoint("kind = \"constant\"\nreference = \"absolute\"\nvalue = 17.2\n");
  EXPECT_THROW(ClosedLoop(pi_config(0.6), sp, 0.025, {}), core::ConfigError);  // 0.06 / 0.025
  EXPECT_THROW(ClosedLoop(pi_config(0.09), sp, 0.03, {}), core::ConfigError);  // 1.5 samples
  EXPECT_NO_THROW(ClosedLoop(pi_config(0.6), sp, 0.03, {}));
}

// Samples every 2 steps from t = 0; u = u_init up to start_time; the first command comes from
// the sample at start_time and is reached one sample later along a linear ramp.
TEST(RunnerLoop, SamplesRampsAndStartsAtStartTime) {
  const SetpointConfig sp =
      parse_setpoint("kind = \"constant\"\nreference = \"initial\"\nvalue = -0.01\n");
  ClosedLoop loop(pi_config(0.12), sp, 0.03, {});
  const double dt = 0.03;
  std::vector<long> sampled;
  std::vector<double> u_at_sample_times;
  for (long n = 0; n <= 12; ++n) {
    const double t = n * dt;
    if (loop.sample_due(n)) {
      sampled.push_back(n);
      u_at_sample_times.push_back(loop.input_at(t));
      // Before the base is measured the setpoint is undefined.
      if (t < 0.12 - 1e-12) {
        EXPECT_TRUE(std::isnan(loop.setpoint_at(t)));
      }
      const double next = loop.sample(t, 17.2);  // the sensor sits 0.01 above the setpoint
      if (t < 0.12 - 1e-12) {
        EXPECT_EQ(next, 0.0) << "t = " << t;
      }
      if (std::abs(t - 0.12) < 1e-12) {
        EXPECT_DOUBLE_EQ(loop.setpoint_at(t), 17.19);
        // PI velocity form: kp (e_k - e_{k-1}) + ki e_k with e = -0.01, kp = -2, ki = -0.5, from
        // zero error before.
        EXPECT_NEAR(next, 0.025, 1e-12);
        EXPECT_DOUBLE_EQ(loop.input_at(t), 0.0);
        EXPECT_NEAR(loop.input_at(t + 0.03), 0.0125, 1e-12);  // half way along the ramp
        EXPECT_NEAR(loop.input_at(t + 0.06), 0.025, 1e-12);
      }
    }
    EXPECT_FALSE(loop.sample_due(n)) << "sample taken twice at step " << n;
    if (t <= 0.12 + 1e-12) {
      EXPECT_EQ(loop.input_at(t), 0.0) << "t = " << t;
    }
  }
  EXPECT_EQ(sampled, (std::vector<long>{0, 2, 4, 6, 8, 10, 12}));
  EXPECT_EQ(loop.samples(), 7);
}

TEST(RunnerLoop, CheckpointRoundTripContinuesIdentically) {
  const SetpointConfig sp = parse_setpoint(
      "kind = \"steps\"\nreference = \"absolute\"\ntimes = [0.0, 0.3]\nvalues = "
      "[17.1, 17.15]\n");
  ClosedLoop a(pi_config(0.06), sp, 0.03, {});
  auto y_of = [](long k) { return 17.2 - 0.003 * static_cast<double>(k); };
  for (long k = 0; k < 4; ++k) a.sample(0.06 * k, y_of(k));
  io::Checkpoint ck;
  a.save(ck);
  EXPECT_TRUE(ck.has_controller);
  EXPECT_EQ(ck.sample_index, 4);
  ClosedLoop b(pi_config(0.06), sp, 0.03, {});
  b.restore(ck, "ck.h5");
  EXPECT_EQ(b.samples(), 4);
  EXPECT_EQ(b.input_at(0.2), a.input_at(0.2));
  for (long k = 4; k < 12; ++k) EXPECT_EQ(a.sample(0.06 * k, y_of(k)), b.sample(0.06 * k, y_of(k)));
  // Another controller configuration is refused, naming the file.
  ClosedLoop c(pi_config(0.12), sp, 0.03, {});
  try {
    c.restore(ck, "ck.h5");
    FAIL() << "restored a state saved with another [control]";
  } catch (const io::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("ck.h5"), std::string::npos) << e.what();
  }
  // A loop state outside the input limits is refused.
  io::Checkpoint bad = ck;
  bad.u_next = 0.7;
  ClosedLoop d(pi_config(0.06), sp, 0.03, {});
  EXPECT_THROW(d.restore(bad, "ck.h5"), io::CheckpointError);
}

TEST(RunnerLoop, WithoutSetpointTheCommandIsTheMeasurement) {
  // An open-loop schedule: no [setpoint]; the record shows NaN, the controller sees zero error.
  toml::table t = toml::parse(
      "type = \"schedule\"\nsample_period = 0.06\nu_min = 0.0\nu_max = 0.5\nschedule = "
      "[[0.12, 0.25]]\n");
  toml::table resolved;
  ClosedLoop loop(control::parse_controller_config(&t, resolved, nullptr), std::nullopt, 0.03, {});
  EXPECT_TRUE(std::isnan(loop.setpoint_at(0.0)));
  EXPECT_EQ(loop.sample(0.0, 17.0), 0.0);
  EXPECT_EQ(loop.sample(0.06, 17.0), 0.25);  // u reaches 0.25 at t = 0.12
  EXPECT_TRUE(std::isnan(loop.setpoint_at(0.1)));
  EXPECT_NEAR(loop.input_at(0.09), 0.125, 1e-12);
}

}  // namespace
