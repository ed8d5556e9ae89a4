// Least-squares gradients: exact for linear fields on triangles, quads, mixed and perturbed
// meshes (both weightings, vertex and face stencils), boundary faces included through their
// face-centroid values; the vertex stencil's cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <vector>

#include "mesh/structured.hpp"
#include "solver/numerics/gradient.hpp"

namespace {

using mesh::CellPattern;

struct GradCase {
  CellPattern pattern;
  double perturbation;
  flow::GradientKind kind;
  flow::GradientStencil stencil = flow::GradientStencil::vertex;
};

/// The 9 x 7 rectangle [-0.3, 1.7] x [0.2, 1.1] of the case's pattern, perturbation, and a
/// geometric stretching 1.3 in y.
mesh::Mesh2D test_rectangle(const GradCase& gc) {
  mesh::RectangleSpec spec;
  spec.x0 = -0.3;
  spec.x1 = 1.7;
  spec.y0 = 0.2;
  spec.y1 = 1.1;
  spec.nx = 9;
  spec.ny = 7;
  spec.pattern = gc.pattern;
  spec.perturbation = gc.perturbation;
  spec.stretch_y = {mesh::StretchKind::geometric, 1.3};
  return mesh::rectangle(spec);
}

class LinearGradient : public ::testing::TestWithParam<GradCase> {};

TEST_P(LinearGradient, ExactForLinearFields) {
  const GradCase gc = GetParam();
  const mesh::Mesh2D m = test_rectangle(gc);
  flow::LeastSquaresGradient lsq;
  lsq.build(m, gc.kind, gc.stencil);
  // Two fields: q0 = 2 + 3x - 5y, q1 = -1 + 0.25x + 7y (large offsets test cancellation).
  const int K = 2;
  const auto f = [](const mesh::Vec2& x, int k) {
    return k == 0 ? 2.0 + 3.0 * x[0] - 5.0 * x[1] : -1000.0 + 0.25 * x[0] + 7.0 * x[1];
  };
  std::vector<double> qc(m.n_cells() * K), qb((m.n_faces() - m.n_interior_faces) * K);
  for (int c = 0; c < m.n_cells(); ++c)
    for (int k = 0; k < K; ++k) qc[c * K + k] = f(m.cell_centroid[c], k);
  for (int fi = m.n_interior_faces; fi < m.n_faces(); ++fi)
    for (int k = 0; k < K; ++k) qb[(fi - m.n_interior_faces) * K + k] = f(m.face_centroid[fi], k);
  std::vector<mesh::Vec2> g(m.n_cells() * K);
  lsq.compute(m, K, qc.data(), qb.data(), g.data());
  for (int c = 0; c < m.n_cells(); ++c) {
    EXPECT_NEAR(g[c * K][0], 3.0, 1e-12) << "cell " << c;
    EXPECT_NEAR(g[c * K][1], -5.0, 1e-12) << "cell " << c;
    EXPECT_NEAR(g[c * K + 1][0], 0.25, 1e-10) << "cell " << c;  // |q1| ~ 1e3: 1e-13 relative
    EXPECT_NEAR(g[c * K + 1][1], 7.0, 1e-10) << "cell " << c;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, LinearGradient,
    ::testing::Values(
        GradCase{CellPattern::triangles, 0.0, flow::GradientKind::weighted_least_squares},
        GradCase{CellPattern::quads, 0.0, flow::GradientKind::weighted_least_squares},
        GradCase{CellPattern::mixed, 0.0, flow::GradientKind::least_squares},
        GradCase{CellPattern::triangles, 0.25, flow::GradientKind::least_squares},
        GradCase{CellPattern::quads, 0.25, flow::GradientKind::weighted_least_squares},
        GradCase{CellPattern::mixed, 0.25, flow::GradientKind::weighted_least_squares},
        GradCase{CellPattern::triangles, 0.25, flow::GradientKind::weighted_least_squares,
                 flow::GradientStencil::face},
        GradCase{CellPattern::mixed, 0.25, flow::GradientKind::least_squares,
                 flow::GradientStencil::face}));

TEST(LinearGradient, VertexStencilCells) {
  // The extended cells of every cell are exactly the cells that share a node with it and are
  // neither the cell nor a face neighbour (brute force over all cells); the face stencil and
  // the Green-Gauss quadrilaterals of the hybrid kind have none; the stencil follows the
  // topology when the same object is rebuilt for another mesh; and the hybrid kind's
  // least-squares triangles are exact for a linear field on a perturbed mixed mesh.
  mesh::RectangleSpec spec;
  spec.nx = spec.ny = 6;
  spec.perturbation = 0.2;
  spec.pattern = CellPattern::mixed;
  const mesh::Mesh2D m = mesh::rectangle(spec);
  flow::LeastSquaresGradient g;
  g.build(m, flow::GradientKind::weighted_least_squares);
  const auto& off = g.extended_offsets();
  ASSERT_EQ(static_cast<int>(off.size()), m.n_cells() + 1);
  const auto nodes_of = [&](int c) {
    return std::set<int>(m.cell_nodes.begin() + m.cell_offsets[c],
                         m.cell_nodes.begin() + m.cell_offsets[c + 1]);
  };
  int total = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    std::set<int> face_nb;
    for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
      const mesh::Face& fc = m.faces[m.cell_faces[s]];
      if (fc.neighbour >= 0) face_nb.insert(fc.owner == c ? fc.neighbour : fc.owner);
    }
    std::vector<int> expected;
    const std::set<int> nc = nodes_of(c);
    for (int j = 0; j < m.n_cells(); ++j) {
      if (j == c || face_nb.count(j)) continue;
      const std::set<int> nj = nodes_of(j);
      if (std::any_of(nj.begin(), nj.end(), [&](int v) { return nc.count(v) > 0; }))
        expected.push_back(j);
    }
    const std::vector<int> got(g.extended_cells().begin() + off[c],
                               g.extended_cells().begin() + off[c + 1]);
    EXPECT_EQ(got, expected) << "cell " << c;
    total += static_cast<int>(got.size());
  }
  EXPECT_GT(total, m.n_cells());
  g.build(m, flow::GradientKind::weighted_least_squares, flow::GradientStencil::face);
  EXPECT_TRUE(g.extended_cells().empty());

