#include "solver/numerics/transfer.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "solver/numerics/probe.hpp"
#include "solver/physics/gas.hpp"

namespace flow {

namespace {

/// Index of the source cell whose centroid is nearest to p (ties: the lowest index), O(N).
int nearest_centroid(const mesh::Mesh2D& m, const mesh::Vec2& p, double& dist) {
  int best = -1;
  double d2 = std::numeric_limits<double>::infinity();
  for (int c = 0; c < m.n_cells(); ++c) {
    const double e = (m.cell_centroid[c] - p).squaredNorm();
    if (e < d2) {
      d2 = e;
      best = c;
    }
  }
  dist = std::sqrt(d2);
  return best;
}

}  // namespace

Eigen::VectorXd transfer_state(const FiniteVolume& src, const Eigen::VectorXd& U_src,
                               const FiniteVolume& dst, TransferReport* report) {
  const int nv = src.n_var();
  if (dst.n_var() != nv)
    throw std::invalid_argument(fmt::format(
        "transfer_state: the source has {} variables per cell, the target {}", nv, dst.n_var()));
  if (U_src.size() != src.n_unknowns())
    throw std::invalid_argument(
        fmt::format("transfer_state: the source state has {} entries, "
                    "its mesh {} unknowns",
                    U_src.size(), src.n_unknowns()));
  const mesh::Mesh2D& ms = src.mesh();
  const mesh::Mesh2D& md = dst.mesh();
  CellLocator locate(ms);
  PrimitiveReconstruction rec;
  rec.prepare(src, U_src);
  const Gas& gas = src.flow_config().freestream.gas;
  TransferReport rep;
  rep.cells = md.n_cells();
  Eigen::VectorXd U(static_cast<Eigen::Index>(md.n_cells()) * nv);
  std::vector<double> W(nv);
  for (int i = 0; i < md.n_cells(); ++i) {
    const mesh::Vec2& x = md.cell_centroid[i];
    const int c = locate.find(x);
    if (c >= 0) {
      rec.value(c, x, W.data());
    } else {
      double gap = 0.0;
      const int n = nearest_centroid(ms, x, gap);
      const double* w = rec.cell_value(n);
      for (int k = 0; k < nv; ++k) W[k] = w[k];
      ++rep.outside;
      if (gap > rep.max_outside_gap) {
        rep.max_outside_gap = gap;
        rep.max_outside_cell = i;
      }
    }
    double* u = U.data() + static_cast<std::size_t>(i) * nv;
    if (nv == 5) {
      const Vec<5> q = conservative<5>(Eigen::Map<const Vec<5>>(W.data()), gas);
      for (int k = 0; k < 5; ++k) u[k] = q[k];
    } else {
      const Vec<4> q = conservative<4>(Eigen::Map<const Vec<4>>(W.data()), gas);
      for (int k = 0; k < 4; ++k) u[k] = q[k];
    }
  }
  if (report) *report = rep;
  return U;
}

}  // namespace flow
