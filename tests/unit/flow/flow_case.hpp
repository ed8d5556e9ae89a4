#pragma once
// Helpers shared by the time-stepping unit tests: a FiniteVolume system on a given mesh from a
// [flow] + [bc.*] TOML snippet, with default numerics; the laminar far-field box case; a
// freestream with a smooth bump.
#include <cmath>
#include <memory>
#include <string>

#include "mesh/mesh2d.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/numerics/flow_config.hpp"

namespace flow::ftest {

/// The system on `mesh` (which must outlive it) for the sections in `toml`.
inline std::unique_ptr<FiniteVolume> make_finite_volume(const mesh::Mesh2D& mesh,
                                                        const std::string& toml) {
  core::Config cfg = core::Config::parse(toml, "t.toml");
  auto root = cfg.root();
  FlowConfig f = parse_flow_config(root.sub("flow", ""));
  auto bcs = parse_boundary_conditions(root.sub("bc", ""), mesh.tags, f);
  return std::make_unique<FiniteVolume>(mesh, f, NumericsConfig{}, std::move(bcs));
}

/// Laminar flow (M 0.2, Re 200, alpha 10 deg) with far field all round, for box meshes.
inline std::unique_ptr<FiniteVolume> make_laminar_box_case(const mesh::Mesh2D& mesh) {
  return make_finite_volume(
      mesh,
      "[flow]\nphysics = \"laminar\"\nmach = 0.2\nreynolds = 200\nalpha_deg = 10\n"
      "[bc.farfield]\ntype = \"farfield\"\n");
}

/// The freestream with every conserved variable scaled by 1 + amplitude exp(-20 |x - (0.5,
/// 0.5)|^2), so that a time step has work to do.
inline Eigen::VectorXd bumped_freestream(const FiniteVolume& fv, const mesh::Mesh2D& mesh,
                                         double amplitude) {
  Eigen::VectorXd U = fv.freestream_field();
  const int nv = fv.n_var();
  for (int i = 0; i < mesh.n_cells(); ++i) {
    const mesh::Vec2 c = mesh.cell_centroid[i];
    const double b = 1.0 + amplitude * std::exp(-20.0 * (c - mesh::Vec2(0.5, 0.5)).squaredNorm());
    for (int k = 0; k < nv; ++k) U[i * nv + k] *= b;
  }
  return U;
}

}  // namespace flow::ftest
