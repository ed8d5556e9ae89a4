#include "solver/numerics/flow_config.hpp"

#include <stdexcept>

namespace flow {

std::string physics_name(Physics p) {
  switch (p) {
    case Physics::euler:
      return "euler";
    case Physics::laminar:
      return "laminar";
    case Physics::rans_sa:
      return "rans_sa";
  }
  return "?";
}

FlowConfig parse_flow_config(core::Section s) {
  FlowConfig fc;
  const std::string phys = s.choice("physics", {"euler", "laminar", "rans_sa"}, std::nullopt,
                                    "Governing equations: inviscid Euler, laminar Navier-Stokes, "
                                    "or RANS with the Spalart-Allmaras (SA-neg) model");
  fc.physics =
      phys == "euler" ? Physics::euler : (phys == "laminar" ? Physics::laminar : Physics::rans_sa);
  const double mach =
      s.number("mach", std::nullopt, core::Range{0.0, 10.0, true, false}, "Freestream Mach number");
  const double re = s.number(
      "reynolds", fc.physics == Physics::euler ? std::optional<double>(1e6) : std::nullopt,
      core::Range::positive(),
      "Reynolds number based on the chord and the freestream (required unless physics = euler)");
  const double alpha = s.number("alpha_deg", 0.0, core::Range::open(-90.0, 90.0),
                                "Angle of attack of the freestream, degrees");
  const double temp = s.number("temperature", 300.0, core::Range::positive(),
                               "Freestream temperature in kelvin (sets Sutherland's S/T_inf)");
  const std::string visc =
      s.choice("viscosity", {"sutherland", "constant"}, std::string("sutherland"),
               "Laminar viscosity law: Sutherland (S = 110.4 K) or constant mu = 1/Re");
  fc.viscosity = visc == "constant" ? ViscosityLaw::Kind::constant : ViscosityLaw::Kind::sutherland;
  const double pr = s.number("prandtl", 0.72, core::Range::positive(), "Laminar Prandtl number");
  const double prt =
      s.number("prandtl_turbulent", 0.9, core::Range::positive(), "Turbulent Prandtl number");
  const double gamma =
      s.number("gamma", 1.4, core::Range{1.0, 5.0 / 3.0, true, false}, "Ratio of specific heats");
  const bool ft2 = s.boolean("ft2", false,
                             "SA: use the ft2 term (standard SA); false = SA-noft2 (rans_sa only)");
  fc.sa_variant = ft2 ? SaVariant::ft2 : SaVariant::noft2;
  const double ntf = s.number("nu_tilde_factor", 3.0, core::Range::non_negative(),
                              "SA: freestream nu_tilde / nu (TMR recommends 3; rans_sa only)");
  try {
    fc.freestream = Freestream::make(mach, re, alpha, temp, ntf, gamma, pr, prt);
  } catch (const std::invalid_argument& e) {
    s.fail("mach", e.what());
  }
  s.finish();
  return fc;
}

NumericsConfig parse_numerics_config(core::Section s) {
  NumericsConfig nc;
  const std::string flux = s.choice("flux", {"roe", "hllc"}, std::string("roe"),
                                    "Inviscid numerical flux (Roe or HLLC, with grid velocity)");
  nc.flux = flux == "hllc" ? InviscidScheme::hllc : InviscidScheme::roe;
  nc.roe.entropy_fix =
      s.number("entropy_fix", 0.05, core::Range::closed(0.0, 0.5),
               "Roe: Harten entropy-fix width as a fraction of |u.n - v_g.n| + c (0 = off)");
  const std::string lm =
      s.choice("low_mach_fix", {"none", "rieper"}, std::string("none"),
               "Roe: low-Mach correction of the acoustic dissipation (Rieper 2011)");
  nc.roe.low_mach = lm == "rieper" ? RoeOptions::LowMach::rieper : RoeOptions::LowMach::none;
  const std::string grad = s.choice(
      "gradient", {"weighted_least_squares", "least_squares", "green_gauss", "hybrid"},
      std::string("weighted_least_squares"),
      "Cell gradients: least squares with inverse-distance-squared weights, unweighted least "
      "squares, Green-Gauss with distance-weighted face values, or hybrid (Green-Gauss on "
      "quadrilaterals, i.e. the wall layers, weighted least squares on triangles)");
  nc.gradient = grad == "least_squares" ? GradientKind::least_squares
                : grad == "green_gauss" ? GradientKind::green_gauss
                : grad == "hybrid"      ? GradientKind::hybrid
                                        : GradientKind::weighted_least_squares;
  const std::string stencil = s.choice(
      "gradient_stencil", {"vertex", "face"}, std::string("vertex"),
      "Stencil of the least-squares gradients: every cell sharing a vertex with the cell, or its "
      "face neighbours only (on triangles that stencil makes the unlimited second-order scheme "
      "linearly unstable in some cells; see docs/numerics-steady.md)");
  nc.gradient_stencil = stencil == "face" ? GradientStencil::face : GradientStencil::vertex;
  const std::string bgrad = s.choice(
      "boundary_gradient", {"two_point", "quadratic"}, std::string("two_point"),
      "Gradients at boundary faces and their cells: the owner's cell gradient with its part "
      "along centroid-to-face replaced by the two-point difference (first-order at the face), or "
      "a quadratic k-exact fit at the owner cell (second-order; meets the manufactured-solution "
      "orders; the preconditioner lacks its couplings, so GMRES needs a larger budget: "
      "docs/numerics-steady.md, section 10)");
  nc.boundary_gradient =
      bgrad == "quadratic" ? BoundaryGradient::quadratic : BoundaryGradient::two_point;
  const std::string lim = s.choice("limiter", {"none", "venkatakrishnan"}, std::string("none"),
                                   "Slope limiter of the linear reconstruction");
  nc.limiter = lim == "venkatakrishnan" ? Limiter::venkatakrishnan : Limiter::none;
  nc.venkatakrishnan_k =
      s.number("limiter_k", 5.0, core::Range::positive(),
               "Venkatakrishnan K: eps^2 = (K h)^3 with h = sqrt(cell area), chord units");
  const std::string sac = s.choice("sa_convection", {"second", "first"}, std::string("second"),
                                   "Order of the nu_tilde convection (first = upwind cell values)");
  nc.sa_convection = sac == "first" ? SaConvection::first : SaConvection::second;
  s.finish();
  return nc;
}

}  // namespace flow