  g.build(m, flow::GradientKind::hybrid);
  std::vector<double> qc(m.n_cells()), qb(m.n_faces() - m.n_interior_faces);
  for (int c = 0; c < m.n_cells(); ++c)
    qc[c] = 2.0 + 3.0 * m.cell_centroid[c][0] - 5.0 * m.cell_centroid[c][1];
  for (int f = m.n_interior_faces; f < m.n_faces(); ++f)
    qb[f - m.n_interior_faces] = 2.0 + 3.0 * m.face_centroid[f][0] - 5.0 * m.face_centroid[f][1];
  std::vector<mesh::Vec2> gr(m.n_cells());
  g.compute(m, 1, qc.data(), qb.data(), gr.data());
  int triangles = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    if (m.cell_offsets[c + 1] - m.cell_offsets[c] == 4) {
      EXPECT_EQ(g.extended_offsets()[c + 1], g.extended_offsets()[c]) << "quad " << c;
      continue;
    }
    ++triangles;
    EXPECT_LT((gr[c] - mesh::Vec2(3.0, -5.0)).norm(), 1e-11) << "triangle " << c;
  }
  EXPECT_GT(triangles, 10);

  spec.pattern = CellPattern::quads;
  spec.perturbation = 0.0;
  const mesh::Mesh2D quads = mesh::rectangle(spec);
  g.build(quads, flow::GradientKind::hybrid);
  EXPECT_TRUE(g.extended_cells().empty());
  g.build(quads, flow::GradientKind::least_squares);
  EXPECT_EQ(static_cast<int>(g.extended_offsets().size()), quads.n_cells() + 1);
  EXPECT_EQ(g.extended_offsets()[1] - g.extended_offsets()[0], 1);  // the corner cell's diagonal
}

