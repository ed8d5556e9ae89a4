#pragma once
// Helper shared by the time-stepping unit tests: a FiniteVolume system on a given mesh from a
// [flow] + [bc.*] TOML snippet, with default numerics.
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

}  // namespace flow::ftest
