// `bleedfoil control CASE.toml [--out DIR]`: closes a controller loop around a discrete-time
// plant ([plant], [control], [loop]; see docs/control.md).
//
// 1. load the case and the --set overrides (core::Config), parse the three tables with the
//    control module's own strict reader, reject unknown top-level keys;
// 2. only when everything is valid: create DIR, write DIR/case.toml (the resolved config);
// 3. run the loop, writing DIR/control.csv one flushed row per sample;
// 4. print a summary. Exit codes: 0 ok, 2 invalid configuration, 3 run failure.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "control/plant.hpp"
#include "solver/app/case.hpp"
#include "solver/app/commands.hpp"
#include "solver/core/config.hpp"

namespace app {

control::CaseConfig parse_control_case(core::Config& cfg) {
  core::Section root = cfg.root();
  std::vector<control::KeyDoc> docs;
  control::CaseConfig cc;
  try {
    cc = control::parse_case(*root.raw(), &docs);
  } catch (const control::ConfigError& e) {
    throw convert_control_error(cfg, e);
  }
  for (const auto& d : docs)
    core::KeyRegistry::global().record({d.path, d.type, d.def, d.allowed, d.doc});
  root.adopt("control", *cc.resolved["control"].as_table(), "Controller (PCAC, PCACi, PI)");
  root.adopt("plant", *cc.resolved["plant"].as_table(),
             "Discrete-time plant of `bleedfoil control`");
  root.adopt("loop", *cc.resolved["loop"].as_table(), "Closed-loop run of `bleedfoil control`");
  root.finish();
  return cc;
}

int cmd_control(const CommonOptions& o) {
  std::filesystem::path out_dir;
  control::CaseConfig cc;
  std::string resolved_text;
  // 1. configuration
  try {
    core::Config cfg = core::Config::load(o.case_file);
    for (const auto& s : o.overrides) cfg.set_override(s);
    cc = parse_control_case(cfg);
    std::ostringstream ss;
    ss << cfg.resolved() << "\n";
    resolved_text = ss.str();
    out_dir =
        o.out_dir.empty()
            ? std::filesystem::path("control-" + std::filesystem::path(o.case_file).stem().string())
            : std::filesystem::path(o.out_dir);
  } catch (const core::ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  // 2.-4. run
  try {
    std::filesystem::create_directories(out_dir);
    std::ofstream(out_dir / "case.toml") << resolved_text;
    std::ofstream csv(out_dir / "control.csv");
    if (!csv) throw std::runtime_error("cannot write " + (out_dir / "control.csv").string());
    csv.precision(17);
    auto ctl = control::make_controller(cc.control);
    control::Plant plant(cc.plant, cc.control.u_init(0));
    csv << control::loop_csv_header(cc.control) << "\n" << std::flush;
    double u_now = cc.control.u_init(0);
    long failures = 0, violations = 0;
    double sum_e2 = 0.0;
    const double umin = cc.control.u_min(0), umax = cc.control.u_max(0);
    const long every = std::max(1L, cc.loop.steps / 10);
    control::run_loop(
        plant, *ctl, cc.loop, 0,
        [&](const control::LoopRow& r) {
          csv << control::loop_csv_row(r) << "\n" << std::flush;
          if (r.qp_status != "optimal" && r.qp_status != "inactive" && r.qp_status != "pi" &&
              r.qp_status != "schedule")
            ++failures;
          if (r.u < umin || r.u > umax || !std::isfinite(r.u)) ++violations;
          sum_e2 += r.e * r.e;
          if (r.k % every == 0 || r.k + 1 == cc.loop.steps)
            std::cout << fmt::format(
                "k {:6d}  t {:9.3f}  r {:+.6e}  y {:+.6e}  u {:+.6e}  lambda {:.6f}  qp {}\n", r.k,
                r.t, r.r, r.y, r.u, r.lambda, r.qp_status);
        },
        u_now);
    std::cout << fmt::format(
        "done: {} samples, rms error {:.6e}, QP failures {}, input limit violations {}; wrote {}\n",
        cc.loop.steps, std::sqrt(sum_e2 / static_cast<double>(cc.loop.steps)), failures, violations,
        (out_dir / "control.csv").string());
    return violations ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "bleedfoil control: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace app
