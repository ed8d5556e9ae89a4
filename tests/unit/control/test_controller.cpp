// Closed loops on the example plants (cases/control), disturbance and plant-change comparison,
// save/restore, and configuration errors (parser and the `bleedfoil control` executable).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "control/plant.hpp"

using namespace control;

namespace {

const std::string kCases = std::string(BLEEDFOIL_SOURCE_DIR) + "/cases/control/";

toml::table load(const std::string& name, const std::string& type) {
  toml::table t = toml::parse_file(kCases + name);
  t["control"].as_table()->insert_or_assign("type", type);
  return t;
}

std::vector<LoopRow> simulate(const CaseConfig& c) {
  auto ctl = make_controller(c.control);
  Plant plant(c.plant, c.control.u_init(0));
  std::vector<LoopRow> rows;
  double u = c.control.u_init(0);
  run_loop(
      plant, *ctl, c.loop, 0, [&](const LoopRow& r) { rows.push_back(r); }, u);
  return rows;
}

struct Tracking {
  double worst_rel = 0.0;  // max |y - r| / |step| over the last 20 % of segments 2..
  double first_rel = 0.0;  // the same for the first (identification) segment
  bool limits_ok = true;
};

Tracking tracking(const CaseConfig& c, const std::vector<LoopRow>& rows) {
  Tracking t;
  const auto& sp = c.loop.setpoint;
  double prev_r = rows.front().y;
  for (std::size_t s = 0; s < sp.size(); ++s) {
    const long k0 = sp[s].first, k1 = s + 1 < sp.size() ? sp[s + 1].first : c.loop.steps;
    const double step = std::abs(sp[s].second - prev_r);
    double worst = 0.0;
    for (long k = k1 - (k1 - k0) / 5; k < k1; ++k)
      worst = std::max(worst, std::abs(rows[static_cast<std::size_t>(k)].y - sp[s].second) / step);
    (s == 0 ? t.first_rel : t.worst_rel) = std::max(s == 0 ? t.first_rel : t.worst_rel, worst);
    prev_r = sp[s].second;
  }
  for (const auto& r : rows)
    if (!(r.u >= c.control.u_min(0) && r.u <= c.control.u_max(0))) t.limits_ok = false;
  return t;
}

}  // namespace

TEST(ClosedLoop, ExamplePlantsTrackStepsWithinFivePercent) {
  for (const char* file : {"stable.toml", "nonminimum_phase.toml", "unstable.toml", "fopdt.toml"}) {
    for (const char* type : {"pcac", "pcaci", "pi"}) {
      const std::string tp(type), f(file);
      const CaseConfig c = parse_case(load(file, type), nullptr);
      const auto rows = simulate(c);
      const Tracking t = tracking(c, rows);
      std::cout << "[loop] " << f << " " << tp
                << ": max |e|/step in the last 20 % of segments: first " << t.first_rel
                << ", others " << t.worst_rel << (t.limits_ok ? "" : "  LIMIT VIOLATED") << "\n";
      EXPECT_TRUE(t.limits_ok) << f << " " << tp;
      for (const auto& r : rows) ASSERT_TRUE(std::isfinite(r.u) && std::isfinite(r.y)) << f << tp;
      const bool pi_unsuitable =
          tp == "pi" && (f == "unstable.toml" || f == "nonminimum_phase.toml");
      if (!pi_unsuitable) {
        EXPECT_LT(t.worst_rel, 0.05) << f << " " << tp;
      }
    }
  }
}

