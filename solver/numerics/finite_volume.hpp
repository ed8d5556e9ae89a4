#pragma once
/// Cell-centred finite-volume discretisation of the Euler, laminar Navier-Stokes and RANS-SA
/// equations on a (moving) hybrid mesh: the flow::DiscreteSystem used by the time integrators.
///
/// Residual of cell i (units: conserved quantity x area / time):
///   R_i = sum_{faces f of i} [F_num(U_L, U_R; n_f, v_g.n_f) - Fv_f] |f|  -  Q_i A_i  -  int_i S dA
/// with
///  - U_L, U_R: linear reconstruction of the primitive variables (rho, u, v, p, nu_tilde) to
///    the face centroid, W_f = W_i + phi_i grad W_i . (x_f - x_i), from least-squares gradients
///    (gradient.hpp) over the stencil numerics.gradient_stencil (default: the vertex
///    neighbours, which keeps the unlimited scheme linearly stable on triangles; the face
///    stencil is not), optional Venkatakrishnan limiter phi (AIAA 93-0880); a face side whose
///    reconstructed rho or p is not positive falls back to the cell value; with
///    sa_convection = first nu_tilde is not reconstructed;
///  - F_num the Roe or HLLC flux with grid velocity (solver/physics/inviscid.hpp);
///  - Fv the viscous flux at the face-average state with the face gradient
///    avg(grad q) + [(q_R - q_L)/|d| - avg(grad q).e] e, q = (u, v, T, nu_tilde),
///    d = x_R - x_L (solver/physics/viscous.hpp); mu_t = 0 where nu_tilde < 0;
///  - Q_i the SA-neg source at the centroid (solver/physics/sa_model.hpp) with the vorticity,
///    grad rho . grad nu_tilde, |grad nu_tilde|^2 of the cell gradients and the exact wall
///    distance (no wall tags: d = +inf, no destruction);
///  - S an optional volumetric source (manufactured solutions), integrated with the 3-point
///    edge-midpoint rule on every triangle (quads split in two), exact for quadratics.
/// Boundary faces: see bc.hpp.
///
/// The first-order scheme (no reconstruction) is what `jacobian` differentiates exactly:
/// Roe/HLLC with the cell states, the compact two-point viscous Jacobian (the averaged cell
/// gradients frozen), boundary faces through dF/dU_b dU_b/dU_i (forward duals), and the SA
/// source derivative with its gradient inputs frozen. `residual_first_order` with
/// `U_gradients` fixed is exactly the function whose derivative `jacobian` returns.
///
/// Parallelism: OpenMP over faces (into a face array) and over cells (gathering the faces of
/// each cell in the fixed cell_faces order): results do not depend on the thread count.
/// No allocation per residual/Jacobian call after the first.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mesh/mesh2d.hpp"
#include "solver/numerics/bc.hpp"
#include "solver/numerics/flow_config.hpp"
#include "solver/numerics/gradient.hpp"
#include "solver/numerics/system.hpp"

namespace flow {

/// Volumetric source S(x, y) per unit area for every equation (n_var entries into `S`).
using SourceFunction = std::function<void(double x, double y, double* S)>;

/// Per-cell post-processing fields.
struct CellOutputs {
  std::vector<double> pressure;     ///< p (units of rho_inf u_inf^2)
  std::vector<double> mach;         ///< |u|/c
  std::vector<double> cp;           ///< (p - p_inf)/(rho_inf u_inf^2/2)
  std::vector<double> temperature;  ///< T/T_inf
  std::vector<double> mu_t;         ///< eddy viscosity (0 without SA)
};

/// Per-wall-face post-processing (all faces of tags whose condition is a wall).
struct WallOutputs {
  std::vector<int> face;         ///< mesh face index
  std::vector<int> tag;          ///< mesh tag index
  std::vector<double> pressure;  ///< face pressure p_b
  std::vector<double> cp;        ///< pressure coefficient
  std::vector<double> cf;        ///< skin friction: -(tau n).e_inf/q_inf, e_inf = (cos a, sin a)
  std::vector<double> y_plus;    ///< rho_w u_tau y_1/mu_w, y_1 = centroid-to-wall distance
  std::vector<Vec2> tau_n;       ///< viscous traction tau.n on the fluid side (n out of fluid)
};

class FiniteVolume final : public DiscreteSystem {
 public:
  /// `mesh` must outlive this object and keep its topology. `bcs` indexed by mesh tag (see
  /// parse_boundary_conditions). For rans_sa with wall tags the mesh must carry
  /// wall_distance (mesh.compute_wall_distance(wall_tags())). Throws std::invalid_argument
  /// naming what is missing.
  FiniteVolume(const mesh::Mesh2D& mesh, FlowConfig flow, NumericsConfig numerics,
               std::vector<std::unique_ptr<BoundaryCondition>> bcs);

