#pragma once
/// Boundary conditions of the cell-centred finite-volume scheme, selected by name from a
/// registry ([bc.<tag>] type = "..."), one object per mesh boundary tag.
///
/// Every condition defines the boundary state U_b as a function of the interior state U_i next
/// to the face (and of the face position, normal and grid velocity), using the pointwise kernels
/// of solver/physics/boundary.hpp (see there for the formulas). The face flux is
///  - `riemann`:  F = F_num(U_i, U_b) - Fv  (farfield: characteristic state with optional point
///                vortex; inflow: p0, T0, direction; outflow: back pressure; symmetry: mirror
///                ghost; dirichlet: exact state),
///  - `physical`: F = F_n(U_b) - Fv, the relative flux of the boundary state alone (walls: zero
///                mass flux exactly).
/// The viscous flux Fv uses the face state W_b and the face gradient corrected with
/// (q_b - q_i) along the cell-centroid-to-face-centroid direction; adiabatic walls drop the heat
/// flux; symmetry planes carry no viscous flux. Walls: no slip at the face grid velocity,
/// rho_b = rho_i, p_b = p_i, nu_tilde_b = 0; for physics = euler the slip state
/// u_b = u_i - (u_i.n - v_g.n) n. One code path for every wall tag (airfoil, channel walls).
/// The dirichlet condition takes an exact primitive state W(x, y) from code (manufactured
/// solutions). Jacobians dU_b/dU_i come from evaluating the same templated state with duals.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "solver/core/config.hpp"
#include "solver/numerics/flow_config.hpp"
#include "solver/physics/dual.hpp"
#include "solver/physics/gas.hpp"

namespace flow {

/// Geometry and motion of one boundary face as seen by a boundary condition.
struct BoundaryFace {
  Vec2 x = Vec2::Zero();              ///< face centroid
  Vec2 n = Vec2(1.0, 0.0);            ///< unit normal out of the domain
  double vgn = 0.0;                   ///< normal grid speed v_g . n
  Vec2 wall_velocity = Vec2::Zero();  ///< grid velocity vector of the face (no-slip walls)
};

/// How the flux of a boundary face is formed (see the file comment).
enum class BoundaryFlux { riemann, physical };

/// Exact primitive state W(x, y) (rho, u, v, p[, nu_tilde]) written into `W` (n_var entries).
using ExactState = std::function<void(double x, double y, double* W)>;

/// One boundary condition (a mesh tag). Implementations derive from BoundaryConditionT.
class BoundaryCondition {
 public:
  virtual ~BoundaryCondition() = default;
  /// Registry name ("wall", "farfield", ...).
  virtual std::string type() const = 0;
  virtual BoundaryFlux flux_kind() const = 0;
  /// True for no-slip/slip walls (forces, wall distance, Cf and y+).
  virtual bool is_wall() const { return false; }
  /// False where the viscous flux vanishes (symmetry planes).
  virtual bool has_viscous_flux() const { return true; }
  /// True where the heat flux is zero (adiabatic walls).
  virtual bool adiabatic() const { return false; }
  /// True when U_b is a ghost (mirror) state: the face value for gradients is then the
  /// average of the interior and ghost primitive states.
  virtual bool ghost() const { return false; }
  /// Which gradient fields (bit k of rho, u, v, p[, nu_tilde], T: k = 0..nv) the boundary value
  /// fixes as data rather than extrapolating from the cell (numerics.boundary_gradient =
  /// "quadratic" fits only those to it). Default: none.
  virtual std::uint32_t data_fields(int /*nv*/) const { return 0u; }

  /// Boundary state U_b from the interior state U_i (conservative), for the scalar types used
  /// by the residual (double) and by the Jacobian (Dual<n_var>).
  virtual void state(const BoundaryFace& f, const State<double, 4>& Ui,
                     State<double, 4>& Ub) const = 0;
  virtual void state(const BoundaryFace& f, const State<double, 5>& Ui,
                     State<double, 5>& Ub) const = 0;
  virtual void state(const BoundaryFace& f, const State<Dual<4>, 4>& Ui,
                     State<Dual<4>, 4>& Ub) const = 0;
  virtual void state(const BoundaryFace& f, const State<Dual<5>, 5>& Ui,
                     State<Dual<5>, 5>& Ub) const = 0;
  /// The same with one direction (Dual<1>): the exact Jacobian-vector product of the residual.
  virtual void state(const BoundaryFace& f, const State<Dual<1>, 4>& Ui,
                     State<Dual<1>, 4>& Ub) const = 0;
  virtual void state(const BoundaryFace& f, const State<Dual<1>, 5>& Ui,
                     State<Dual<1>, 5>& Ub) const = 0;