TEST(LinearGradient, WeightingsDifferForQuadraticFields) {
  // Not a tautology check: the two weightings give different (inexact) gradients for a
  // quadratic field on a stretched perturbed mesh, and both approach the exact value.
  mesh::RectangleSpec spec;
  spec.nx = spec.ny = 8;
  spec.perturbation = 0.2;
  spec.pattern = CellPattern::triangles;
  spec.stretch_x = {mesh::StretchKind::geometric, 1.4};
  const mesh::Mesh2D m = mesh::rectangle(spec);
  flow::LeastSquaresGradient a, b;
  a.build(m, flow::GradientKind::weighted_least_squares);
  b.build(m, flow::GradientKind::least_squares);
  std::vector<double> qc(m.n_cells()), qb(m.n_faces() - m.n_interior_faces);
  for (int c = 0; c < m.n_cells(); ++c) qc[c] = m.cell_centroid[c].squaredNorm();
  for (int f = m.n_interior_faces; f < m.n_faces(); ++f)
    qb[f - m.n_interior_faces] = m.face_centroid[f].squaredNorm();
  std::vector<mesh::Vec2> ga(m.n_cells()), gb(m.n_cells());
  a.compute(m, 1, qc.data(), qb.data(), ga.data());
  b.compute(m, 1, qc.data(), qb.data(), gb.data());
  double diff = 0.0;
  for (int c = 0; c < m.n_cells(); ++c) {
    diff = std::max(diff, (ga[c] - gb[c]).norm());
    EXPECT_LT((ga[c] - 2.0 * m.cell_centroid[c]).norm(), 0.5) << c;
  }
  EXPECT_GT(diff, 1e-6);
}

}  // namespace

namespace {

/// Max |grad q - (3, -5)| over the cells of a rectangle mesh for q = 2 + 3x - 5y.
double green_gauss_linear_error(mesh::CellPattern pattern, int n, double stretch,
                                flow::GradientKind kind = flow::GradientKind::green_gauss) {
  mesh::RectangleSpec spec;
  spec.x1 = 2.0;
  spec.nx = 2 * n;
  spec.ny = n;
  spec.pattern = pattern;
  spec.stretch_y = {mesh::StretchKind::geometric, stretch};
  const mesh::Mesh2D m = mesh::rectangle(spec);
  flow::LeastSquaresGradient gg;
  gg.build(m, kind);
  const auto f = [](const mesh::Vec2& x) { return 2.0 + 3.0 * x[0] - 5.0 * x[1]; };
  std::vector<double> qc(m.n_cells()), qb(m.n_faces() - m.n_interior_faces);
  for (int c = 0; c < m.n_cells(); ++c) qc[c] = f(m.cell_centroid[c]);
  for (int fi = m.n_interior_faces; fi < m.n_faces(); ++fi)
    qb[fi - m.n_interior_faces] = f(m.face_centroid[fi]);
  std::vector<mesh::Vec2> g(m.n_cells());
  gg.compute(m, 1, qc.data(), qb.data(), g.data());
  double err = 0.0;
  for (int c = 0; c < m.n_cells(); ++c) err = std::max(err, (g[c] - mesh::Vec2(3.0, -5.0)).norm());
  return err;
}

}  // namespace

TEST(GreenGaussGradient, ExactForLinearFieldsOnStretchedRectangles) {
  // On a tensor-product quad mesh every face centroid lies on the segment joining the two cell
  // centroids, so the distance-weighted face value of a linear field is exact and so is the
  // Green-Gauss sum (boundary values are given at the face centroids).
  EXPECT_LT(green_gauss_linear_error(CellPattern::quads, 6, 1.3), 1e-11);
}

