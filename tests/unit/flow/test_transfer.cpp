// Mesh-to-mesh transfer of a flow state (solver/numerics/transfer.hpp): exact for linear
// primitive fields wherever the source reconstruction is exact, the identity on the same mesh,
// nearest-cell values for target centroids outside the source mesh, size checks.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mesh/structured.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/numerics/probe.hpp"
#include "solver/numerics/transfer.hpp"

namespace {

flow::FlowConfig make_flow(const std::string& physics) {
  core::Config cfg = core::Config::parse(
      "[flow]\nphysics = \"" + physics + "\"\nmach = 0.2\nreynolds = 1e5\nalpha_deg = 3\n",
      "test.toml");
  return flow::parse_flow_config(cfg.root().sub("flow", "flow"));
}

std::unique_ptr<flow::FiniteVolume> make_fv(const mesh::Mesh2D& m, const flow::FlowConfig& f) {
  core::Config cfg = core::Config::parse("[numerics]\ngradient = \"least_squares\"\n", "t.toml");
  std::vector<std::unique_ptr<flow::BoundaryCondition>> bcs;
  for (int t = 0; t < m.n_tags(); ++t) {
    bcs.push_back(flow::make_boundary_condition("type = \"farfield\"", f));
  }
  return std::make_unique<flow::FiniteVolume>(
      m, f, flow::parse_numerics_config(cfg.root().sub("numerics", "numerics")), std::move(bcs));
}

/// A linear primitive field around the freestream (nu_tilde too for RANS).
void linear_field(double x, double y, double p_inf, int nv, double* W) {
  W[0] = 1.0 + 0.05 * x - 0.03 * y;
  W[1] = 0.9 - 0.2 * x + 0.1 * y;
  W[2] = 0.05 + 0.07 * x + 0.15 * y;
  W[3] = p_inf * (1.0 + 0.01 * x + 0.02 * y);
  if (nv == 5) W[4] = 1e-4 * (3.0 + x - 2.0 * y);
}

Eigen::VectorXd sample(const flow::FiniteVolume& fv) {
  const auto& m = fv.mesh();
  const int nv = fv.n_var();
  Eigen::VectorXd W(fv.n_unknowns()), U;
  for (int c = 0; c < m.n_cells(); ++c)
    linear_field(m.cell_centroid[c][0], m.cell_centroid[c][1], fv.flow_config().freestream.p, nv,
                 W.data() + c * nv);
  fv.to_conservative_field(W, U);
  return U;
}

bool touches_boundary(const mesh::Mesh2D& m, int c) {
  for (int k = m.cell_offsets[c]; k < m.cell_offsets[c + 1]; ++k)
    if (m.faces[m.cell_faces[k]].neighbour < 0) return true;
  return false;
}

// Target centroids inside interior source cells (whose least-squares stencils hold cell values
// only) get the linear field to round-off; the far-field state is not the linear field, so the
// boundary cells of the source are not exact, which shows that the gradient is used (the cell
// value alone would be off by O(h) everywhere).
TEST(TransferState, ExactForLinearFieldsFromInteriorSourceCells) {
  for (const std::string physics : {"euler", "rans_sa"}) {
    const mesh::Mesh2D src_mesh = mesh::box(1.0, 14, mesh::CellPattern::mixed, 0.2);
    const mesh::Mesh2D dst_mesh = mesh::box(1.0, 23, mesh::CellPattern::quads, 0.1);
    const flow::FlowConfig f = make_flow(physics);
    auto src = make_fv(src_mesh, f);
    auto dst = make_fv(dst_mesh, f);
    const Eigen::VectorXd Us = sample(*src);
    const Eigen::VectorXd Ue = sample(*dst);  // the exact field on the target
    flow::TransferReport rep;
    const Eigen::VectorXd Ut = flow::transfer_state(*src, Us, *dst, &rep);
    ASSERT_EQ(Ut.size(), dst->n_unknowns());
    EXPECT_EQ(rep.cells, dst_mesh.n_cells());
    EXPECT_EQ(rep.outside, 0);
    flow::CellLocator locate(src_mesh);
    const int nv = dst->n_var();
    int exact = 0;
    double worst = 0.0;
    for (int i = 0; i < dst_mesh.n_cells(); ++i) {
      const int c = locate.find(dst_mesh.cell_centroid[i]);
      ASSERT_GE(c, 0);
      if (touches_boundary(src_mesh, c)) continue;
      ++exact;
      for (int k = 0; k < nv; ++k)
        worst = std::max(worst, std::abs(Ut[i * nv + k] - Ue[i * nv + k]) /
                                    std::max(1e-4, std::abs(Ue[i * nv + k])));
    }
    EXPECT_GT(exact, dst_mesh.n_cells() / 2) << physics;
    EXPECT_LT(worst, 1e-11) << physics;
  }
}

// On its own mesh the transfer samples each cell at its centroid: the state comes back to
// round-off of the primitive/conservative round trip.
TEST(TransferState, IdentityOnTheSameMesh) {
  const mesh::Mesh2D m = mesh::box(1.0, 9, mesh::CellPattern::mixed, 0.25);
  const flow::FlowConfig f = make_flow("rans_sa");
  auto fv = make_fv(m, f);
  const Eigen::VectorXd U = sample(*fv);
  const Eigen::VectorXd V = flow::transfer_state(*fv, U, *fv);
  EXPECT_LT((V - U).cwiseAbs().maxCoeff(), 1e-13 * U.cwiseAbs().maxCoeff());
}

// A target larger than the source: its centroids beyond the source take the nearest source
// cell's value, and the report counts them and gives the largest gap.
TEST(TransferState, OutsideCentroidsTakeTheNearestSourceCell) {
  const mesh::Mesh2D src_mesh = mesh::box(1.0, 10, mesh::CellPattern::quads);
  const mesh::Mesh2D dst_mesh = mesh::box(1.3, 13, mesh::CellPattern::quads);
  const flow::FlowConfig f = make_flow("euler");
  auto src = make_fv(src_mesh, f);
  auto dst = make_fv(dst_mesh, f);
  const Eigen::VectorXd Us = sample(*src);
  flow::TransferReport rep;
  const Eigen::VectorXd Ut = flow::transfer_state(*src, Us, *dst, &rep);
  int outside = 0;
  double gap = 0.0;
  for (int i = 0; i < dst_mesh.n_cells(); ++i) {
    const mesh::Vec2& x = dst_mesh.cell_centroid[i];
    if (std::abs(x[0]) <= 1.0 + 1e-9 && std::abs(x[1]) <= 1.0 + 1e-9) continue;  // closed
    ++outside;
    int best = 0;
    for (int c = 1; c < src_mesh.n_cells(); ++c)
      if ((src_mesh.cell_centroid[c] - x).norm() < (src_mesh.cell_centroid[best] - x).norm())
        best = c;
    gap = std::max(gap, (src_mesh.cell_centroid[best] - x).norm());
    for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(Ut[i * 4 + k], Us[best * 4 + k]) << "cell " << i;
  }
  EXPECT_GT(outside, 0);
  EXPECT_EQ(rep.outside, outside);
  EXPECT_NEAR(rep.max_outside_gap, gap, 1e-14);
  EXPECT_GE(rep.max_outside_cell, 0);
}

TEST(TransferState, RefusesMismatchedSizes) {
  const mesh::Mesh2D m = mesh::box(1.0, 4);
  auto euler = make_fv(m, make_flow("euler"));
  auto rans = make_fv(m, make_flow("rans_sa"));
  const Eigen::VectorXd U = sample(*euler);
  EXPECT_THROW(flow::transfer_state(*euler, U, *rans), std::invalid_argument);
  EXPECT_THROW(flow::transfer_state(*euler, U.head(U.size() - 4), *euler), std::invalid_argument);
}

}  // namespace
