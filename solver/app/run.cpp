// bleedfoil run CASE.toml [--out DIR] [--set key=value ...] [--restart checkpoint.h5]
//
// 1. load and validate the case (nothing is written when it is invalid);
// 2. build the mesh, the boundary conditions and the finite-volume system;
// 3. steady: pseudo-transient Newton-Krylov to the stop rule, one history row per iteration;
//    unsteady: BDF time stepping (solver/app/run_unsteady.cpp);
// 4. outputs: history.csv, fields (HDF5 + XDMF), wall surface CSV, forces, case.toml.
#include "solver/app/run.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>

#include "mesh/generator.hpp"
#include "mesh/quality.hpp"
#include "solver/app/commands.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/hdf5.hpp"
#include "solver/io/xdmf.hpp"

namespace app {

RunContext::RunContext(Case& c, const std::filesystem::path& out) : cs(c), out_dir(out) {
  built = mesh::generate_mesh(cs.mesh);
  mesh::Mesh2D& m = built.mesh;
  if (m.tags != cs.mesh_tags) {
    std::string got, want;
    for (auto& t : m.tags) got += " " + t;
    for (auto& t : cs.mesh_tags) want += " " + t;
    throw std::runtime_error("the generated mesh has the boundary tags" + got + ", expected" +
                             want);
  }
  auto bcs = cs.make_bcs(m.tags);
  for (std::size_t t = 0; t < bcs.size(); ++t)
    if (bcs[t]->is_wall()) wall_tags.push_back(m.tags[t]);
  if (!wall_tags.empty()) m.compute_wall_distance(wall_tags);
  fv = std::make_unique<flow::FiniteVolume>(m, cs.flow, cs.numerics, std::move(bcs));
}

std::vector<io::Field> RunContext::cell_fields(const Eigen::VectorXd& U) const {
  const int nc = fv->n_cells(), nv = fv->n_var();
  std::vector<io::Field> f;
  io::Field rho{"Density", 1, std::vector<double>(nc)},
      mom{"Momentum", 2, std::vector<double>(2 * nc)}, en{"Energy", 1, std::vector<double>(nc)};
  for (int i = 0; i < nc; ++i) {
    rho.values[i] = U[i * nv];
    mom.values[2 * i] = U[i * nv + 1];
    mom.values[2 * i + 1] = U[i * nv + 2];
    en.values[i] = U[i * nv + 3];
  }
  f.push_back(std::move(rho));
  f.push_back(std::move(mom));
  f.push_back(std::move(en));
  if (nv == 5) {
    io::Field nt{"Nu_Tilde", 1, std::vector<double>(nc)};
    for (int i = 0; i < nc; ++i) nt.values[i] = U[i * nv + 4] / U[i * nv];
    f.push_back(std::move(nt));
  }
  const flow::CellOutputs o = fv->cell_outputs(U);
  f.push_back({"Pressure", 1, o.pressure});
  f.push_back({"Temperature", 1, o.temperature});
  f.push_back({"Mach", 1, o.mach});
  f.push_back({"Pressure_Coefficient", 1, o.cp});
  f.push_back({"Eddy_Viscosity", 1, o.mu_t});
  if (!fv->mesh().wall_distance.empty())
    f.push_back({"Wall_Distance", 1, fv->mesh().wall_distance});
  return f;
}

void RunContext::write_surface(const Eigen::VectorXd& U, const std::filesystem::path& csv,
                               std::vector<io::Field>* surface_fields,
                               const std::vector<int>* order) {
  const flow::WallOutputs w = fv->wall_outputs(U);
  const mesh::Mesh2D& m = fv->mesh();
  std::string s = "tag,x,y,Pressure,Pressure_Coefficient,Skin_Friction_Coefficient,Y_Plus\n";
  for (std::size_t i = 0; i < w.face.size(); ++i) {
    const auto& c = m.face_centroid[w.face[i]];
    s += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", m.tags[w.tag[i]],
                     c.x(), c.y(), w.pressure[i], w.cp[i], w.cf[i], w.y_plus[i]);
  }
  io::write_text_atomic(csv, s);
  if (surface_fields && order) {
    // Map the wall outputs (by face) onto the writer's surface face order.
    std::vector<int> pos(m.n_faces(), -1);
    for (std::size_t i = 0; i < w.face.size(); ++i) pos[w.face[i]] = static_cast<int>(i);
    io::Field cp{"Pressure_Coefficient", 1, {}}, cf{"Skin_Friction_Coefficient", 1, {}},
        yp{"Y_Plus", 1, {}};
    for (int f : *order) {
      const int i = pos[f];
      cp.values.push_back(i >= 0 ? w.cp[i] : 0.0);
      cf.values.push_back(i >= 0 ? w.cf[i] : 0.0);
      yp.values.push_back(i >= 0 ? w.y_plus[i] : 0.0);
    }
    *surface_fields = {cp, cf, yp};
  }
}

