// Unsteady mode: BDF1/BDF2 implicit time stepping (solver/time/bdf.hpp), one history row per
// physical step, fields by their own cadence. Time-level convention: output k is the state at
// t_k; step 0 is the initial condition; in the step n -> n+1 boundary values (and later the
// mesh motion and actuator commands) are evaluated at t^{n+1}.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>

#include "ale/actuator.hpp"
#include "mesh/gmsh_io.hpp"
#include "solver/app/run.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/numerics/channel_diagnostics.hpp"
#include "solver/numerics/probe.hpp"
#include "solver/time/bdf.hpp"

namespace app {

namespace {

/// Set by SIGINT/SIGTERM: the run finishes the current step, checkpoints and exits 0.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
}

/// Installs on_stop_signal for SIGINT and SIGTERM for the lifetime of the object (restores the
/// previous handlers), so a second signal after the first one is handled the same way.
struct StopSignals {
  struct sigaction old_int {
  }, old_term{};
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};

/// The blended plunge of a case, defaults placed at the channel constriction.
ale::PlungeSpec plunge_spec(const ale::MotionConfig& m, const mesh::BuiltMesh& b) {
  if (!b.channel && (!m.centre || !m.direction))
    throw std::runtime_error(
        "motion.type = \"blended_plunge\" needs the bleed channel (mesh.channel) or an explicit "
        "motion.centre and motion.direction");
  ale::PlungeSpec p;
  p.centre = m.centre ? *m.centre : b.channel->constriction_aft();
  p.direction = m.direction
                    ? *m.direction
                    : mesh::Vec2(b.channel->constriction_fore() - b.channel->constriction_aft());
  p.r_in = m.r_in;
  p.r_out = m.r_out;
  return p;
}

/// The check of the blended-plunge motion over the whole input range (printed); 2 when the
/// motion is refused, 0 otherwise (also without a plunge).
int check_plunge(Case& c, RunContext& ctx) {
  mesh::Mesh2D& m = ctx.built.mesh;
  if (c.motion.type == "blended_plunge") {
    const ale::PlungeSpec spec = plunge_spec(c.motion, ctx.built);
    ale::BlendedPlunge plunge(spec, m.nodes);
    ale::ChannelActuator act(m, plunge, c.motion.fore_tag, c.motion.aft_tag);
    const double u_lo = c.controller ? c.controller->u_min(0) : 0.0;
    const double u_hi = c.controller ? c.controller->u_max(0) : 0.5;
    const double h_lo = act.amplitude(u_lo), h_hi = act.amplitude(u_hi);
    const ale::MotionCheck chk = ale::check_motion_range(
        m, plunge, std::min(h_lo, h_hi), std::max(h_lo, h_hi), c.motion.min_area_ratio);
    std::cout << fmt::format(
        "motion: blended plunge centre ({:.5f}, {:.5f}), r_in {}, r_out {}; channel width w0 = "
        "{:.6f}; "
        "u in [{}, {}] -> h in [{:.6g}, {:.6g}]; smallest cell area ratio over the range {:.4f}\n",
        spec.centre.x(), spec.centre.y(), spec.r_in, spec.r_out, act.w0(), u_lo, u_hi, h_lo, h_hi,
        chk.min_area_ratio);
    if (!chk.ok) {
      std::cerr << "error: " << c.config.file().string() << ": motion refused: " << chk.reason
                << "\n";
      return 2;
    }
  }
  return 0;
}

/// Stage reached by closed-loop cases (the loop is not built yet): mesh, motion check, stop.
int stop_after_meshing(Case& c, RunContext& ctx, const std::filesystem::path& out) {
  mesh::Mesh2D& m = ctx.built.mesh;
  io::write_mesh(out, m);
  mesh::write_gmsh(m, out / "mesh.msh");
  std::cout << fmt::format("mesh: {} cells, {} nodes; wrote {}/mesh.h5, mesh.xmf, mesh.msh\n",
                           m.n_cells(), m.n_nodes(), out.string());
  if (const int rc = check_plunge(c, ctx); rc != 0) return rc;
  std::cout << "bleedfoil run: the moving-mesh closed loop (ALE stepping with the actuator and the "
               "controller) is not "
               "wired into the runner yet; stopped after meshing and the motion check.\n";
  return 0;
}

}  // namespace