TEST(GreenGaussGradient, InexactButConsistentOnTriangles) {
  // On triangles the face centroid is off the centroid-to-centroid segment: the gradient of a
  // linear field is not exact (unlike least squares, see LinearGradient), but on a uniform mesh
  // family the error is a geometric defect that does not grow under refinement. (On stretched
  // triangles it does grow with the aspect ratio: least squares is the better choice there; the
  // airfoil meshes have quadrilateral wall layers and near-isotropic triangles.)
  const double e8 = green_gauss_linear_error(CellPattern::triangles, 8, 1.0);
  const double e16 = green_gauss_linear_error(CellPattern::triangles, 16, 1.0);
  std::printf("Green-Gauss linear-field error on triangles: %.3g (n = 8), %.3g (n = 16)\n", e8,
              e16);
  EXPECT_GT(e8, 1e-6);  // really inexact: the test sees the difference from least squares
  EXPECT_LT(e16, 1.05 * e8);
  EXPECT_LT(e16, 0.5 * std::hypot(3.0, 5.0));
}

TEST(GreenGaussGradient, HybridIsGreenGaussOnQuadsAndLeastSquaresOnTriangles) {
  // Hybrid: Green-Gauss on the quads (exact on a tensor grid), weighted least squares on the
  // triangles (exact for linear fields on any mesh): exact on both stretched meshes, while pure
  // Green-Gauss is not on the triangles.
  using flow::GradientKind;
  EXPECT_LT(green_gauss_linear_error(CellPattern::quads, 8, 1.3, GradientKind::hybrid), 1e-11);
  EXPECT_LT(green_gauss_linear_error(CellPattern::triangles, 8, 1.3, GradientKind::hybrid), 1e-11);
  EXPECT_GT(green_gauss_linear_error(CellPattern::triangles, 8, 1.3, GradientKind::green_gauss),
            1e-3);
}

