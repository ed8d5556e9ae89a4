#include "solver/app/case.hpp"

#include <iostream>

#include "mesh/generator.hpp"

namespace app {

namespace {

CaseInfo parse_case_info(core::Section s) {
  CaseInfo c;
  c.name = s.string("name", std::nullopt, "Case name (used for default output directories)");
  c.description = s.string("description", "", "Free-text description of the case");
  c.mode = s.choice("mode", {"steady", "unsteady"}, std::nullopt,
                    "Regime: steady (pseudo-transient Newton-Krylov to convergence) or unsteady "
                    "(implicit time stepping, optionally on a moving mesh)");
  s.finish();
  return c;
}

OutputOptions parse_output(core::Section s) {
  OutputOptions o;
  o.screen_every = static_cast<int>(
      s.integer("screen_every", 1, core::Range::at_least(1),
                "Progress line every N iterations or steps when the output is not a terminal"));
  o.fields = s.boolean(
      "fields", true,
      "Write flow fields (HDF5 + XDMF) and wall surfaces (a steady run writes surface.csv "
      "either way)");
  o.fields_every =
      static_cast<int>(s.integer("fields_every", 0, core::Range::at_least(0),
                                 "Field output every N steps (0: only the final state)"));
  o.checkpoint_every = static_cast<int>(s.integer("checkpoint_every", 50, core::Range::at_least(1),
                                                  "Checkpoint every N time steps (unsteady)"));
  o.newton_log =
      s.boolean("newton_log", false,
                "Write newton.csv: every Newton iterate of every time step (time, "
                "iteration, CFL, rms[Rho], drop, GMRES iterations, refactorization, "
                "relaxation, failed attempts, wall time, GMRES forcing term, density rows of the "
                "final linear residual over rms[Rho], the same two for GMRES's first pass, what "
                "the density check did, its nonlinear remainder); unsteady");
  s.finish();
  return o;
}

flow::ForceReference parse_forces(core::Section s) {
  flow::ForceReference r;
  r.chord = s.number("reference_length", 1.0, core::Range::positive(),
                     "Reference length of the force and moment coefficients (chords)");
  const auto mc = s.numbers("moment_center", std::vector<double>{0.25, 0.0}, core::Range::any(),
                            "Moment reference point [x, y] (chords); CM is positive nose-up", 2);
  r.moment_center = mesh::Vec2(mc[0], mc[1]);
  s.finish();
  return r;
}

}  // namespace

core::ConfigError convert_control_error(const core::Config& cfg, const control::ConfigError& e) {
  core::SourcePos pos = cfg.source_of(e.key_path(), nullptr);
  if (pos.line == 0 && e.where().begin.line > 0) {
    pos.line = static_cast<int>(e.where().begin.line);
    pos.col = static_cast<int>(e.where().begin.column);
  }
  return core::ConfigError(pos, e.key_path(), e.problem(), e.allowed());
}

std::vector<std::string> mesh_tag_names(const mesh::MeshConfig& cfg) {
  if (cfg.body == "file") return mesh::build_mesh(cfg).tags;
  static const std::vector<std::string> structured{"rectangle", "box", "flat_plate"};
  if (std::find(structured.begin(), structured.end(), cfg.body) != structured.end()) {
    // The tags of a structured mesh do not depend on its cell counts: build it with one cell
    // per count (a mesh of up to max_structured_cells would take seconds and gigabytes).
    mesh::MeshConfig one = cfg;
    one.level = 1;
    one.structured.nx = one.structured.ny = one.structured.upstream_cells = 1;
    return mesh::build_mesh(one).tags;
  }
  std::vector<std::string> t{"wall"};
  if (cfg.channel.enabled &&
      (cfg.body == "naca" || cfg.body == "naca0012_tmr" || cfg.body == "points")) {
    t.push_back("channel_fore");
    t.push_back("channel_aft");
    if (cfg.channel.plug) t.push_back("channel_plug");
  }
  if (cfg.farfield == "circle") {
    t.push_back("farfield");
  } else {
    for (const char* n : {"bottom", "outlet", "top", "inlet"}) t.push_back(n);
  }
  return t;
}

Case load_case(const std::string& file, const std::vector<std::string>& overrides) {
  core::Config cfg = core::Config::load(file);
  for (const auto& o : overrides) cfg.set_override(o);
  return parse_case(std::move(cfg));
}

Case parse_case(core::Config config) {
  Case c{std::move(config), {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  core::Section root = c.config.root();
  c.info = parse_case_info(root.sub("case", "Case identity and regime"));
  core::Section mesh_section =
      root.sub("mesh", "Mesh: body, bleed channel, boundary layers, far field, level");
  c.mesh = mesh::parse_mesh_config(mesh_section);
  try {
    c.mesh_tags = mesh_tag_names(c.mesh);
  } catch (const std::exception& e) {
    throw core::ConfigError(mesh_section.pos("file"), "mesh", e.what());
  }
  c.flow = flow::parse_flow_config(
      root.sub("flow", "Flow model and freestream (non-dimensional: chord, rho_inf, |u_inf| = 1)"));
  c.numerics = flow::parse_numerics_config(root.sub("numerics", "Spatial discretisation"));
  // Validate [bc] now (the conditions are rebuilt when the solver is set up).
  const auto bcs = flow::parse_boundary_conditions(
      root.sub("bc", "Boundary conditions, one table per mesh boundary tag"), c.mesh_tags, c.flow);
  if (c.info.mode != "steady")
    for (std::size_t t = 0; t < bcs.size(); ++t)
      if (bcs[t] && bcs[t]->uses_lift_coefficient())
        throw core::ConfigError(root.pos("bc"), "bc." + c.mesh_tags[t] + ".point_vortex",
                                "the point-vortex far field takes the lift of the current "
                                "steady iterate; unsteady runs do not feed it",
                                "false in unsteady mode");
  if (c.info.mode == "steady") {
    c.steady = flow::SteadyOptions::parse(
        root.sub("steady", "Steady solver: pseudo-transient Newton-Krylov"));
    core::Section in = root.sub("initial", "Initial flow (default: the freestream)");
    c.steady_initial_fields = in.file(
        "fields", "", true,
        "steady mode: field file (flow_NNNNNN.h5, beside its flow_topology.h5) of an earlier "
        "run on this case's mesh to start from, e.g. a smaller angle of attack (relative to this "
        "file); empty: the freestream");
    in.finish();
  } else {
    c.time = flow::TimeOptions::parse(root.sub("time", "Time integration (unsteady mode)"));
    c.motion = ale::parse_motion_config(
        root.sub("motion", "Mesh motion (unsteady mode; type is required)"));
    c.probes = flow::ProbeConfig::parse(
        root.sub("probes", "Point probes (unsteady mode); the first is the controller's sensor"));
    if (root.has("control")) {
      // The controller parses its own section (control/ depends on nothing of ours); sub()
      // refuses a [control] that is not a table (the controller would read it as absent).
      (void)root.sub("control", "Controller (PCAC, PCACi, PI)");
      toml::table resolved;
      std::vector<control::KeyDoc> docs;
      try {
        c.controller = control::parse_controller_config(root.raw()->get("control")->as_table(),
                                                        resolved, &docs);
      } catch (const control::ConfigError& e) {
        throw convert_control_error(c.config, e);
      }
      for (const auto& d : docs)
        core::KeyRegistry::global().record({d.path, d.type, d.def, d.allowed, d.doc});
      root.adopt("control", resolved, "Controller (PCAC, PCACi, PI)");
      if (c.motion.type != "blended_plunge")
        root.fail("control",
                  "the controller drives the bleed channel: it needs motion.type = "
                  "\"blended_plunge\", not \"" +
                      c.motion.type + "\"",
                  "motion.type = \"blended_plunge\" with [control]");
      const auto* type = resolved["type"].as_string();
      const bool feedback = !type || type->get() != "schedule";
      if (feedback && !root.has("setpoint"))
        root.fail("setpoint",
                  "a [control] case needs a [setpoint] table (what the sensor pressure should be)",
                  "[setpoint] with kind and reference");
    }
    if (root.has("setpoint")) {
      if (!c.controller)
        root.fail("setpoint", "only with a [control] section",
                  "remove [setpoint] or add [control]");
      c.setpoint = SetpointConfig::parse(
          root.sub("setpoint", "Setpoint commands of the closed loop (with [control])"));
    }
    c.initial = InitialConfig::parse(
        root.sub("initial", "Initial flow of an unsteady run (default: the freestream)"));
  }
  c.forces = parse_forces(root.sub("forces", "Force and moment reference"));
  c.output = parse_output(root.sub("output", "Output cadences"));
  root.finish();
  return c;
}

std::vector<std::unique_ptr<flow::BoundaryCondition>> Case::make_bcs(
    const std::vector<std::string>& tags) {
  return flow::parse_boundary_conditions(config.root().sub("bc", "Boundary conditions"), tags,
                                         flow);
}

int report_input_error(const std::exception& e) {
  std::cerr << "error: " << e.what() << "\n";
  return 2;
}

}  // namespace app
