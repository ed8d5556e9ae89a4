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
#include "control/plant.hpp"
#include "solver/app/closed_loop.hpp"
#include "solver/app/progress.hpp"
#include "solver/app/run.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/numerics/channel_diagnostics.hpp"
#include "solver/numerics/probe.hpp"
#include "solver/numerics/transfer.hpp"
#include "solver/time/bdf.hpp"

namespace app {

namespace {

/// The diagnostic output of a failed step: failed.xmf (+ failed_*.h5), one output holding the
/// state Newton ended with on the geometry of the failed attempt, the usual cell fields, the
/// magnitude of the unsteady density residual per unit area and an admissibility flag
/// (1 = positive finite density and pressure). Returns the index path, or nothing when no
/// attempt failed.
std::optional<std::filesystem::path> write_failure_fields(RunContext& ctx,
                                                          flow::BdfIntegrator& integ,
                                                          const std::filesystem::path& out) {
  const flow::FailedAttempt* f = integ.last_failure();
  if (!f) return std::nullopt;
  integ.show_failure();
  const mesh::Mesh2D& m = ctx.fv->mesh();
  const int nc = m.n_cells(), nv = ctx.fv->n_var();
  std::vector<io::Field> cells = ctx.cell_fields(f->U);
  io::Field res{"Density_Residual", 1, std::vector<double>(nc, std::nan(""))};
  if (f->residual.size() == static_cast<Eigen::Index>(nc) * nv)
    for (int c = 0; c < nc; ++c)
      res.values[c] = std::abs(f->residual[static_cast<Eigen::Index>(c) * nv]) / m.cell_area[c];
  io::Field ok{"Admissible", 1, std::vector<double>(nc, 1.0)};
  const auto* p = [&]() -> const io::Field* {
    for (const auto& x : cells)
      if (x.name == "Pressure") return &x;
    return nullptr;
  }();
  for (int c = 0; c < nc; ++c) {
    const double rho = f->U[static_cast<Eigen::Index>(c) * nv];
    const double pc = p ? p->values[c] : 1.0;
    if (!(std::isfinite(rho) && rho > 0.0 && std::isfinite(pc) && pc > 0.0)) ok.values[c] = 0.0;
  }
  io::Field worst{"Worst_Cell", 1, std::vector<double>(nc, 0.0)};
  if (f->worst_cell >= 0 && f->worst_cell < nc) worst.values[f->worst_cell] = 1.0;
  cells.push_back(std::move(res));
  cells.push_back(std::move(ok));
  cells.push_back(std::move(worst));
  io::FieldSeriesWriter w(out, m, ctx.wall_tags, "failed");
  std::vector<io::Field> surf;
  try {
    ctx.write_surface(f->U, out / "failed_surface.csv", &surf, &w.surface_faces());
  } catch (const std::exception&) {
    surf.clear();  // wall quantities not evaluable at this state; the cell fields still say why
  }
  w.write(m, static_cast<int>(integ.step_index() + 1), f->time, cells, surf);
  return w.index_path();
}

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

/// Rebuilds the preconditioner factorization a checkpoint kept (/policy/*), after
/// integ.restore(). A checkpoint without a policy state (written by an earlier build) leaves
/// none: the first step refactors. Throws io::CheckpointError naming `file`.
void restore_factorization(flow::BdfIntegrator& integ, const io::Checkpoint& ck,
                           const std::string& file) {
  if (ck.policy_reals.empty() && ck.policy_ints.empty()) {
    if (!ck.preconditioner.empty())
      throw io::CheckpointError(file +
                                ": dataset /policy/preconditioner: a matrix without the "
                                "refactorization history in /policy/reals and /policy/ints");
    return;
  }
  flow::RefactorHistory h;
  try {
    h = flow::decode_refactor_history(ck.policy_reals, ck.policy_ints);
  } catch (const std::invalid_argument& e) {
    throw io::CheckpointError(file + ": datasets /policy/reals, /policy/ints: " + e.what());
  }
  try {
    integ.restore_factorization(h, ck.preconditioner);
  } catch (const std::exception& e) {
    throw io::CheckpointError(file + ": dataset /policy/preconditioner: " + e.what());
  }
}

/// The developed flow a case starts from ([initial]): the final checkpoint of the case
/// `initial.from_case`, produced here first (in its own run directory, a sibling of `out`) when
/// it is missing or incomplete. Returns the checkpoint and its file name.
struct InitialFlow {
  io::Checkpoint ck;
  std::string file;
  /// With initial.mesh = "interpolate": the producing case and its mesh and discretization
  /// (the state in ck lives there).
  std::unique_ptr<Case> prod;
  std::unique_ptr<RunContext> source;
};

InitialFlow initial_state(const Case& c, const std::filesystem::path& out,
                          io::CheckpointExpectations ex) {
  const InitialConfig& in = c.initial;
  const bool interpolate = in.mesh == "interpolate";
  auto prod_owner = std::make_unique<Case>(load_case(in.from_case.string(), {}));
  Case& prod = *prod_owner;
  auto refuse = [&](const std::string& why) {
    throw core::ConfigError(
        in.where, "initial.from_case", fmt::format("{}: {}", in.from_case.string(), why),
        interpolate ? "an unsteady case without [control] with the same flow, "
                      "numerics and boundary conditions"
                    : "an unsteady case without [control] on the same mesh, flow, "
                      "numerics and boundary conditions (or initial.mesh = "
                      "\"interpolate\" for another mesh)");
  };
  if (prod.info.mode != "unsteady") refuse("is not an unsteady case");
  if (prod.controller) refuse("has a [control] section (its mesh moves)");
  // A producer may start from a case of its own (level 1 from the interpolated level-0 flow);
  // the chain is produced depth first, each run in its own sibling directory.
  static thread_local int depth = 0;
  if (!prod.initial.from_case.empty() && depth >= 4)
    refuse("starts a chain of more than 4 initial states (a cycle of from_case?)");
  for (const char* sec : {"mesh", "flow", "numerics", "bc"}) {
    const std::string_view name(sec);
    if (interpolate && name == "mesh") continue;
    if (interpolate && name == "bc") {
      // Another mesh may have boundaries the producer's has not (the channel plug): every
      // [bc.<tag>] table of the producer must be this case's; this case's other tables are for
      // tags of its own mesh (parse_case checks that), which the producer's mesh lacks.
      const toml::table* mine = c.config.resolved()["bc"].as_table();
      const toml::table* theirs = prod.config.resolved()["bc"].as_table();
      auto text = [](const toml::table* t, std::string_view key) {
        std::ostringstream o;
        if (const toml::node* n = t ? t->get(key) : nullptr)
          n->visit([&](const auto& v) { o << toml::toml_formatter{toml::table{{key, v}}}; });
        return o.str();
      };
      if (theirs)
        for (const auto& [key, node] : *theirs)
          if (text(mine, key.str()) != text(theirs, key.str()))
            refuse(fmt::format("its [bc.{}] table differs from this case's", key.str()));
      continue;
    }
    if (io::config_sections_hash(c.config.resolved(), {sec}) !=
        io::config_sections_hash(prod.config.resolved(), {sec}))
      refuse(fmt::format("its [{}] section differs from this case's", sec));
  }
  const std::filesystem::path file =
      in.checkpoint.empty() ? out.parent_path() / prod.info.name / "checkpoint.h5" : in.checkpoint;
  const long n_prod = std::lround(prod.time.t_end / prod.time.dt);
  std::unique_ptr<RunContext> source;
  if (interpolate) {  // the checkpoint belongs to the producer's mesh
    source = std::make_unique<RunContext>(prod, file.parent_path());
    const mesh::Mesh2D& m = source->built.mesh;
    ex = io::CheckpointExpectations{};
    ex.n_cells = m.n_cells();
    ex.n_nodes = m.n_nodes();
    ex.n_faces = m.n_faces();
    ex.n_var = source->fv->n_var();
    ex.mesh_hash = m.hash();
    ex.preconditioner_values = source->fv->pattern().values().size();
  }
  auto result = [&](io::Checkpoint ck) {
    return InitialFlow{std::move(ck), file.string(), std::move(prod_owner), std::move(source)};
  };
  ex.case_hash = io::config_sections_hash(prod.config.resolved(), io::case_hash_sections);
  bool exists = std::filesystem::exists(file);
  if (exists) {
    const io::Checkpoint ck = io::read_checkpoint(file.string(), ex);
    if (ck.step >= n_prod) return result(ck);
  }
  if (file.filename() != "checkpoint.h5")
    refuse(fmt::format("its checkpoint {} is {}; produce it with: bleedfoil run {} --out {}",
                       file.string(), exists ? "incomplete" : "missing", in.from_case.string(),
                       file.parent_path().string()));
  const std::filesystem::path dir = file.parent_path();
  std::cout << fmt::format("initial state: {} {}; running {} into {} first\n", file.string(),
                           exists ? "is incomplete" : "does not exist", in.from_case.string(),
                           dir.string());
  std::filesystem::create_directories(dir);
  std::ostringstream resolved;
  resolved << "# resolved configuration of " << in.from_case.string() << " (bleedfoil "
           << bleedfoil_version() << ")\n"
           << toml::toml_formatter{prod.config.resolved()} << "\n";
  io::write_text_atomic(dir / "case.toml", resolved.str());
  const int rc = [&] {
    struct Nesting {  // depth of the chain of producers while this one runs
      int& d;
      explicit Nesting(int& v) : d(++v) {}
      ~Nesting() { --d; }
    } nesting(depth);
    return run_unsteady(prod, dir, exists ? file.string() : std::string());
  }();
  if (rc != 0)
    throw std::runtime_error(fmt::format("initial state: the run of {} failed (exit code {})",
                                         in.from_case.string(), rc));
  io::Checkpoint ck = io::read_checkpoint(file.string(), ex);
  if (ck.step < n_prod)
    throw std::runtime_error(
        fmt::format("initial state: {} stopped at step {} of {}", file.string(), ck.step, n_prod));
  std::cout << fmt::format("initial state: {} done; back to {}\n", in.from_case.string(),
                           c.info.name);
  return result(std::move(ck));
}

/// initial.mesh = "interpolate": the producer's final state, on its fixed mesh, transferred to
/// this case's cell centroids (flow::transfer_state); a single time level, so the first step is
/// BDF1 as from the freestream.
void start_interpolated(const InitialFlow& init, RunContext& ctx, const Case& c, double u0,
                        flow::BdfIntegrator& integ) {
  RunContext& src = *init.source;
  const flow::BdfLevels& lv = init.ck.levels;
  double dx = 0.0;
  for (std::size_t i = 0; i < lv.x.size(); ++i)
    dx = std::max(dx, (lv.x[i] - src.built.mesh.nodes[i]).norm());
  if (dx > 1e-12)
    throw io::CheckpointError(fmt::format(
        "{}: its mesh is deformed (nodes up to {:.3g} chords off its case's mesh); the initial "
        "flow must come from a run with a fixed mesh",
        init.file, dx));
  if (u0 != 0.0)
    throw core::ConfigError(c.initial.where, "initial.mesh",
                            fmt::format("interpolation starts on the undeformed mesh, but the "
                                        "channel input at t = 0 is u = {}",
                                        u0),
                            "control.u_init = 0 with initial.mesh = \"interpolate\"");
  int bad = -1;
  if (!src.fv->admissible(lv.U, &bad))
    throw io::CheckpointError(fmt::format("{}: its state is not admissible at {}", init.file,
                                          src.fv->describe_cell(bad)));
  flow::TransferReport rep;
  const Eigen::VectorXd U = flow::transfer_state(*src.fv, lv.U, *ctx.fv, &rep);
  // Up to 2 % of the centroids may lie beyond the source's polygonal boundaries (curved walls
  // and far field of the finer mesh); more means the meshes do not cover the same domain.
  if (rep.outside > 0.02 * rep.cells)
    throw core::ConfigError(
        c.initial.where, "initial.mesh",
        fmt::format("{} of this mesh's {} cell centroids lie outside the mesh of {} (largest "
                    "gap {:.3g} chords at {}): the two meshes do not cover the same domain",
                    rep.outside, rep.cells, c.initial.from_case.string(), rep.max_outside_gap,
                    ctx.fv->describe_cell(rep.max_outside_cell)),
        "a from_case on the same geometry, or initial.mesh = \"same\"");
  if (!ctx.fv->admissible(U, &bad))
    throw io::CheckpointError(
        fmt::format("{}: its state interpolated onto this mesh is not "
                    "admissible at {}",
                    init.file, ctx.fv->describe_cell(bad)));
  integ.initialize(0.0, U);
  std::cout << fmt::format(
      "initial state: {} (its t = {}, {} cells) interpolated onto this mesh's {} cells ({} "
      "centroids outside its mesh took the nearest cell, largest gap {:.3g}); started at t = 0\n",
      init.file, init.ck.time, src.built.mesh.n_cells(), rep.cells, rep.outside,
      rep.max_outside_gap);
}

}  // namespace

int run_unsteady(Case& c, const std::filesystem::path& out, const std::string& restart) {
  RunContext ctx(c, out);
  flow::FiniteVolume& fv = *ctx.fv;
  const auto names = flow::residual_names(fv.n_var());
  // The motion is checked over the whole input range before anything runs.
  if (const int rc = check_plunge(c, ctx); rc != 0) return rc;
  const std::vector<mesh::Vec2> x_ref = ctx.built.mesh.nodes;

  // The actuator (blended plunge) and the closed loop.
  std::unique_ptr<ale::BlendedPlunge> plunge;
  std::unique_ptr<ale::ChannelActuator> actuator;
  std::unique_ptr<ClosedLoop> loop;
  if (c.motion.type == "blended_plunge") {
    plunge = std::make_unique<ale::BlendedPlunge>(plunge_spec(c.motion, ctx.built), x_ref);
    actuator = std::make_unique<ale::ChannelActuator>(ctx.built.mesh, *plunge, c.motion.fore_tag,
                                                      c.motion.aft_tag);
  }
  if (c.controller) {
    loop = std::make_unique<ClosedLoop>(*c.controller, c.setpoint, c.time.dt,
                                        c.config.root().pos("control"));
  } else if (plunge) {
    std::cout << "motion: no [control]: the channel stays fully open (u = 0), the mesh is fixed\n";
  }
  // Channel input -> plunge amplitude (bisection on the exact width; the last value is kept).
  double last_u = 0.0, last_h = 0.0;
  bool have_h = false;
  auto amplitude = [&](double u) {
    if (!have_h || u != last_u) {
      last_h = actuator->amplitude(u);
      last_u = u;
      have_h = true;
    }
    return last_h;
  };

  // Without configured probes the default sensor needs an airfoil body; other meshes (imported
  // boxes, the cylinder) then run without probes.
  const bool airfoil = ctx.built.body && ctx.built.body->is_airfoil();
  flow::ProbeSet probes = !c.probes.probes.empty() || airfoil
                              ? flow::make_probe_set(ctx.built, c.probes)
                              : flow::ProbeSet(fv.mesh(), {}, c.probes.follow_mesh);
  if (loop && probes.size() == 0)
    c.config.root().fail("probes", "the controller needs a sensor: no probe is defined",
                         "probes.x and probes.y (the first probe is the sensor)");
  std::vector<std::string> probe_names, probe_keys;
  for (int i = 0; i < probes.size(); ++i) {
    probe_names.push_back(probes.spec(i).name);
    probe_keys.push_back("p[" + probes.spec(i).name + "]");
    std::cout << fmt::format("probe {}: ({:.6f}, {:.6f}) in cell {}\n", probes.spec(i).name,
                             probes.position(i).x(), probes.position(i).y(), probes.cell(i));
  }
  // A plugged channel (mesh.channel.plug) carries no flow and joins the nose piece to the main
  // body, so there is no bleed flow to measure and no pair of wall pieces: no channel columns.
  std::unique_ptr<flow::ChannelDiagnostics> channel;
  if (ctx.built.channel && !ctx.built.channel->params().plug)
    channel = std::make_unique<flow::ChannelDiagnostics>(fv.mesh(), *ctx.built.channel, c.forces);
  else if (ctx.built.channel)
    std::cout << "channel plugged (mesh.channel.plug): no bleed-flow or wall-piece columns\n";

  OutputRegistry reg;
  declare_unsteady_outputs(reg, fv.n_var(), ctx.wall_tags, probe_names, channel != nullptr,
                           plunge != nullptr, loop != nullptr);

  // Identity of the run for checkpoints: the reference (undeformed) mesh and the case sections.
  const std::uint64_t mesh_hash = ctx.built.mesh.hash();
  const std::uint64_t case_hash =
      io::config_sections_hash(c.config.resolved(), io::case_hash_sections);
  std::ostringstream config_text;
  config_text << toml::toml_formatter{c.config.resolved()};
  flow::BdfIntegrator integ(fv, ctx.built.mesh, c.time, ctx.wall_tags);
  const std::size_t preconditioner_values = integ.factorized_matrix_values();
  auto expectations = [&](std::uint64_t hash) {
    const mesh::Mesh2D& m = ctx.built.mesh;
    io::CheckpointExpectations ex;
    ex.n_cells = m.n_cells();
    ex.n_nodes = m.n_nodes();
    ex.n_faces = m.n_faces();
    ex.n_var = fv.n_var();
    ex.mesh_hash = mesh_hash;
    ex.case_hash = hash;
    ex.preconditioner_values = preconditioner_values;
    return ex;
  };
  auto check_admissible = [&](const io::Checkpoint& ck, const std::string& file) {
    int bad = -1;
    if (!fv.admissible(ck.levels.U, &bad) ||
        (ck.levels.has_previous && !fv.admissible(ck.levels.U_previous, &bad)))
      throw io::CheckpointError(file +
                                ": dataset /levels/U: non-positive density or pressure in cell " +
                                std::to_string(bad));
  };

  flow::MotionFunction motion;
  if (c.motion.type == "analytic_wave")
    motion = [&](double t, std::vector<mesh::Vec2>& x) { c.motion.wave.positions(t, x_ref, x); };
  else if (loop)
    motion = [&](double t, std::vector<mesh::Vec2>& x) {
      plunge->positions(amplitude(loop->input_at(t)), x);
    };
  integ.initialize(0.0, fv.freestream_field());
  std::optional<double> restart_time;
  if (!restart.empty()) {
    io::Checkpoint ck = io::read_checkpoint(restart, expectations(case_hash));
    if (ck.has_controller && !loop)
      throw io::CheckpointError(restart + ": holds a controller state, this case has no [control]");
    check_admissible(ck, restart);
    if (loop) loop->restore(ck, restart);
    integ.restore(ck.levels);
    restore_factorization(integ, ck, restart);
    restart_time = ck.time;
    std::cout << fmt::format("restart: {} at step {}, t = {}{}\n", restart, ck.step, ck.time,
                             ck.preconditioner.empty()
                                 ? std::string()
                                 : "; the kept preconditioner factorization rebuilt from it");
  } else if (!c.initial.from_case.empty()) {
    InitialFlow init = initial_state(c, out, expectations(0));
    const io::Checkpoint& ck = init.ck;
    const std::string& file = init.file;
    if (init.source) {
      start_interpolated(init, ctx, c, plunge != nullptr && loop ? loop->input_at(0.0) : 0.0,
                         integ);
    } else {
      check_admissible(ck, file);
      flow::BdfLevels lv = ck.levels;
      // The developed flow, on the mesh at the initial input: times count from 0 in this run.
      const double h0 = plunge ? amplitude(loop ? loop->input_at(0.0) : 0.0) : 0.0;
      std::vector<mesh::Vec2> x0 = x_ref;
      if (plunge) plunge->positions(h0, x0);
      double dx = 0.0;
      for (std::size_t i = 0; i < x0.size(); ++i)
        dx = std::max(dx, (lv.x[i] - x0[i]).norm() +
                              (lv.has_previous ? (lv.x_previous[i] - x0[i]).norm() : 0.0));
      if (dx > 1e-12)
        throw io::CheckpointError(fmt::format(
            "{}: its mesh is deformed (nodes up to {:.3g} chords off this case's initial mesh); "
            "the initial flow must come from a run with a fixed channel",
            file, dx));
      lv.time = 0.0;
      lv.step = 0;
      integ.restore(lv);
      std::cout << fmt::format("initial state: {} (its t = {}), restarted at t = 0\n", file,
                               ck.time);
    }
  }
  HistoryWriter hist(out / "history.csv", reg, restart_time);
  std::unique_ptr<HistoryWriter> control_csv;
  if (loop)
    control_csv = std::make_unique<HistoryWriter>(
        out / "control.csv", control::loop_csv_header(*c.controller), "t", restart_time);
  // Probes follow the plunge (ProbeSet::move) whenever the mesh has moved.
  auto move_probes = [&](double t) {
    if (!loop) return;
    const double h = amplitude(loop->input_at(t));
    const ale::PlungeSpec& sp = plunge->spec();
    probes.move([&](mesh::Vec2 X0) {
      return mesh::Vec2(X0 + h * ale::cubic_blend((X0 - sp.centre).norm(), sp.r_in, sp.r_out) *
                                 sp.direction);
    });
  };
  move_probes(integ.time());

  auto write_checkpoint = [&] {
    io::Checkpoint ck;
    ck.code_version = bleedfoil_version();
    ck.config_toml = config_text.str();
    ck.mesh_hash = mesh_hash;
    ck.case_hash = case_hash;
    ck.step = integ.step_index();
    ck.time = integ.time();
    ck.levels = integ.levels();
    if (loop) loop->save(ck);
    // The kept factorization (its matrix and the policy state): a restart rebuilds it and
    // repeats the steps of an uninterrupted run bit for bit.
    flow::encode_refactor_history(integ.refactor_history(), ck.policy_reals, ck.policy_ints);
    ck.preconditioner = integ.factorized_matrix();
    io::write_checkpoint(out / "checkpoint.h5", ck);
  };
  // Diagnostics: newton.csv, one row per Newton iterate (output.newton_log), continued on restart
  // like history.csv.
  std::unique_ptr<HistoryWriter> newton_csv;
  if (c.output.newton_log) {
    newton_csv = std::make_unique<HistoryWriter>(
        out / "newton.csv",
        "step,t,iteration,cfl,rms_rho,drop,gmres,refactored,relaxation,failed_attempts,wall_time,"
        "forcing,linear_density_ratio,gmres_first,linear_density_ratio_first,density_check,"
        "remainder_ratio,predictor_ratio,predictor_abandoned",
        "t", restart_time);
    integ.set_newton_monitor([&](const flow::SteadyIterate& it) {
      newton_csv->write_line(fmt::format(
          "{},{:.17g},{},{:.6g},{:.6e},{:.6e},{},{},{:.6g},{},{:.3f},"
          "{:.3e},{:.3e},{},{:.3e},{},{:.3e},{:.3e},{}",
          integ.step_index() + 1, integ.time() + c.time.dt, it.iteration, it.cfl, it.rms[0],
          it.relative_drop, it.linear_iterations, it.refactored ? 1 : 0, it.relaxation,
          it.failed_attempts, it.wall_time, it.forcing, it.linear_density_ratio,
          it.linear_iterations_first, it.linear_density_ratio_first,
          static_cast<int>(it.density_check), it.density_remainder_ratio, it.predictor_ratio,
          it.predictor_abandoned ? 1 : 0));
    });
  }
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
  std::cout << fmt::format(
      "bleedfoil run: {} (unsteady {}, dt {}, {} steps, {} cells{})\n", c.info.name, c.time.scheme,
      c.time.dt, n_steps, fv.n_cells(),
      loop ? fmt::format(", controller {} every {} from t = {}",
                         c.config.resolved()["control"]["type"].value_or(std::string("?")),
                         c.controller->sample_period, c.controller->start_time)
           : std::string());
  // Row n: the state at t_n. A controller sample due at t_n is taken first (the sensor is read
  // from this state and the new command starts its ramp here), then the history row is written.
  // The progress line's time to finish, from the last 50 steps (progress.hpp).
  EtaEstimator eta_rate(50);
  eta_rate.add(integ.step_index(), 0.0);  // the start (0, or the restart's step)
  auto observe = [&](long n, const flow::BdfStepReport* rep) {
    const double t = integ.time();
    const std::vector<double> p = probes.sample(fv, integ.state(), flow::ProbeQuantity::pressure);
    if (loop && loop->sample_due(n)) {
      const double y = p[0];
      const double u_k = loop->u_next();  // the channel input at t_k (end of the last ramp)
      loop->sample(t, y);
      const control::Diagnostics& d = loop->controller().diagnostics();
      const double r = loop->setpoint_at(t);
      control_csv->write_line(
          control::loop_csv_row({loop->samples() - 1, t, r, y, r - y, u_k, d.lambda, d.theta,
                                 d.qp_status, d.qp_iterations, d.note}));
    }
    reg.set("Time_Iter", static_cast<double>(n));
    reg.set("Cur_Time", t);
    for (std::size_t k = 0; k < names.size(); ++k)
      reg.set(names[k], rep && k < rep->rms.size() ? rep->rms[k] : 0.0);
    reg.set("Newton_Iterations", rep ? rep->newton_iterations : 0);
    reg.set("Linear_Solver_Iterations", rep ? rep->linear_iterations : 0);
    reg.set("Factorizations", rep ? rep->factorizations : 0);
    reg.set("Substeps", rep ? rep->substeps : 0);
    set_force_outputs(reg, ctx.forces(integ.state()));
    for (int i = 0; i < probes.size(); ++i) reg.set(probe_keys[i], p[i]);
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
    double u = 0.0;
    if (plunge) {
      u = loop ? loop->input_at(t) : 0.0;
      const double h = amplitude(u);
      reg.set("u", u);
      reg.set("Plunge_h", h);
      reg.set("Channel_Width", actuator->width(h));
    }
    if (loop) {
      reg.set("r", loop->setpoint_at(t));
      reg.set("Samples", static_cast<double>(loop->samples()));
    }
    const auto& area = ctx.built.mesh.cell_area;
    reg.set("Min_Cell_Area", *std::min_element(area.begin(), area.end()));
    reg.set("Max_Cell_Area", *std::max_element(area.begin(), area.end()));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    reg.set("Time(sec)", wall);
    hist.write_row(reg);
    if (rep) eta_rate.add(n, wall);
    if (tty || n % c.output.screen_every == 0 || n == n_steps) {
      const double eta = eta_rate.eta(n_steps - n);
      std::cout << fmt::format(
                       "{}step {:6d}/{}  t {:8.3f}  y {:9.5f}{}  CL {:8.5f}  CD {:8.5f}  newton "
                       "{:2.0f}  lin {:4.0f}  {:7.1f} s  ETA {:7.1f} s{}",
                       tty ? "\r" : "", n, n_steps, t, probes.size() ? p[0] : std::nan(""),
                       loop ? fmt::format("  r {:9.5f}  u {:6.4f}", reg.get("r"), u)
                            : std::string(),
                       reg.get("CL"), reg.get("CD"), reg.get("Newton_Iterations"),
                       reg.get("Linear_Solver_Iterations"), wall, eta, tty ? "" : "\n")
                << std::flush;
    }
  };
  if (!restart_time) {
    observe(integ.step_index(), nullptr);
    write_fields(integ.step_index());
  }
  const StopSignals stop_signals;
  for (long n = integ.step_index() + 1; n <= n_steps; ++n) {
    flow::BdfStepReport rep;
    try {
      rep = integ.step(c.time.dt, motion);
      move_probes(integ.time());
    } catch (const flow::BdfStepError& e) {
      if (tty) std::cout << "\n";
      std::cerr << "error: " << e.what() << "\n";
      try {
        move_probes(integ.time());
        write_fields(integ.step_index());  // the last good state (unless already written)
        write_checkpoint();
        std::cerr << fmt::format(
            "wrote the last good state (step {}, t = {}) to {}/checkpoint.h5\n", integ.step_index(),
            integ.time(), out.string());
      } catch (const std::exception& w) {
        std::cerr << "error: " << w.what() << "\n";
      }
      try {
        if (const auto path = write_failure_fields(ctx, integ, out)) {
          std::cerr << fmt::format("wrote the failed state (t = {}) to {}\n",
                                   integ.last_failure()->time, path->string());
        }
      } catch (const std::exception& w) {
        std::cerr << "error: the diagnostic output of the failed state: " << w.what() << "\n";
      }
      return 3;
    }
    observe(n, &rep);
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