flow::Forces RunContext::forces(const Eigen::VectorXd& U) {
  return flow::integrate_forces(fv->mesh(), fv->wall_outputs(U), cs.flow.freestream, cs.forces);
}

void declare_force_outputs(OutputRegistry& reg, const std::vector<std::string>& wall_tags) {
  reg.add("CL", "forces", "Lift coefficient (all walls)");
  reg.add("CD", "forces", "Drag coefficient (all walls)");
  reg.add("CMz", "forces", "Moment coefficient about the moment centre, positive nose-up");
  reg.add("CD_Pressure", "forces", "Pressure part of CD");
  reg.add("CD_Friction", "forces", "Friction part of CD");
  reg.add("CL_Pressure", "forces", "Pressure part of CL");
  reg.add("CL_Friction", "forces", "Friction part of CL");
  for (const auto& t : wall_tags) {
    reg.add("CL[" + t + "]", "forces", "Lift coefficient of wall " + t);
    reg.add("CD[" + t + "]", "forces", "Drag coefficient of wall " + t);
  }
}

void declare_steady_outputs(OutputRegistry& reg, int n_var,
                            const std::vector<std::string>& wall_tags) {
  reg.add("Inner_Iter", "iteration", "Pseudo-time iteration");
  reg.add("CFL", "iteration", "Pseudo-time CFL number");
  for (const auto& n : flow::residual_names(n_var))
    reg.add(n, "residual", "RMS over cells of the residual of " + n.substr(4, n.size() - 5));
  reg.add("Linear_Solver_Iterations", "iteration", "GMRES iterations of this step");
  reg.add("Relative_Drop", "residual",
          "||R_rho|| / ||R_rho,ref|| (reference: steady.residual_reference)");
  declare_force_outputs(reg, wall_tags);
  reg.add("Time(sec)", "time", "Wall-clock time since the start of the solve (s)");
}

void declare_unsteady_outputs(OutputRegistry& reg, int n_var,
                              const std::vector<std::string>& wall_tags,
                              const std::vector<std::string>& probe_names, bool channel,
                              bool actuator, bool controller) {
  reg.add("Time_Iter", "time", "Physical time step index n (row n holds the state at t_n)");
  reg.add("Cur_Time", "time", "Physical time t_n (chord / freestream speed)");
  for (const auto& n : flow::residual_names(n_var))
    reg.add(n, "residual", "RMS of the unsteady residual of " + n.substr(4, n.size() - 5));
  reg.add("Newton_Iterations", "iteration", "Newton iterations of the step");
  reg.add("Linear_Solver_Iterations", "iteration", "GMRES iterations of the step");
  reg.add("Factorizations", "iteration", "Preconditioner factorizations of the step");
  reg.add("Substeps", "iteration", "Sub-steps taken (more than 1 when the step was halved)");
  declare_force_outputs(reg, wall_tags);
  for (const auto& p : probe_names)
    reg.add("p[" + p + "]", "probes",
            "Static pressure at probe " + p +
                " (second-order reconstruction in its cell; the first probe is the sensor y)");
  if (channel) {
    reg.add("Bleed_Mdot", "channel", "Mass flow out of the channel outlet mouth (per unit span)");
    reg.add("Bleed_Mdot_Inlet", "channel", "Mass flow into the channel inlet mouth");
    reg.add("Jet_Velocity", "channel", "Mean jet velocity at the outlet, mdot / (rho_out w_out)");
    reg.add("C_mu", "channel", "Momentum coefficient mdot V_jet / (0.5 rho_inf U_inf^2 c)");
    reg.add("Channel_dp", "channel", "Mean pressure at the inlet mouth minus at the outlet mouth");
    reg.add("Outlet_Width", "channel", "Length of the outlet mouth section");
    reg.add("CL[fore_piece]", "channel",
            "Lift coefficient of the nose piece (fore of the channel)");
    reg.add("CL[aft_piece]", "channel", "Lift coefficient of the main body (aft of the channel)");
  }
  if (actuator) {
    reg.add("u", "ale", "Channel input u at t_n (0 = fully open; width = w0 (1 - u))");
    reg.add("Plunge_h", "ale", "Plunge amplitude h(u) of the blended-plunge motion (chords)");
    reg.add("Channel_Width", "ale",
            "Width of the deformed channel at the constriction (minimum wall distance, chords)");
  }
  if (controller) {
    reg.add("r", "control",
            "Setpoint of the sensor at t_n (NaN while undefined: reference = initial before "
            "start_time)");
    reg.add("Samples", "control", "Controller samples taken up to and including t_n");
  }
  reg.add("Min_Cell_Area", "ale", "Smallest cell area of the mesh at t_n");
  reg.add("Max_Cell_Area", "ale", "Largest cell area of the mesh at t_n");
  reg.add("Time(sec)", "time", "Wall-clock time since the start of the run (s)");
}

