// Open-loop schedule controller (type = "schedule"): parse errors, the inputs returned at and
// around the step times, save/restore, and the loop with a plant (library and executable).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "control/plant.hpp"

using namespace control;

namespace {

const std::string kPlant =
    "[plant]\ntype = \"tf\"\nnum = [0.0, 1.0, -0.4]\nden = [1.0, 0.5, -0.1]\n[loop]\nsteps = "
    "200\nsetpoint = [[0, 0.0]]\n";

CaseConfig parse(const std::string& control) {
  return parse_case(toml::parse(control + kPlant, std::string_view("case.toml")), nullptr);
}

ConfigError err(const std::string& control) {
  try {
    parse(control);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for\n" << control;
  return ConfigError("", {}, "");
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// The inputs u_1 .. u_n returned by updates k = 0 .. n-1.
std::vector<double> inputs(Controller& c, int n) {
  std::vector<double> u;
  const Eigen::MatrixXd cmd = Eigen::MatrixXd::Zero(1, 1);
  for (int k = 0; k < n; ++k) u.push_back(c.update(Eigen::VectorXd::Constant(1, 0.1 * k), cmd)(0));
  return u;
}

}  // namespace

TEST(Schedule, ParseErrorsNameTheRowAndTheAllowedValues) {
  ConfigError e = err("[control]\ntype = \"schedule\"\n");
  EXPECT_EQ(e.key_path(), "control.schedule");
  EXPECT_TRUE(has(e.problem(), "required key is missing")) << e.what();

  e = err("[control]\ntype = \"schedule\"\nschedule = []\n");
  EXPECT_EQ(e.key_path(), "control.schedule");
  EXPECT_TRUE(has(e.problem(), "at least one")) << e.what();

  e =
      err("[control]\ntype = \"schedule\"\nschedule = [\n  [0.0, 0.1],\n  [1.0, 0.2],\n  [1.0, "
          "0.3],\n]\n");
  EXPECT_EQ(e.key_path(), "control.schedule[2]");
  EXPECT_EQ(e.where().begin.line, 6u);
  EXPECT_TRUE(has(e.problem(), "not greater than")) << e.what();
  EXPECT_EQ(e.allowed(), "times strictly increasing");

  e = err("[control]\ntype = \"schedule\"\nschedule = [[2.0, 0.1], [1.0, 0.2]]\n");
  EXPECT_EQ(e.key_path(), "control.schedule[1]");

  e =
      err("[control]\ntype = \"schedule\"\nu_min = 0.0\nu_max = 0.5\nschedule = [[0.0, 0.1], [1.0, "
          "0.7]]\n");
  EXPECT_EQ(e.key_path(), "control.schedule[1]");
  EXPECT_TRUE(has(e.problem(), "u = 0.7")) << e.what();
  EXPECT_EQ(e.allowed(), "[0, 0.5]");
  e = err("[control]\ntype = \"schedule\"\nu_min = 0.0\nschedule = [[0.0, -0.1]]\n");
  EXPECT_EQ(e.key_path(), "control.schedule[0]");
  EXPECT_EQ(e.allowed(), "[0, inf]");

  e = err("[control]\ntype = \"schedule\"\nschedule = [[0.0, 0.1], [inf, 0.2]]\n");
  EXPECT_EQ(e.key_path(), "control.schedule[1][0]");
  EXPECT_TRUE(has(e.problem(), "finite")) << e.what();
  e = err("[control]\ntype = \"schedule\"\nschedule = [[0.0, 0.1, 0.2]]\n");
  EXPECT_EQ(e.key_path(), "control.schedule[0]");

  // a step larger than the move limit (u_init = 0 -> 0.3 at the first row's sample)
  e =
      err("[control]\ntype = \"schedule\"\nsample_period = 0.1\ndu_max = 0.2\nschedule = [[0.0, "
          "0.1], [0.5, 0.35], [1.0, 0.4]]\n");
  EXPECT_EQ(e.key_path(), "control.schedule[1]");
  EXPECT_TRUE(has(e.problem(), "from 0.1 to 0.35 at t = 0.5")) << e.what();
  EXPECT_EQ(e.allowed(), "[-inf, 0.2]") << e.what();
  // two rows inside one sample: the input goes from 0 to 0.3 in one sample (row 1 never seen)
  e =
      err("[control]\ntype = \"schedule\"\nsample_period = 1.0\ndu_min = -0.2\ndu_max = "
          "0.2\nschedule = [[0.2, 0.1], [0.4, 0.3]]\n");
  EXPECT_EQ(e.key_path(), "control.schedule[1]");
  EXPECT_TRUE(has(e.problem(), "from 0 to 0.3 at t = 1")) << e.what();
  EXPECT_NO_THROW(
      parse("[control]\ntype = \"schedule\"\nsample_period = 0.1\ndu_min = -0.2\ndu_max = "
            "0.2\nschedule = [[0.0, 0.1], [0.5, 0.3], [1.0, 0.1]]\n"));

  for (const char* type : {"pcac", "pcaci", "pi"}) {
    e = err("[control]\ntype = \"" + std::string(type) + "\"\nkp = 1.0\nschedule = [[0.0, 0.1]]\n");
    EXPECT_EQ(e.key_path(), "control.schedule") << type;
    EXPECT_TRUE(has(e.problem(), "not used when type = " + std::string(type))) << e.what();
  }
}

TEST(Schedule, InputAtAndAroundTheStepTimes) {
  // t_k = k T; update at k returns u(t_{k+1}).
  const CaseConfig c = parse(
      "[control]\ntype = \"schedule\"\nsample_period = 0.1\nu_init = 0.05\nschedule = [[0.3, "
      "0.2], [0.55, 0.4], [1.0, 0.0]]\n");
  auto ctl = make_controller(c.control);
  const std::vector<double> u = inputs(*ctl, 14);
  const std::vector<double> want{0.05, 0.05, 0.2, 0.2, 0.2, 0.4, 0.4,
                                 0.4,  0.4,  0.0, 0.0, 0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_EQ(u[k], want[k]) << "k " << k;
  const Diagnostics& d = ctl->diagnostics();
  EXPECT_EQ(d.qp_status, "schedule");
  EXPECT_EQ(d.theta.size(), 0);
  EXPECT_EQ(d.lambda, 1.0);

  // 11 * 0.06 = 0.6599999999999999 < 0.66: the step still lands on sample 11 (k = 10)
  const CaseConfig c2 = parse(
      "[control]\ntype = \"schedule\"\nsample_period = 0.06\nschedule = [[-1.0, 0.1], [0.66, "
      "0.2]]\n");
  auto ctl2 = make_controller(c2.control);
  const std::vector<double> u2 = inputs(*ctl2, 12);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(u2[static_cast<std::size_t>(k)], k < 10 ? 0.1 : 0.2) << k;

  // y (even NaN) and the commands are ignored
  auto ctl3 = make_controller(c.control);
  for (std::size_t k = 0; k < want.size(); ++k) {
    const Eigen::VectorXd y = Eigen::VectorXd::Constant(1, std::nan(""));
    EXPECT_EQ(ctl3->update(y, Eigen::MatrixXd::Constant(1, 3, 7.0))(0), want[k]);
  }

  // before start_time the input is u_init (as for the other types), then the schedule
  const CaseConfig c4 = parse(
      "[control]\ntype = \"schedule\"\nsample_period = 0.1\nstart_time = 0.5\nu_init = "
      "0.05\nschedule = [[0.0, 0.3], [0.8, 0.1]]\n");
  const std::vector<double> u4 = inputs(*make_controller(c4.control), 10);
  for (int k = 0; k < 10; ++k)
    EXPECT_EQ(u4[static_cast<std::size_t>(k)], k < 4 ? 0.05 : k < 7 ? 0.3 : 0.1) << k;
}

TEST(Schedule, DocsExampleParses) {
  // docs/control.md, section "Open-loop schedule"
  const CaseConfig c = parse(
      "[control]\ntype = \"schedule\"\nsample_period = 0.06\nu_init = 0.0\nu_min = 0.0\nu_max "
      "= 0.5\nschedule = [[0.6, 0.25], [3.0, 0.5], [6.0, 0.1]]\n");
  const std::vector<double> u = inputs(*make_controller(c.control), 120);
  for (int k = 0; k < 120; ++k)
    EXPECT_EQ(u[static_cast<std::size_t>(k)], k < 9    ? 0.0
                                              : k < 49 ? 0.25
                                              : k < 99 ? 0.5
                                                       : 0.1)
        << k;
}

TEST(Schedule, SaveRestoreContinuesIdenticallyAndHashCoversTheSchedule) {
  const std::string text =
      "[control]\ntype = \"schedule\"\nsample_period = 0.1\nschedule = [[0.3, 0.2], [0.75, "
      "0.4], [1.5, 0.1]]\n";
  const CaseConfig c = parse(text);
  const std::vector<double> full = inputs(*make_controller(c.control), 25);
  auto a = make_controller(c.control);
  std::vector<double> u = inputs(*a, 7);
  const ControllerState st = a->save();
  a.reset();
  auto b = make_controller(c.control);
  b->restore(st);
  for (double v : inputs(*b, 18)) u.push_back(v);
  EXPECT_EQ(u, full);
  EXPECT_NE(full[6], full[7]);  // the interruption is next to a step

  ControllerConfig other = c.control;
  other.schedule[1].u(0) = 0.41;
  EXPECT_NE(config_hash(other), config_hash(c.control));
  EXPECT_THROW(make_controller(other)->restore(st), std::invalid_argument);
  other = c.control;
  other.schedule[2].t = 1.6;
  EXPECT_NE(config_hash(other), config_hash(c.control));
  other = c.control;
  other.schedule.pop_back();
  EXPECT_NE(config_hash(other), config_hash(c.control));
  ControllerState bad = st;
  bad.ints.push_back(0);
  EXPECT_THROW(make_controller(c.control)->restore(bad), std::invalid_argument);

  // the resolved table holds the schedule: re-parsing gives the same configuration
  const CaseConfig again = parse_case(c.resolved, nullptr);
  EXPECT_EQ(config_hash(again.control), config_hash(c.control));
}

TEST(Schedule, StepTestOfAPlantThroughRunLoop) {
  // stable plant (z - 0.4)/(z^2 + 0.5 z - 0.1), DC gain 0.6 / 1.4; T = 1, t_k = k
  const CaseConfig c = parse(
      "[control]\ntype = \"schedule\"\nu_min = 0.0\nu_max = 0.5\nschedule = [[20.0, 0.5], [100.0, "
      "0.25]]\n");
  auto ctl = make_controller(c.control);
  Plant plant(c.plant, c.control.u_init(0));
  std::vector<LoopRow> rows;
  double u = c.control.u_init(0);
  run_loop(
      plant, *ctl, c.loop, 0, [&](const LoopRow& r) { rows.push_back(r); }, u, 130);
  const ControllerState st = ctl->save();
  auto ctl2 = make_controller(c.control);
  ctl2->restore(st);
  run_loop(
      plant, *ctl2, c.loop, 130, [&](const LoopRow& r) { rows.push_back(r); }, u);
  ASSERT_EQ(rows.size(), 200u);
  const double gain = 0.6 / 1.4;
  for (const auto& r : rows) {
    EXPECT_EQ(r.u, r.k < 20 ? 0.0 : r.k < 100 ? 0.5 : 0.25) << r.k;  // u_k applied at t_k = k
    EXPECT_EQ(r.qp_status, "schedule");
    EXPECT_EQ(r.theta.size(), 0);
  }
  EXPECT_EQ(rows[20].y, 0.0);  // one-sample plant delay: y_20 does not see u_20 yet
  EXPECT_GT(rows[21].y, 0.0);
  EXPECT_NEAR(rows[99].y, 0.5 * gain, 1e-12);
  EXPECT_NEAR(rows[199].y, 0.25 * gain, 1e-12);
}

TEST(Schedule, ExecutableRunsAScheduleCase) {
  const std::filesystem::path bin(BLEEDFOIL_BINARY);
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "bleedfoil is not built";
  const auto tmp =
      std::filesystem::temp_directory_path() / ("bf_schedule_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  std::ofstream(tmp / "case.toml")
      << "[control]\ntype = \"schedule\"\nu_min = 0.0\nu_max = 0.5\nschedule = [[20.0, 0.5]]\n"
      << kPlant;
  const std::string cmd = bin.string() + " control " + (tmp / "case.toml").string() + " --out " +
                          (tmp / "out").string() + " > " + (tmp / "log").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(tmp / "log");
  const std::string log_text((std::istreambuf_iterator<char>(log)), {});
  ASSERT_TRUE(WIFEXITED(rc)) << log_text;
  EXPECT_EQ(WEXITSTATUS(rc), 0) << log_text;
  EXPECT_TRUE(has(log_text, "done: 200 samples")) << log_text;
  std::ifstream csv(tmp / "out" / "control.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "k,t,r,y,e,u,lambda,qp_status,qp_iterations,event");
  int n = 0;
  while (std::getline(csv, line)) {
    EXPECT_TRUE(has(line, ",schedule,0")) << line;
    ++n;
  }
  EXPECT_EQ(n, 200);
  std::filesystem::remove_all(tmp);
}