int run_unsteady(Case& c, const std::filesystem::path& out, const std::string& restart) {
  RunContext ctx(c, out);
  if (c.controller) {
    if (!restart.empty())
      throw std::runtime_error("--restart: the closed loop is not in the runner yet (issue 6)");
    return stop_after_meshing(c, ctx, out);
  }
  // Without a controller the plunge input stays u = 0 (fully open): the mesh does not move, but
  // the motion is still checked so that a case refused here is refused before a long run.
  if (const int rc = check_plunge(c, ctx); rc != 0) return rc;
  if (c.motion.type == "blended_plunge")
    std::cout << "motion: no [control]: the channel stays fully open (u = 0), the mesh is fixed\n";
  flow::FiniteVolume& fv = *ctx.fv;
  const auto names = flow::residual_names(fv.n_var());

  // Without configured probes the default sensor needs an airfoil body; other meshes (imported
  // boxes, the cylinder) then run without probes.
  const bool airfoil = ctx.built.body && ctx.built.body->is_airfoil();
  flow::ProbeSet probes = !c.probes.probes.empty() || airfoil
                              ? flow::make_probe_set(ctx.built, c.probes)
                              : flow::ProbeSet(fv.mesh(), {}, c.probes.follow_mesh);
  std::vector<std::string> probe_names;
  for (int i = 0; i < probes.size(); ++i) {
    probe_names.push_back(probes.spec(i).name);
    std::cout << fmt::format("probe {}: ({:.6f}, {:.6f}) in cell {}\n", probes.spec(i).name,
                             probes.position(i).x(), probes.position(i).y(), probes.cell(i));
  }
  std::unique_ptr<flow::ChannelDiagnostics> channel;
  if (ctx.built.channel)
    channel = std::make_unique<flow::ChannelDiagnostics>(fv.mesh(), *ctx.built.channel, c.forces);

  OutputRegistry reg;
  declare_unsteady_outputs(reg, fv.n_var(), ctx.wall_tags, probe_names, channel != nullptr);

  // Identity of the run for checkpoints: the reference (undeformed) mesh and the case sections.
  const std::uint64_t mesh_hash = ctx.built.mesh.hash();
  const std::uint64_t case_hash =
      io::config_sections_hash(c.config.resolved(), io::case_hash_sections);
  std::ostringstream config_text;
  config_text << toml::toml_formatter{c.config.resolved()};

  flow::BdfIntegrator integ(fv, ctx.built.mesh, c.time, ctx.wall_tags);
  flow::MotionFunction motion;
  const std::vector<mesh::Vec2> x_ref = ctx.built.mesh.nodes;
  if (c.motion.type == "analytic_wave")
    motion = [&](double t, std::vector<mesh::Vec2>& x) { c.motion.wave.positions(t, x_ref, x); };
  integ.initialize(0.0, fv.freestream_field());
  std::optional<double> restart_time;
  if (!restart.empty()) {
    const mesh::Mesh2D& m = ctx.built.mesh;
    io::CheckpointExpectations ex;
    ex.n_cells = m.n_cells();
    ex.n_nodes = m.n_nodes();
    ex.n_faces = m.n_faces();
    ex.n_var = fv.n_var();
    ex.mesh_hash = mesh_hash;
    ex.case_hash = case_hash;
    io::Checkpoint ck = io::read_checkpoint(restart, ex);
    if (ck.has_controller)
      throw io::CheckpointError(restart + ": holds a controller state, this case has no [control]");
    int bad = -1;
    if (!fv.admissible(ck.levels.U, &bad) ||
        (ck.levels.has_previous && !fv.admissible(ck.levels.U_previous, &bad)))
      throw io::CheckpointError(restart +
                                ": dataset /levels/U: non-positive density or pressure "
                                "in cell " +
                                std::to_string(bad));
    integ.restore(ck.levels);
    restart_time = ck.time;
    std::cout << fmt::format("restart: {} at step {}, t = {}\n", restart, ck.step, ck.time);
  }
  HistoryWriter hist(out / "history.csv", reg, restart_time);
  auto write_checkpoint = [&] {
    io::Checkpoint ck;
    ck.code_version = bleedfoil_version();
    ck.config_toml = config_text.str();
    ck.mesh_hash = mesh_hash;
    ck.case_hash = case_hash;
    ck.step = integ.step_index();
    ck.time = integ.time();
    ck.levels = integ.levels();
    io::write_checkpoint(out / "checkpoint.h5", ck);
    // A restarted run starts without a factorization: drop ours too, so that both repeat the
    // same refactorization policy from here (bit-identical continuation).
    integ.invalidate_factorization();
  };
  // Diagnostics (docs/running.md): BLEEDFOIL_TRACE_NEWTON=1 prints every Newton iterate.
  if (const char* tr = std::getenv("BLEEDFOIL_TRACE_NEWTON"); tr && std::string(tr) != "0")
    integ.set_newton_monitor([](const flow::SteadyIterate& it) {
      std::cerr << fmt::format(
          "  newton {:3d} cfl {:9.3g} rms[Rho] {:10.3e} drop {:9.3e} lin {:3d}{} alpha {} "
          "t {:.2f} s\n",
          it.iteration, it.cfl, it.rms[0], it.relative_drop, it.linear_iterations,
          it.refactored ? " F" : "", it.relaxation, it.wall_time);
    });
  // A restarted run writes its fields as a series of its own (flow_rNNNNNN.xmf), so the series
  // of the first run stays complete.
  std::unique_ptr<io::FieldSeriesWriter> fields;
  if (c.output.fields)
    fields = std::make_unique<io::FieldSeriesWriter>(
        out, fv.mesh(), ctx.wall_tags,
        restart_time ? fmt::format("flow_r{:06d}", integ.step_index()) : std::string("flow"));
  double last_field_time = -1.0;
  auto write_fields = [&](long n) {
    if (!fields || integ.time() <= last_field_time) return;
    last_field_time = integ.time();
    std::vector<io::Field> surf;
    ctx.write_surface(integ.state(), out / fmt::format("surface_{:06d}.csv", n), &surf,
                      &fields->surface_faces());
    fields->write(fv.mesh(), static_cast<int>(n), integ.time(), ctx.cell_fields(integ.state()),
                  surf);
  };

  const long n_steps = std::lround(c.time.t_end / c.time.dt);
  const bool tty = isatty(STDOUT_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  std::cout << fmt::format("bleedfoil run: {} (unsteady {}, dt {}, {} steps, {} cells)\n",
                           c.info.name, c.time.scheme, c.time.dt, n_steps, fv.n_cells());
  auto record = [&](long n, const flow::BdfStepReport* rep) {
    reg.set("Time_Iter", static_cast<double>(n));
    reg.set("Cur_Time", integ.time());
    for (std::size_t k = 0; k < names.size(); ++k)
      reg.set(names[k], rep && k < rep->rms.size() ? rep->rms[k] : 0.0);
    reg.set("Newton_Iterations", rep ? rep->newton_iterations : 0);
    reg.set("Linear_Solver_Iterations", rep ? rep->linear_iterations : 0);
    reg.set("Factorizations", rep ? rep->factorizations : 0);
    reg.set("Substeps", rep ? rep->substeps : 0);
    set_force_outputs(reg, ctx.forces(integ.state()));
    const std::vector<double> p = probes.sample(fv, integ.state(), flow::ProbeQuantity::pressure);
    for (int i = 0; i < probes.size(); ++i) reg.set("p[" + probe_names[i] + "]", p[i]);
    if (channel) {
      const flow::ChannelFlow ch = channel->evaluate(fv, integ.state());
      reg.set("Bleed_Mdot", ch.mdot);
      reg.set("Bleed_Mdot_Inlet", ch.mdot_inlet);
      reg.set("Jet_Velocity", ch.v_jet);
      reg.set("C_mu", ch.c_mu);
      reg.set("Channel_dp", ch.dp);
      reg.set("Outlet_Width", ch.outlet_width);
      reg.set("CL[fore_piece]", ch.fore_piece.cl);
      reg.set("CL[aft_piece]", ch.aft_piece.cl);
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    reg.set("Time(sec)", wall);
    hist.write_row(reg);
    if (tty || n % c.output.screen_every == 0 || n == n_steps) {
      const double eta = n > 0 ? wall / n * (n_steps - n) : 0.0;
      std::cout
          << fmt::format(
                 "{}step {:6d}/{}  t {:8.3f}  y {:9.5f}  CL {:9.5f}  CD {:9.5f}  newton {:2.0f}  "
                 "lin {:4.0f}  {:7.1f} s  ETA {:7.1f} s{}",
                 tty ? "\r" : "", n, n_steps, integ.time(),
                 probe_names.empty() ? std::nan("") : reg.get("p[" + probe_names[0] + "]"),
                 reg.get("CL"), reg.get("CD"), reg.get("Newton_Iterations"),
                 reg.get("Linear_Solver_Iterations"), wall, eta, tty ? "" : "\n")
          << std::flush;
    }
  };
  if (!restart_time) {
    record(0, nullptr);
    write_fields(0);
  }
  const StopSignals stop_signals;
  for (long n = integ.step_index() + 1; n <= n_steps; ++n) {
    flow::BdfStepReport rep;
    try {
      rep = integ.step(c.time.dt, motion);
    } catch (const flow::BdfStepError& e) {
      if (tty) std::cout << "\n";
      std::cerr << "error: " << e.what() << "\n";
      try {
        write_fields(integ.step_index());  // the last good state (unless already written)
        write_checkpoint();
        std::cerr << fmt::format(
            "wrote the last good state (step {}, t = {}) to {}/checkpoint.h5\n", integ.step_index(),
            integ.time(), out.string());
      } catch (const std::exception& w) {
        std::cerr << "error: " << w.what() << "\n";
      }
      return 3;
    }
    record(n, &rep);
    if (c.output.fields_every > 0 && n % c.output.fields_every == 0) write_fields(n);
    if (n % c.output.checkpoint_every == 0 && n != n_steps) write_checkpoint();
    if (g_stop_signal != 0 && n != n_steps) {
      if (tty) std::cout << "\n";
      write_fields(n);
      write_checkpoint();
      std::cout << fmt::format(
          "stopped by {} after step {} (t = {}); wrote {}/checkpoint.h5; continue with: bleedfoil "
          "run {} --out {} --restart {}/checkpoint.h5\n",
          g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM", n, integ.time(), out.string(),
          c.config.file().string(), out.string(), out.string());
      return 0;
    }
  }
  if (tty) std::cout << "\n";
  if (c.output.fields_every == 0 || n_steps % c.output.fields_every != 0) write_fields(n_steps);
  write_checkpoint();
  std::cout << fmt::format("wrote {}/checkpoint.h5 (step {}, t = {})\n", out.string(),
                           integ.step_index(), integ.time());
  return 0;
}

}  // namespace app
