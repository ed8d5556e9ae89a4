#pragma once
/// Transfer of a flow state from one mesh to another (a developed flow of one mesh level as the
/// initial state of another: `[initial] mesh = "interpolate"`).
///
/// Every target cell takes the primitive variables W = (rho, u, v, p[, nu_tilde]) at its
/// centroid x from the source state: the linear reconstruction W_c + grad W_c . (x - x_c) of the
/// source cell c that contains x (CellLocator, PrimitiveReconstruction: the probes' second-order
/// sampling, without limiter; rho or p not positive falls back to the cell value). A centroid
/// that no source cell contains (the target's curved walls or far field lie outside the source's
/// polygonal ones by up to the source's chord-height error) takes the value of the source cell
/// with the nearest centroid, without gradient. The result is converted to conservative
/// variables with the source's gas. The transfer is not conservative (the integrals of the
/// conserved variables change by the interpolation error); it is a starting flow, whose first
/// time steps remove the difference.
#include <Eigen/Core>

#include "solver/numerics/finite_volume.hpp"

namespace flow {

struct TransferReport {
  int cells = 0;    ///< target cells
  int outside = 0;  ///< target centroids outside the source mesh (nearest cell used)
  double max_outside_gap =
      0.0;  ///< largest distance of such a centroid to its nearest source centroid
  int max_outside_cell = -1;  ///< the target cell of that distance
};

/// The state U_src of `src` (current geometry of src.mesh()) sampled at the cell centroids of
/// `dst` (file comment). Both must have the same number of variables per cell. Throws
/// std::invalid_argument on a size mismatch.
Eigen::VectorXd transfer_state(const FiniteVolume& src, const Eigen::VectorXd& U_src,
                               const FiniteVolume& dst, TransferReport* report = nullptr);

}  // namespace flow