TEST(ClosedLoop, DisturbanceAndPlantChangeSideBySide) {
  for (const char* scenario : {"disturbance", "change"}) {
    for (const char* type : {"pcac", "pcaci", "pi"}) {
      toml::table t = load("stable.toml", type);
      auto& plant = *t["plant"].as_table();
      t["loop"].as_table()->insert_or_assign("steps", 600);
      toml::array sp;
      sp.push_back(toml::array{0, 0.1});
      sp.push_back(toml::array{300, 0.15});
      t["loop"].as_table()->insert_or_assign("setpoint", sp);
      const std::string sc(scenario);
      if (sc == "disturbance") {
        toml::array dist;
        dist.push_back(toml::array{150, 0.03});
        plant.insert_or_assign("disturbances", dist);
      } else {
        plant.insert_or_assign("change_step", 150);
        toml::table ch;
        ch.insert("type", "tf");
        ch.insert("num", toml::array{0.0, 0.6, -0.1});
        ch.insert("den", toml::array{1.0, -0.3, 0.05});
        plant.insert_or_assign("change", ch);
      }
      const CaseConfig c = parse_case(t, nullptr);
      const auto rows = simulate(c);
      double steady = 0.0, peak = 0.0;
      long recover = -1;
      for (long k = 150; k < 300; ++k) {
        const double e = std::abs(rows[static_cast<std::size_t>(k)].e);
        peak = std::max(peak, e);
        if (k >= 280) steady = std::max(steady, e);
      }
      for (long k = 299; k >= 150; --k)
        if (std::abs(rows[static_cast<std::size_t>(k)].e) > 0.005) {
          recover = k + 1 - 150;
          break;
        }
      std::cout << "[loop] stable plant, " << sc << " at k = 150, " << type << ": peak |e| " << peak
                << ", steady |e| (k 280-299) " << steady
                << ", samples to stay within 0.005: " << recover << "\n";
      EXPECT_TRUE(tracking(c, rows).limits_ok);
      EXPECT_LT(steady, 0.005) << sc << " " << type;
    }
  }
}

TEST(Controller, SaveRestoreIsBitExact) {
  for (const char* type : {"pcac", "pcaci", "pi"}) {
    toml::table t = load("stable.toml", type);
    t["plant"].as_table()->insert_or_assign("noise_std", 0.001);
    const CaseConfig c = parse_case(t, nullptr);
    const auto full = simulate(c);
    auto ctl = make_controller(c.control);
    Plant plant(c.plant, c.control.u_init(0));
    std::vector<LoopRow> rows;
    double u = c.control.u_init(0);
    run_loop(
        plant, *ctl, c.loop, 0, [&](const LoopRow& r) { rows.push_back(r); }, u, 137);
    const ControllerState st = ctl->save();
    ctl.reset();
    auto ctl2 = make_controller(c.control);
    ctl2->restore(st);
    run_loop(
        plant, *ctl2, c.loop, 137, [&](const LoopRow& r) { rows.push_back(r); }, u);
    ASSERT_EQ(rows.size(), full.size());
    for (std::size_t k = 0; k < rows.size(); ++k)
      ASSERT_EQ(rows[k].u, full[k].u) << type << " k " << k;
    ControllerConfig other = c.control;
    other.horizon += 1;
    EXPECT_THROW(make_controller(other)->restore(st), std::invalid_argument);
  }
}

TEST(Controller, QpFailureHoldsInputWithinLimits) {
  toml::table t = load("stable.toml", "pcac");
  t["control"].as_table()->insert_or_assign("qp_max_iterations", 1);
  const CaseConfig c = parse_case(t, nullptr);
  const auto rows = simulate(c);
  int held = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_TRUE(rows[k].u >= 0.0 && rows[k].u <= 0.5);
    if (rows[k - 1].qp_status == "max_iterations") {
      ++held;
      EXPECT_EQ(rows[k].u, rows[k - 1].u);
      // The event names the fault and what was done; the row stays one CSV record.
      EXPECT_NE(rows[k - 1].event.find("QP max_iterations"), std::string::npos)
          << rows[k - 1].event;
      EXPECT_NE(rows[k - 1].event.find("input held"), std::string::npos);
      const std::string line = loop_csv_row(rows[k - 1]), head = loop_csv_header(c.control);
      EXPECT_EQ(std::count(line.begin(), line.end(), ','),
                std::count(head.begin(), head.end(), ','));
    }
  }
  EXPECT_GT(held, 0);
}