int cmd_list_outputs() {
  // The columns of the headline bleed-channel case (RANS-SA, three wall tags); other cases have
  // one CL[tag]/CD[tag] pair per wall tag of their mesh.
  const std::vector<std::string> walls{"wall", "channel_fore", "channel_aft"};
  for (const char* mode : {"steady", "unsteady"}) {
    OutputRegistry reg;
    if (std::string(mode) == "steady")
      declare_steady_outputs(reg, 5, walls);
    else
      declare_unsteady_outputs(reg, 5, walls, {"sensor"}, true, true, true);
    std::cout << "# history.csv columns, mode = \"" << mode
              << "\" (RANS-SA, walls: wall, channel_fore, channel_aft"
              << (std::string(mode) == "unsteady"
                      ? "; the default probe \"sensor\"; a [control] case with its actuator"
                      : "")
              << ")\n";
    for (const auto& c : reg.columns())
      std::cout << fmt::format("{:<26} {:<10} {}\n", c.header, c.group, c.description);
    std::cout << "\n";
  }
  std::cout << "# control.csv columns ([control] cases; also written by `bleedfoil control`), one "
               "row per controller sample\n";
  const std::pair<const char*, const char*> control_columns[] = {
      {"k", "sample index (sample k is taken at t_k = k control.sample_period)"},
      {"t", "sample time t_k"},
      {"r",
       "setpoint r(t_k) (nan before it is defined: reference = \"initial\" before start_time)"},
      {"y", "sensor value y_k (the first probe's pressure, from the state at t_k)"},
      {"e", "r - y"},
      {"u", "channel input u_k at t_k (the ramp then goes to the command returned at this sample)"},
      {"lambda", "RLS forgetting factor of this update (1 for pi and schedule)"},
      {"theta_1..theta_N", "identified coefficients [F_1..F_n G_0..G_n] (pcac, pcaci only)"},
      {"qp_status",
       "optimal | infeasible | max_iterations | ... | inactive (before start_time) | "
       "held | pi | schedule"},
      {"qp_iterations", "active-set iterations of the QP"},
      {"event",
       "empty, or the controller's fault and what it did: a failed QP (input held), a skipped "
       "RLS update (estimate kept), a non-finite measurement (input held)"}};
  for (const auto& [name, what] : control_columns)
    std::cout << fmt::format("{:<26} {:<10} {}\n", name, "control", what);
  return 0;
}

void set_force_outputs(OutputRegistry& reg, const flow::Forces& f) {
  reg.set("CL", f.total.cl);
  reg.set("CD", f.total.cd);
  reg.set("CMz", f.total.cm);
  reg.set("CD_Pressure", f.total.cd_pressure);
  reg.set("CD_Friction", f.total.cd_friction);
  reg.set("CL_Pressure", f.total.cl_pressure);
  reg.set("CL_Friction", f.total.cl_friction);
  for (const auto& [t, c] : f.by_tag) {
    reg.set("CL[" + t + "]", c.cl);
    reg.set("CD[" + t + "]", c.cd);
  }
}