  int n_cells() const override { return m_mesh.n_cells(); }
  int n_var() const override { return m_nv; }
  void residual(const Eigen::VectorXd& U, Eigen::VectorXd& R) override;
  linalg::BlockSparseMatrix pattern() const override { return m_pattern; }
  void jacobian(const Eigen::VectorXd& U, linalg::BlockSparseMatrix& J) override;
  const std::vector<double>& cell_area() const override { return m_mesh.cell_area; }
  void spectral_radius(const Eigen::VectorXd& U, std::vector<double>& lambda) override;
  bool admissible(const Eigen::VectorXd& U, int* worst_cell = nullptr) const override;
  /// "cell N at (x, y)" (centroid in the current mesh position, chords).
  std::string describe_cell(int cell) const override;

  /// The exact directional derivative JV = (dR/dU)(U) V of the second-order residual (forward-
  /// mode dual numbers with one direction through the gradients, reconstruction, fluxes,
  /// boundary states and the SA source; no differencing error). False, and JV untouched, with
  /// the Venkatakrishnan limiter (its derivative is not carried): difference `residual` then.
  bool jacobian_vector(const Eigen::VectorXd& U, const Eigen::VectorXd& V,
                       Eigen::VectorXd& JV) override;

  /// First-order residual (no reconstruction). The gradients entering the viscous face
  /// gradient and the SA source come from `U_gradients` (nullptr: from U).
  void residual_first_order(const Eigen::VectorXd& U, Eigen::VectorXd& R,
                            const Eigen::VectorXd* U_gradients = nullptr);

  /// Recompute geometric operators after the mesh nodes moved (mesh.update_geometry() and,
  /// with walls, mesh.compute_wall_distance() must have been called first).
  void update_geometry();
  /// Normal grid speed times length (swept-area rate, v_g.n |f|) of every face; default 0.
  void set_face_grid_speed(const std::vector<double>& swept_rate);
  /// Grid velocity vector of every face (no-slip wall velocity). Without it walls move with
  /// (v_g.n) n from the grid speed.
  void set_face_grid_velocity(const std::vector<Vec2>& velocity);
  /// Volumetric source S(x, y) (see SourceFunction); empty function removes it.
  void set_source(SourceFunction source);
  /// Exact primitive state for all "dirichlet" boundaries.
  void set_exact_state(const ExactState& w);
  /// Feed the measured lift coefficient to point-vortex far fields (each relaxes towards it).
  void set_lift_coefficient(double cl);
  /// True when some boundary condition takes the lift coefficient (point-vortex far field).
  bool uses_lift_coefficient() const;

  /// Uniform freestream field (conservative).
  Eigen::VectorXd freestream_field() const;
  /// Field conversions (cell-major, n_var per cell).
  void to_primitive_field(const Eigen::VectorXd& U, Eigen::VectorXd& W) const;
  void to_conservative_field(const Eigen::VectorXd& W, Eigen::VectorXd& U) const;
  CellOutputs cell_outputs(const Eigen::VectorXd& U) const;
  /// Wall quantities from the boundary state and the one-sided (corrected) wall gradient.
  WallOutputs wall_outputs(const Eigen::VectorXd& U);