TEST(Config, ErrorsCarryKeyPathPositionAndAllowedValues) {
  auto err = [](const std::string& text) -> ConfigError {
    const toml::table t = toml::parse(std::string_view(text), std::string_view("case.toml"));
    try {
      parse_case(t, nullptr);
    } catch (const ConfigError& e) {
      return e;
    }
    ADD_FAILURE() << "no error for\n" << text;
    return ConfigError("", {}, "");
  };
  const std::string plant =
      "[plant]\ntype = \"tf\"\nnum = [0.0, 1.0]\nden = [1.0, -0.5]\n[loop]\nsteps = 10\nsetpoint = "
      "[[0, 1.0]]\n";
  auto e = err("[control]\nhorizn = 10\n" + plant);
  EXPECT_EQ(e.key_path(), "control.horizn");
  EXPECT_NE(e.problem().find("did you mean 'horizon'"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().begin.line, 2u);
  e = err("[control]\nhorizon = \"ten\"\n" + plant);
  EXPECT_EQ(e.key_path(), "control.horizon");
  EXPECT_NE(e.problem().find("expected an integer"), std::string::npos);
  e = err("[control]\nn_hat = 0\n" + plant);
  EXPECT_NE(e.problem().find("out of range"), std::string::npos);
  EXPECT_EQ(e.allowed(), "[1, 20]");
  e = err("[control]\nforgetting = \"vfr\"\n" + plant);
  EXPECT_NE(e.problem().find("did you mean 'vrf'"), std::string::npos);
  e = err("[control]\ntheta0 = [1.0, 2.0, 3.0]\n" + plant);
  EXPECT_EQ(e.key_path(), "control.theta0");
  e = err("[control]\nu_min = 1.0\nu_max = 0.0\n" + plant);
  EXPECT_EQ(e.key_path(), "control.u_max");
  e =
      err("[control]\n[plant]\ntype = \"tf\"\nnum = [1.0]\nden = [2.0]\n[loop]\nsteps = "
          "1\nsetpoint = [[0, 1]]\n");
  EXPECT_EQ(e.key_path(), "plant.den");
  e =
      err("[control]\n[plant]\ntype = \"tf\"\nnum = [1.0]\nden = [1.0]\ngain = 1.0\n[loop]\nsteps "
          "= 1\nsetpoint = [[0, 1]]\n");
  EXPECT_EQ(e.key_path(), "plant.gain");
  e = err("[control]\n" + plant.substr(0, plant.find("[loop]")));
  EXPECT_EQ(e.key_path(), "loop.steps");
}

TEST(Config, ResolvedTableHasEveryDefaultAndDocs) {
  std::vector<KeyDoc> docs;
  const CaseConfig c = parse_case(load("stable.toml", "pcac"), &docs);
  const auto& rc = *c.resolved["control"].as_table();
  for (const char* k :
       {"horizon", "n_hat", "eta", "tau_n", "tau_d", "g0", "preview", "y_offset", "s", "p0"})
    EXPECT_TRUE(rc.contains(k)) << k;
  EXPECT_GT(docs.size(), 30u);
  for (const auto& d : docs) EXPECT_FALSE(d.doc.empty()) << d.path;
  // re-parsing the resolved configuration gives the same fingerprint
  const CaseConfig again = parse_case(c.resolved, nullptr);
  EXPECT_EQ(config_hash(again.control), config_hash(c.control));
}

TEST(Executable, InvalidConfigExitsTwoAndWritesNothing) {
  const std::filesystem::path bin(BLEEDFOIL_BINARY);
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "bleedfoil is not built";
  const auto tmp =
      std::filesystem::temp_directory_path() / ("bf_control_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(tmp);
  const std::string base =
      bin.string() + " control " + kCases + "stable.toml --out " + tmp.string();
  for (const char* bad : {" --set control.horizn=3", " --set control.horizon=0",
                          " --set control.type=pid", " --set control.r=\\\"x\\\""}) {
    const int rc = std::system((base + bad + " > /dev/null 2>&1").c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 2) << bad;
    EXPECT_FALSE(std::filesystem::exists(tmp)) << bad;
  }
  const int rc = std::system((base + " > /dev/null 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 0);
  EXPECT_TRUE(std::filesystem::exists(tmp / "control.csv"));
  EXPECT_TRUE(std::filesystem::exists(tmp / "case.toml"));
  std::filesystem::remove_all(tmp);
}
