#pragma once
/// The semi-discrete flow system seen by the time integrators and the steady solver.
///
///     d/dt (A_i U_i) + R_i(U) = 0,   i = 0 .. n_cells-1
///
/// U is the vector of conservative cell averages, cell-major: U[i*nvar + k]. R_i is the net
/// flux out of cell i (second-order scheme) minus the integral of the source terms over the
/// cell, i.e. in units of (conserved quantity) x (area) / (time). A_i is the cell area. On a
/// moving mesh the fluxes include the grid-velocity term and the areas change with time; the
/// time integrator owns the previous levels (see solver/time/).
///
/// The Newton solvers need two linearisations:
///  - `residual` of the full (second-order) scheme, whose directional derivative gives the
///    exact Jacobian-vector product (matrix-free, by a finite difference of `residual`);
///  - `jacobian`: the exact Jacobian of the FIRST-order scheme (compact stencil: a cell and
///    its face neighbours) as the preconditioner matrix, in a BlockSparseMatrix whose pattern
///    is `pattern()`.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "solver/linear/block_sparse_matrix.hpp"

namespace flow {

class DiscreteSystem {
 public:
  virtual ~DiscreteSystem() = default;

  virtual int n_cells() const = 0;
  virtual int n_var() const = 0;
  int n_unknowns() const { return n_cells() * n_var(); }

  /// R(U), second-order scheme. U and R have n_unknowns() entries; they must not alias.
  virtual void residual(const Eigen::VectorXd& U, Eigen::VectorXd& R) = 0;

  /// JV = (dR/dU)(U) V exactly (no differencing), when the system provides it: returns false
  /// otherwise, and the Newton solvers then difference `residual`.
  virtual bool jacobian_vector(const Eigen::VectorXd& /*U*/, const Eigen::VectorXd& /*V*/,
                               Eigen::VectorXd& /*JV*/) {
    return false;
  }

  /// An empty matrix with the pattern of the first-order Jacobian (built once per mesh).
  virtual linalg::BlockSparseMatrix pattern() const = 0;

  /// J = dR1/dU, the exact Jacobian of the first-order scheme, into `J` (pattern()).
  virtual void jacobian(const Eigen::VectorXd& U, linalg::BlockSparseMatrix& J) = 0;

  /// Cell areas at the current time level.
  virtual const std::vector<double>& cell_area() const = 0;

  /// Sum over the faces of cell i of (|u.n - v_g.n| + c) * length (+ viscous part): the
  /// local time-step scale, dt_i = CFL * A_i / lambda_i.
  virtual void spectral_radius(const Eigen::VectorXd& U, std::vector<double>& lambda) = 0;

  /// True when every cell has positive density and pressure (and finite values). On false,
  /// `worst_cell` is the first offending cell.
  virtual bool admissible(const Eigen::VectorXd& U, int* worst_cell = nullptr) const = 0;
  /// "cell N" plus whatever locates it (a mesh system adds the centroid), for messages.
  virtual std::string describe_cell(int cell) const { return "cell " + std::to_string(cell); }
};

}  // namespace flow