  /// Face fluxes F |f| (n_faces * n_var, owner -> neighbour, out of the domain on boundary
  /// faces) of the last residual evaluation (e.g. mass flow through a boundary tag).
  const std::vector<double>& face_flux() const { return m_flux; }
  /// Names of the tags whose condition is a wall.
  std::vector<std::string> wall_tags() const;
  const mesh::Mesh2D& mesh() const { return m_mesh; }
  const FlowConfig& flow_config() const { return m_flow; }
  const NumericsConfig& numerics_config() const { return m_num; }
  /// The reconstruction gradient operator, for the current geometry (update_geometry).
  const LeastSquaresGradient& gradient() const { return m_lsq; }
  const BoundaryCondition& boundary_condition(int tag) const { return *m_bcs.at(tag); }
  /// Wall distance used by the SA source (1e100 without walls).
  const std::vector<double>& wall_distance() const { return m_wall_distance; }

 private:
  template <int NV>
  void assemble(const double* U, double* R, bool second_order, const double* Ug);
  template <int NV>
  void prepare_gradients(const double* Ug);
  template <int NV>
  void limiter();
  template <int NV>
  void jacobian_t(const double* U, linalg::BlockSparseMatrix& J);
  template <int NV>
  void jacobian_vector_t(const double* U, const double* V, double* JV);
  template <int NV>
  void spectral_t(const double* U, std::vector<double>& lambda);
  template <int NV>
  WallOutputs wall_t(const double* U);
  BoundaryFace boundary_face(int f) const;
  void check_ready() const;
  void integrate_source();

  const mesh::Mesh2D& m_mesh;
  FlowConfig m_flow;
  NumericsConfig m_num;
  std::vector<std::unique_ptr<BoundaryCondition>> m_bcs;
  int m_nv;
  int m_ng;  ///< gradient fields: rho, u, v, p, [nu_tilde], T
  Gas m_gas;
  ViscosityLaw m_visc;
  LeastSquaresGradient m_lsq;
  /// Quadratic boundary-face gradients (numerics.boundary_gradient = "quadratic" only).
  BoundaryFaceGradient m_bfg;
  bool m_quadratic_bgrad = false;
  /// Work arrays of jacobian_vector (values and directional derivatives; kept apart from the
  /// residual's, whose face fluxes and gradients stay those of the last residual call).
  struct JvBuffers {
    std::vector<double> W, dW, qc, dqc, qb, dqb, dflux;
    std::vector<Vec2> grad, dgrad, bgrad, dbgrad;
  } m_jv;
  linalg::BlockSparseMatrix m_pattern;
  std::vector<int> m_offdiag_slot;  ///< per cell_faces slot: Jacobian slot of (c, neighbour)
  std::vector<double> m_wall_distance;
  std::vector<double> m_face_speed;  ///< v_g.n |f|
  std::vector<Vec2> m_face_velocity;
  bool m_has_face_velocity = false;
  SourceFunction m_source;
  std::vector<double> m_source_integral;  ///< n_cells * n_var

  // Workspaces (sized once).
  std::vector<double> m_W;      ///< primitive of U, n_cells * nv
  std::vector<double> m_qc;     ///< gradient fields of U_gradients, n_cells * ng
  std::vector<double> m_qb;     ///< gradient fields at boundary faces, n_bfaces * ng
  std::vector<Vec2> m_grad;     ///< n_cells * ng
  std::vector<Vec2> m_bgrad;    ///< quadratic boundary-face gradients, n_bfaces * ng
  std::vector<double> m_phi;    ///< limiter, n_cells * nv
  std::vector<double> m_flux;   ///< n_faces * nv
  std::vector<double> m_jface;  ///< n_faces * 2 * nv * nv (row-major dF/dU_L, dF/dU_R)
  std::vector<double> m_face_lambda;
};

}  // namespace flow
