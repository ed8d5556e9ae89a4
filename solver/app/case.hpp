#pragma once
/// The case file as a whole: loads the TOML, applies --set overrides, and lets every module
/// parse its own section. The one place that knows which sections exist.
///
/// Sections: [case] (name, mode), [mesh], [flow], [numerics], [bc.<tag>] (one per mesh tag),
/// [steady] (mode = "steady") or [time] + [motion] (+ [probes], [initial], [control] +
/// [setpoint]) (mode = "unsteady"), [forces],
/// [output].
#include <memory>
#include <string>
#include <vector>

#include "ale/motion_config.hpp"
#include "control/controller.hpp"
#include "mesh/mesh_config.hpp"
#include "solver/app/closed_loop.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/flow_config.hpp"
#include "solver/numerics/forces.hpp"
#include "solver/numerics/probe.hpp"
#include "solver/time/bdf.hpp"
#include "solver/time/steady.hpp"

namespace app {

/// [case] section: what the run is called and which regime it is in.
struct CaseInfo {
  std::string name;         ///< used for default output directories
  std::string description;  ///< free text
  std::string mode;         ///< "steady" | "unsteady" (required)
};

/// [output] section.
struct OutputOptions {
  int screen_every = 1;       ///< print a progress line every N iterations/steps (non-terminal)
  int fields_every = 0;       ///< field output every N steps (0: only at the end)
  bool fields = true;         ///< write fields (HDF5 + XDMF) at all
  int checkpoint_every = 50;  ///< checkpoint every N steps (unsteady)
  bool newton_log = false;    ///< newton.csv: every Newton iterate of every step (unsteady)
};

/// A loaded, validated case. Parsing fills config.resolved() with every default.
struct Case {
  core::Config config;
  CaseInfo info;
  mesh::MeshConfig mesh;
  std::vector<std::string> mesh_tags;  ///< boundary tags the mesh will have
  flow::FlowConfig flow;
  flow::NumericsConfig numerics;
  /// Boundary conditions are rebuilt from this table when the solver is set up (they are
  /// owned by the FiniteVolume); parsing them here validates the [bc] section.
  flow::SteadyOptions steady;
  flow::TimeOptions time;
  ale::MotionConfig motion;                             ///< unsteady only
  std::optional<control::ControllerConfig> controller;  ///< [control], unsteady only
  flow::ProbeConfig probes;  ///< [probes], unsteady only (empty: the default sensor)
  /// [setpoint], required with a feedback [control] (not with type = "schedule").
  std::optional<SetpointConfig> setpoint;
  InitialConfig initial;  ///< [initial], unsteady only (empty: start from the freestream)
  /// [initial] fields, steady only: a field file (flow_NNNNNN.h5) of an earlier run on the same
  /// mesh to start from (e.g. another angle of attack); empty: the freestream.
  std::filesystem::path steady_initial_fields;
  flow::ForceReference forces;
  OutputOptions output;
  /// Builds the boundary conditions indexed by `tags` (the mesh's tag order).
  std::vector<std::unique_ptr<flow::BoundaryCondition>> make_bcs(
      const std::vector<std::string>& tags);
};

/// Load `file`, apply `overrides` (key.path=value), parse and validate every section.
/// Throws core::ConfigError on any problem.
Case load_case(const std::string& file, const std::vector<std::string>& overrides);
/// Parse and validate an already loaded configuration.
Case parse_case(core::Config config);

/// Boundary tags of the mesh a configuration describes, without generating body-fitted meshes
/// (an imported mesh is read; a structured mesh is built with one cell per count, as its tags do
/// not depend on the counts).
std::vector<std::string> mesh_tag_names(const mesh::MeshConfig& cfg);

/// Parse the documentation examples (every branch of every section) and return the key docs
/// recorded on the way: the source of docs/config.md.
std::vector<core::KeyDoc> collect_key_docs();

/// A control-module configuration error as the standard FILE:LINE:COL message.
core::ConfigError convert_control_error(const core::Config& cfg, const control::ConfigError& e);

/// Print a ConfigError (or other exception) the standard way and return exit code 2.
int report_input_error(const std::exception& e);

}  // namespace app
