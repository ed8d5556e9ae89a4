#pragma once
/// The case runner: the one composition root that wires mesh, ALE, flow and outputs.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bleedfoil_version.hpp"
#include "mesh/generator.hpp"
#include "solver/app/case.hpp"
#include "solver/app/outputs.hpp"
#include "solver/io/xdmf.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/numerics/forces.hpp"

namespace app {

inline const char* bleedfoil_version() {
  return bleedfoil::git_describe;
}

/// Mesh, boundary conditions and finite-volume system of a case.
struct RunContext {
  RunContext(Case& c, const std::filesystem::path& out);
  Case& cs;
  std::filesystem::path out_dir;
  mesh::BuiltMesh built;
  std::vector<std::string> wall_tags;
  std::unique_ptr<flow::FiniteVolume> fv;

  /// SU2-named cell fields of state U.
  std::vector<io::Field> cell_fields(const Eigen::VectorXd& U) const;
  /// Wall surface CSV (tag, x, y, p, Cp, Cf, y+ per wall face); optionally the same data as
  /// surface fields in the order of a FieldSeriesWriter's surface faces.
  void write_surface(const Eigen::VectorXd& U, const std::filesystem::path& csv,
                     std::vector<io::Field>* surface_fields = nullptr,
                     const std::vector<int>* order = nullptr);
  flow::Forces forces(const Eigen::VectorXd& U);
};

void declare_force_outputs(OutputRegistry& reg, const std::vector<std::string>& wall_tags);
/// The history columns of the steady and unsteady modes (also printed by `list-outputs`).
void declare_steady_outputs(OutputRegistry& reg, int n_var,
                            const std::vector<std::string>& wall_tags);
/// Unsteady columns: probes (one "p[name]" column per probe), with a bleed channel the channel
/// columns, with the blended-plunge actuator its input and width, with a controller the setpoint.
void declare_unsteady_outputs(OutputRegistry& reg, int n_var,
                              const std::vector<std::string>& wall_tags,
                              const std::vector<std::string>& probe_names = {},
                              bool channel = false, bool actuator = false, bool controller = false);
void set_force_outputs(OutputRegistry& reg, const flow::Forces& f);

/// Unsteady mode (BDF time stepping), see run_unsteady.cpp.
int run_unsteady(Case& c, const std::filesystem::path& out, const std::string& restart);

}  // namespace app
