#pragma once
/// Typed configuration of the flow model ([flow]) and of the spatial discretisation
/// ([numerics]), parsed with the strict reader of solver/core/config.hpp.
///
/// Units follow solver/physics/gas.hpp: chord, freestream density, speed and temperature are 1.
#include <string>

#include "solver/core/config.hpp"
#include "solver/physics/gas.hpp"
#include "solver/physics/inviscid.hpp"
#include "solver/physics/sa_model.hpp"

namespace flow {

/// Governing equations (config values "euler", "laminar", "rans_sa").
enum class Physics { euler, laminar, rans_sa };

/// Lower-case config word of a Physics value.
std::string physics_name(Physics p);

/// [flow]: physical model and freestream.
struct FlowConfig {
  Physics physics = Physics::laminar;
  Freestream freestream;  ///< derived non-dimensional freestream (gas constants included)
  ViscosityLaw::Kind viscosity = ViscosityLaw::Kind::sutherland;
  SaVariant sa_variant = SaVariant::noft2;
  SaConstants sa;

  /// 4 (euler, laminar) or 5 (rans_sa) conservative variables per cell.
  int n_var() const { return physics == Physics::rans_sa ? 5 : 4; }
  bool viscous() const { return physics != Physics::euler; }
  /// Viscosity law consistent with the freestream (mu_inf = 1/Re).
  ViscosityLaw viscosity_law() const { return freestream.viscosity(viscosity); }
};

/// Gradient reconstruction (config values "weighted_least_squares", "least_squares",
/// "green_gauss", "hybrid": Green-Gauss on quadrilaterals, weighted least squares on the rest).
enum class GradientKind { weighted_least_squares, least_squares, green_gauss, hybrid };
/// Stencil of the least-squares cells (config values "vertex", "face"): the cells sharing a
/// vertex with the cell (its face neighbours included), or only its face neighbours. Green-Gauss
/// cells always use their faces.
enum class GradientStencil { vertex, face };
/// Gradient of the viscous flux at boundary faces (config values "two_point", "quadratic"):
/// the owner's cell gradient corrected by the two-point difference to the face value, or the
/// second-order quadratic fit of BoundaryFaceGradient (gradient.hpp).
enum class BoundaryGradient { two_point, quadratic };
/// Slope limiter (config values "none", "venkatakrishnan").
enum class Limiter { none, venkatakrishnan };
/// Order of the nu_tilde convection (config values "second", "first").
enum class SaConvection { second, first };

/// [numerics]: spatial discretisation.
struct NumericsConfig {
  InviscidScheme flux = InviscidScheme::roe;
  RoeOptions roe;  ///< entropy fix fraction and low-Mach option
  GradientKind gradient = GradientKind::weighted_least_squares;
  GradientStencil gradient_stencil = GradientStencil::vertex;
  BoundaryGradient boundary_gradient = BoundaryGradient::two_point;
  Limiter limiter = Limiter::none;
  double venkatakrishnan_k = 5.0;  ///< K in eps^2 = (K h)^3, h = sqrt(cell area)
  SaConvection sa_convection = SaConvection::second;
};

/// Parses [flow]; calls `s.finish()`. Throws core::ConfigError (file:line, key, allowed values)
/// on bad input, std::invalid_argument from Freestream::make is rethrown as a ConfigError.
FlowConfig parse_flow_config(core::Section s);

/// Parses [numerics]; calls `s.finish()`.
NumericsConfig parse_numerics_config(core::Section s);

}  // namespace flow