namespace {

/// An unusable [initial] fields file (an input error, exit code 2).
struct InitialFieldsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// [initial] fields (steady mode): the conservative state stored in a field file of an earlier
/// run. The file must belong to this mesh: the same node coordinates (to 1e-12 of the far-field
/// scale) and, in the flow_topology.h5 beside it, the same cells in the same order; the state
/// must be admissible.
Eigen::VectorXd read_initial_fields(const std::filesystem::path& file,
                                    const flow::FiniteVolume& fv) {
  const std::string where = file.string() + " (initial.fields)";
  const auto fail = [&](const std::string& what) { throw InitialFieldsError(where + ": " + what); };
  const mesh::Mesh2D& m = fv.mesh();
  const long nc = m.n_cells(), nn = m.n_nodes();
  const int nv = fv.n_var();
  Eigen::VectorXd U(fv.n_unknowns());
  try {
    const io::File h(file, io::File::Mode::read);
    const auto xy = h.read<double>("/geometry/xy", {io::any_extent, 2});
    if (static_cast<long>(xy.rows()) != nn)
      fail(fmt::format("{} nodes, this case's mesh has {}: not this mesh", xy.rows(), nn));
    double scale = 1.0, dx = 0.0;
    for (long i = 0; i < nn; ++i) {
      const mesh::Vec2 p(xy.data[2 * i], xy.data[2 * i + 1]);
      scale = std::max(scale, m.nodes[i].norm());
      dx = std::max(dx, (p - m.nodes[i]).norm());
    }
    if (dx > 1e-12 * scale)
      fail(fmt::format("its nodes are up to {:.3g} away from this case's mesh: not this mesh", dx));
    const std::filesystem::path topo = file.parent_path() / "flow_topology.h5";
    if (!std::filesystem::exists(topo))
      fail("no flow_topology.h5 beside it (the cells of a field file are stored there)");
    const io::File t(topo, io::File::Mode::read);
    const auto mixed = t.read<std::int64_t>("/topology/mixed", {io::any_extent});
    if (mixed.data != io::mixed_connectivity(m))
      fail("its cells (" + topo.string() +
           ") differ from this case's mesh (another mesh or "
           "another mesh.renumber)");
    const auto rho = h.read<double>("/cells/Density", {nc});
    const auto mom = h.read<double>("/cells/Momentum", {nc, 3});
    const auto en = h.read<double>("/cells/Energy", {nc});
    for (long i = 0; i < nc; ++i) {
      U[i * nv] = rho.data[i];
      U[i * nv + 1] = mom.data[3 * i];
      U[i * nv + 2] = mom.data[3 * i + 1];
      U[i * nv + 3] = en.data[i];
    }
    if (nv == 5) {
      if (!h.exists("/cells/Nu_Tilde"))
        fail("no /cells/Nu_Tilde: not a RANS-SA run, this case needs one");
      const auto nt = h.read<double>("/cells/Nu_Tilde", {nc});
      for (long i = 0; i < nc; ++i) U[i * nv + 4] = rho.data[i] * nt.data[i];
    }
  } catch (const io::Hdf5Error& e) {
    fail(e.what());
  }
  int bad = -1;
  if (!fv.admissible(U, &bad))
    fail("its state is not admissible (density or pressure not positive) at " +
         fv.describe_cell(bad));
  return U;
}

int run_steady(Case& c, const std::filesystem::path& out) {
  RunContext ctx(c, out);
  flow::FiniteVolume& fv = *ctx.fv;
  const auto names = flow::residual_names(fv.n_var());

  OutputRegistry reg;
  declare_steady_outputs(reg, fv.n_var(), ctx.wall_tags);
  HistoryWriter hist(out / "history.csv", reg);

  const bool tty = isatty(STDOUT_FILENO);
  Eigen::VectorXd U = fv.freestream_field();
  if (!c.steady_initial_fields.empty()) {
    // The stop rule and the SER ramp refer to the freestream's density residual (so that the
    // orders mean what they mean from the freestream): from a state near the solution the
    // first residual is small and 10 orders below it lie under the round-off floor.
    // The file is read (and checked) before the freestream's residual costs an evaluation.
    Eigen::VectorXd U0 = read_initial_fields(c.steady_initial_fields, fv);
    Eigen::VectorXd R(U.size());
    fv.residual(U, R);
    const Eigen::Map<const Eigen::MatrixXd> rows(R.data(), fv.n_var(), fv.n_cells());
    c.steady.reference_norm = rows.row(0).norm() / std::sqrt(std::max(fv.n_cells(), 1));
    U = std::move(U0);
    // The point vortex starts from the lift of that state (from the freestream it starts at 0).
    if (fv.uses_lift_coefficient()) fv.set_lift_coefficient(ctx.forces(U).total.cl);
    std::cout << fmt::format(
        "initial state: {} (orders counted from the freestream's rms[Rho] {:.4e})\n",
        c.steady_initial_fields.string(), c.steady.reference_norm);
  }
  std::cout << fmt::format("bleedfoil run: {} (steady, {}, {} cells, {} unknowns)\n", c.info.name,
                           flow::physics_name(c.flow.physics), fv.n_cells(), fv.n_unknowns());
  auto monitor = [&](const flow::SteadyIterate& it) {
    reg.set("Inner_Iter", it.iteration);
    reg.set("CFL", it.cfl);
    for (std::size_t k = 0; k < names.size(); ++k) reg.set(names[k], it.rms[k]);
    reg.set("Linear_Solver_Iterations", it.linear_iterations);
    reg.set("Relative_Drop", it.relative_drop);
    reg.set("Time(sec)", it.wall_time);
    // Forces are cheap next to a Newton step; they need the current state, which the monitor
    // does not carry, so they are filled at the end (history rows hold 0 until then).
    hist.write_row(reg);
    if (tty || it.iteration % c.output.screen_every == 0)
      std::cout << fmt::format(
                       "{}iter {:5d}  CFL {:9.3g}  rms[Rho] {:10.4e}  drop {:9.3e}  lin {:3d}  "
                       "{:7.1f} s{}",
                       tty ? "\r" : "", it.iteration, it.cfl, it.rms[0], it.relative_drop,
                       it.linear_iterations, it.wall_time, tty ? "" : "\n")
                << std::flush;
  };
  flow::SteadyResult res;
  int rc = 0;
  try {
    // Point-vortex far field: the circulation follows the lift of every accepted iterate.
    flow::SystemUpdate update;
    if (fv.uses_lift_coefficient())
      update = [&](const Eigen::VectorXd& Ucur) {
        fv.set_lift_coefficient(ctx.forces(Ucur).total.cl);
        return true;
      };
    res = flow::solve_steady(fv, U, c.steady, monitor, update);
  } catch (const std::exception& e) {
    std::cerr << "\nerror: steady solve failed: " << e.what() << "\n";
    rc = 3;
  }
  if (tty) std::cout << "\n";
  const flow::Forces f = ctx.forces(U);
  set_force_outputs(reg, f);
  reg.set("Inner_Iter", res.iterations);
  hist.write_row(reg);  // final row carries the forces of the final state

  std::string forces = "tag,CL,CD,CMz,CL_Pressure,CL_Friction,CD_Pressure,CD_Friction\n";
  auto row = [&](const std::string& t, const flow::ForceCoefficients& k) {
    forces += fmt::format("{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", t, k.cl,
                          k.cd, k.cm, k.cl_pressure, k.cl_friction, k.cd_pressure, k.cd_friction);
  };
  row("total", f.total);
  for (const auto& [t, k] : f.by_tag) row(t, k);
  io::write_text_atomic(out / "forces.csv", forces);
  if (c.output.fields) {
    io::FieldSeriesWriter fields(out, fv.mesh(), ctx.wall_tags);
    std::vector<io::Field> surf;
    ctx.write_surface(U, out / "surface.csv", &surf, &fields.surface_faces());
    fields.write(fv.mesh(), res.iterations, 0.0, ctx.cell_fields(U), surf);
  } else {
    ctx.write_surface(U, out / "surface.csv");  // the wall distributions are always written
  }
  std::cout << fmt::format(
      "{} after {} iterations ({} factorizations, {} GMRES iterations, {} residuals): drop {:.3e}\n"
      "CL {:.6f}  CD {:.6f} (pressure {:.6f}, friction {:.6f})  CMz {:.6f}\n",
      res.converged ? "converged" : "NOT converged", res.iterations, res.factorizations,
      res.linear_iterations, res.residual_evaluations, res.relative_drop, f.total.cl, f.total.cd,
      f.total.cd_pressure, f.total.cd_friction, f.total.cm);
  if (rc == 0 && !res.converged) rc = 3;
  return rc;
}

}  // namespace

int cmd_run(const CommonOptions& o, const std::string& restart) {
  Case c = [&] {
    try {
      return load_case(o.case_file, o.overrides);
    } catch (const std::exception& e) {
      std::exit(report_input_error(e));
    }
  }();
  const std::filesystem::path out = o.out_dir.empty() ? std::filesystem::path("runs") / c.info.name
                                                      : std::filesystem::path(o.out_dir);
  try {
    std::filesystem::create_directories(out);
    std::ostringstream resolved;
    resolved << "# resolved configuration of " << o.case_file << " (bleedfoil "
             << bleedfoil_version() << ")\n"
             << toml::toml_formatter{c.config.resolved()} << "\n";
    io::write_text_atomic(out / "case.toml", resolved.str());
  } catch (const std::exception& e) {
    std::cerr << "error: " << out.string() << ": " << e.what() << "\n";
    return 3;
  }
  try {
    if (c.info.mode == "steady") return run_steady(c, out);
    return run_unsteady(c, out, restart);
  } catch (const core::ConfigError& e) {
    return report_input_error(e);
  } catch (const io::CheckpointError& e) {
    std::cerr << "error: " << e.what() << "\n";  // an unusable --restart file: input error
    return 2;
  } catch (const InitialFieldsError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace app