  /// Farfield with point vortex: feed the measured lift coefficient; the circulation's lift
  /// (initially 0) moves towards it by the condition's point_vortex_relaxation.
  virtual void set_lift_coefficient(double /*cl*/) {}
  /// True when the state depends on set_lift_coefficient (a point-vortex far field).
  virtual bool uses_lift_coefficient() const { return false; }
  /// Dirichlet: the exact primitive state. Other conditions ignore it.
  virtual void set_exact_state(ExactState /*w*/) {}
  /// False when the condition cannot be evaluated yet (a dirichlet BC without exact state).
  virtual bool ready() const { return true; }
};

/// Implements the four virtual `state` overloads from a templated member of `Derived`:
///   template <class S, int NV> State<S, NV> state_t(const BoundaryFace&, const State<S, NV>&)
///   const
template <class Derived>
class BoundaryConditionT : public BoundaryCondition {
 public:
  void state(const BoundaryFace& f, const State<double, 4>& Ui,
             State<double, 4>& Ub) const override {
    Ub = self().template state_t<double, 4>(f, Ui);
  }
  void state(const BoundaryFace& f, const State<double, 5>& Ui,
             State<double, 5>& Ub) const override {
    Ub = self().template state_t<double, 5>(f, Ui);
  }
  void state(const BoundaryFace& f, const State<Dual<4>, 4>& Ui,
             State<Dual<4>, 4>& Ub) const override {
    Ub = self().template state_t<Dual<4>, 4>(f, Ui);
  }
  void state(const BoundaryFace& f, const State<Dual<5>, 5>& Ui,
             State<Dual<5>, 5>& Ub) const override {
    Ub = self().template state_t<Dual<5>, 5>(f, Ui);
  }
  void state(const BoundaryFace& f, const State<Dual<1>, 4>& Ui,
             State<Dual<1>, 4>& Ub) const override {
    Ub = self().template state_t<Dual<1>, 4>(f, Ui);
  }
  void state(const BoundaryFace& f, const State<Dual<1>, 5>& Ui,
             State<Dual<1>, 5>& Ub) const override {
    Ub = self().template state_t<Dual<1>, 5>(f, Ui);
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

/// Builds a condition from its [bc.<tag>] section (the `type` key is already read; the factory
/// reads the remaining keys, the caller calls finish()).
using BcFactory =
    std::function<std::unique_ptr<BoundaryCondition>(core::Section& s, const FlowConfig& flow)>;

/// Name-to-factory map of boundary conditions. The built-in types are registered on first use.
class BcRegistry {
 public:
  static BcRegistry& global();
  /// Adds (or replaces) a type.
  void add(const std::string& type, BcFactory factory);
  /// Registered type names, sorted.
  std::vector<std::string> types() const;
  /// Factory of `type`; throws std::out_of_range if unknown.
  const BcFactory& factory(const std::string& type) const;

 private:
  BcRegistry();
  std::map<std::string, BcFactory> m_factories;
};

/// Parses [bc]: one [bc.<tag>] table per mesh tag. Returns the conditions indexed by mesh tag
/// index. Throws core::ConfigError for a mesh tag without a table or a table whose tag is not
/// in the mesh (naming the tag and listing the mesh's tags), and for bad types/parameters.
std::vector<std::unique_ptr<BoundaryCondition>> parse_boundary_conditions(
    core::Section bc, const std::vector<std::string>& mesh_tags, const FlowConfig& flow);

/// Builds one condition from a TOML snippet body (tests, programmatic cases), e.g.
/// make_boundary_condition("type = \"farfield\"", flow). Throws core::ConfigError.
std::unique_ptr<BoundaryCondition> make_boundary_condition(const std::string& toml_body,
                                                           const FlowConfig& flow);

}  // namespace flow