// ---------------------------------------------------------------------------------------------
// Quadratic boundary-face gradients (numerics.boundary_gradient = "quadratic"): with cell
// averages of a quadratic field in the cells and its point values at the boundary-face
// centroids, the fit reproduces the field, so the gradient at every boundary-face centroid and
// at the centroid of every boundary cell is exact to round-off. The two-point form the solver
// uses by default is not (its error is O(h) there), which the second check shows.
namespace {

/// Cell average of q over a cell: fan triangles with the edge-midpoint rule (exact for
/// quadratics).
template <class Q>
double cell_average(const mesh::Mesh2D& m, int c, Q&& q) {
  const int o = m.cell_offsets[c], nn = m.cell_offsets[c + 1] - o;
  const mesh::Vec2& p0 = m.nodes[m.cell_nodes[o]];
  double sum = 0.0, area = 0.0;
  for (int t = 1; t + 1 < nn; ++t) {
    const mesh::Vec2& p1 = m.nodes[m.cell_nodes[o + t]];
    const mesh::Vec2& p2 = m.nodes[m.cell_nodes[o + t + 1]];
    const double a = 0.5 * ((p1 - p0)[0] * (p2 - p0)[1] - (p1 - p0)[1] * (p2 - p0)[0]);
    sum += a / 3.0 * (q(0.5 * (p0 + p1)) + q(0.5 * (p1 + p2)) + q(0.5 * (p2 + p0)));
    area += a;
  }
  return sum / area;
}

class QuadraticBoundaryGradient : public ::testing::TestWithParam<GradCase> {};

TEST_P(QuadraticBoundaryGradient, ExactForQuadraticFields) {
  const GradCase gc = GetParam();
  const mesh::Mesh2D m = test_rectangle(gc);
  flow::BoundaryFaceGradient bfg;
  bfg.build(m);
  EXPECT_EQ(bfg.n_unavailable(), 0);
  // q0 = 2 + 3x - 5y + 1.5x^2 - 2xy + 0.7y^2, q1 = -1000 + 0.25x + 7y - 3x^2 + 4xy + 2y^2.
  const int K = 2;
  const double c0[6] = {2.0, 3.0, -5.0, 1.5, -2.0, 0.7};
  const double c1[6] = {-1000.0, 0.25, 7.0, -3.0, 4.0, 2.0};
  const auto q = [&](const double* a, const mesh::Vec2& x) {
    return a[0] + a[1] * x[0] + a[2] * x[1] + a[3] * x[0] * x[0] + a[4] * x[0] * x[1] +
           a[5] * x[1] * x[1];
  };
  const auto grad = [&](const double* a, const mesh::Vec2& x) {
    return mesh::Vec2(a[1] + 2.0 * a[3] * x[0] + a[4] * x[1],
                      a[2] + a[4] * x[0] + 2.0 * a[5] * x[1]);
  };
  const int nif = m.n_interior_faces, nb = m.n_faces() - nif;
  std::vector<double> qc(m.n_cells() * K), qb(nb * K);
  for (int c = 0; c < m.n_cells(); ++c) {
    qc[c * K] = cell_average(m, c, [&](const mesh::Vec2& x) { return q(c0, x); });
    qc[c * K + 1] = cell_average(m, c, [&](const mesh::Vec2& x) { return q(c1, x); });
  }
  for (int b = 0; b < nb; ++b) {
    qb[b * K] = q(c0, m.face_centroid[nif + b]);
    qb[b * K + 1] = q(c1, m.face_centroid[nif + b]);
  }
  std::vector<mesh::Vec2> gf(nb * K);
  bfg.compute(m, K, qc.data(), qb.data(), gf.data());
  std::vector<mesh::Vec2> gc_(m.n_cells() * K, mesh::Vec2::Zero());
  bfg.owner_gradients(m, K, qc.data(), qb.data(), gc_.data());
  double two_point_err = 0.0;
  for (int b = 0; b < nb; ++b) {
    const int f = nif + b, c = m.faces[f].owner;
    const mesh::Vec2& xf = m.face_centroid[f];
    const mesh::Vec2& xc = m.cell_centroid[c];
    // Field scales 10 and 1e3 (q1's offset): 1e-9 and 1e-7 allow round-off of the 5x5 fit.
    EXPECT_LT((gf[b * K] - grad(c0, xf)).norm(), 1e-9) << "face " << f;
    EXPECT_LT((gf[b * K + 1] - grad(c1, xf)).norm(), 1e-7) << "face " << f;
    EXPECT_LT((gc_[c * K] - grad(c0, xc)).norm(), 1e-9) << "cell " << c;
    EXPECT_LT((gc_[c * K + 1] - grad(c1, xc)).norm(), 1e-7) << "cell " << c;
    // The default two-point face gradient with the exact centroid gradient: still inexact.
    const mesh::Vec2 d = xf - xc, e = d.normalized();
    const mesh::Vec2 g0 = grad(c0, xc);
    const mesh::Vec2 tp = g0 + ((qb[b * K] - qc[c * K]) / d.norm() - g0.dot(e)) * e;
    two_point_err = std::max(two_point_err, (tp - grad(c0, xf)).norm());
  }
  EXPECT_GT(two_point_err, 1e-2);
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, QuadraticBoundaryGradient,
    ::testing::Values(
        GradCase{CellPattern::triangles, 0.0, flow::GradientKind::weighted_least_squares},
        GradCase{CellPattern::quads, 0.0, flow::GradientKind::weighted_least_squares},
        GradCase{CellPattern::mixed, 0.25, flow::GradientKind::weighted_least_squares},
        GradCase{CellPattern::triangles, 0.25, flow::GradientKind::weighted_least_squares},
        GradCase{CellPattern::quads, 0.25, flow::GradientKind::weighted_least_squares}));

TEST(QuadraticBoundaryGradient, FollowsTheNodesAfterUpdateGeometry) {
  mesh::RectangleSpec spec;
  spec.nx = 6;
  spec.ny = 5;
  spec.pattern = CellPattern::mixed;
  mesh::Mesh2D m = mesh::rectangle(spec);
  flow::BoundaryFaceGradient bfg;
  bfg.build(m);
  // Shear the nodes and rebuild the geometry; the fit must follow (exact for q = x^2 + y^2).
  for (auto& p : m.nodes) p = mesh::Vec2(p[0] + 0.3 * p[1] * p[1], 1.2 * p[1]);
  m.update_geometry();
  bfg.update_geometry(m);
  const int K = 1, nif = m.n_interior_faces, nb = m.n_faces() - nif;
  const auto q = [](const mesh::Vec2& x) { return x.squaredNorm(); };
  std::vector<double> qc(m.n_cells()), qb(nb);
  for (int c = 0; c < m.n_cells(); ++c) qc[c] = cell_average(m, c, q);
  for (int b = 0; b < nb; ++b) qb[b] = q(m.face_centroid[nif + b]);
  std::vector<mesh::Vec2> gf(nb);
  bfg.compute(m, K, qc.data(), qb.data(), gf.data());
  for (int b = 0; b < nb; ++b)
    EXPECT_LT((gf[b] - 2.0 * m.face_centroid[nif + b]).norm(), 1e-10) << "face " << nif + b;
}

}  // namespace

