#pragma once
// Helpers shared by the time-stepping unit tests: a FiniteVolume system on a given mesh from a
// [flow] + [bc.*] TOML snippet, with default numerics; the laminar far-field box case; a
// freestream with a smooth bump; the moving laminar box of the restart and predictor tests.
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <string>

#include "ale/motion.hpp"
#include "mesh/mesh2d.hpp"
#include "mesh/structured.hpp"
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

/// The laminar box case on a 10x10 mixed mesh (perturbed 0.2) and its initial node positions.
struct MovingBox {
  mesh::Mesh2D mesh;
  std::unique_ptr<FiniteVolume> fv;
  std::vector<mesh::Vec2> x0;
};
inline std::unique_ptr<MovingBox> make_moving_box() {
  auto s = std::make_unique<MovingBox>();
  s->mesh = mesh::box(1.0, 10, mesh::CellPattern::mixed, 0.2);
  s->fv = make_laminar_box_case(s->mesh);
  s->x0 = s->mesh.nodes;
  return s;
}
/// A non-rigid analytic wave moving every node of `s` (amplitude 0.03).
inline std::function<void(double, std::vector<mesh::Vec2>&)> wave_motion(const MovingBox& s) {
  static const ale::AnalyticWave wave{0.03, 1.0, 2.0 * M_PI, mesh::Vec2(1.0, 0.7)};
  return [&s](double t, std::vector<mesh::Vec2>& x) { wave.positions(t, s.x0, x); };
}
/// Bitwise equality of two vectors.
inline bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace flow::ftest