namespace {

TEST(QuadraticBoundaryGradient, FieldsWithoutBoundaryDataAreFittedToTheCellsAlone) {
  // Field 0's boundary values are data, field 1's are not (extrapolated, like rho and p at a
  // wall): field 1's gradients must not depend on its boundary values and stay exact for
  // quadratics (the cells-only fit takes a second ring of cells).
  const mesh::Mesh2D m =
      test_rectangle({CellPattern::mixed, 0.25, flow::GradientKind::weighted_least_squares});
  flow::BoundaryFaceGradient bfg;
  bfg.build(m, 2, std::vector<std::uint32_t>(m.n_tags(), 1u));
  EXPECT_EQ(bfg.n_unavailable(), 0);  // with the second ring, corner cells included
  const int K = 2, nif = m.n_interior_faces, nb = m.n_faces() - nif;
  const auto q = [](const mesh::Vec2& x) {
    return 1.0 + x[0] - 2.0 * x[1] + x[0] * x[1] + 3.0 * x[1] * x[1];
  };
  const auto grad = [](const mesh::Vec2& x) {
    return mesh::Vec2(1.0 + x[1], -2.0 + x[0] + 6.0 * x[1]);
  };
  std::vector<double> qc(m.n_cells() * K), qb(nb * K);
  for (int c = 0; c < m.n_cells(); ++c) qc[c * K] = qc[c * K + 1] = cell_average(m, c, q);
  for (int b = 0; b < nb; ++b) qb[b * K] = qb[b * K + 1] = q(m.face_centroid[nif + b]);
  std::vector<mesh::Vec2> g1(nb * K), g2(nb * K);
  bfg.compute(m, K, qc.data(), qb.data(), g1.data());
  for (int b = 0; b < nb; ++b) qb[b * K + 1] += 0.3 * std::sin(1.0 + b);  // wrong "data"
  bfg.compute(m, K, qc.data(), qb.data(), g2.data());
  int checked = 0;
  for (int b = 0; b < nb; ++b) {
    if (!bfg.available(b)) continue;
    ++checked;
    const mesh::Vec2 exact = grad(m.face_centroid[nif + b]);
    EXPECT_TRUE(bfg.uses_boundary_values(b, 0));
    EXPECT_FALSE(bfg.uses_boundary_values(b, 1));
    EXPECT_LT((g1[b * K] - exact).norm(), 1e-9) << "face " << nif + b;
    EXPECT_LT((g1[b * K + 1] - exact).norm(), 1e-9) << "face " << nif + b;
    EXPECT_EQ(g2[b * K + 1], g1[b * K + 1]) << "face " << nif + b;
    EXPECT_EQ(bfg.self_coefficient(b, 1), mesh::Vec2::Zero());
  }
  EXPECT_EQ(checked, nb);
}

}  // namespace
