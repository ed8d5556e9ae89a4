#pragma once
/// Perfect gas, viscosity laws and the freestream in bleedfoil's non-dimensional units.
///
/// Units: chord c = 1, rho_inf = 1, |u_inf| = 1, T_inf = 1. Then
///   p_inf = 1/(gamma M^2),   R = p_inf/(rho_inf T_inf) = 1/(gamma M^2),
///   p = rho R T,   c^2 = gamma p/rho = gamma R T = T/M^2,   cp = gamma R/(gamma - 1),
///   E = p/((gamma - 1) rho) + |u|^2/2,   H = E + p/rho = cp T + |u|^2/2,
///   mu_inf = 1/Re (Re based on chord, rho_inf, |u_inf|).
/// Viscosity: constant mu = mu_inf, or Sutherland's law scaled with the freestream temperature
/// in kelvin, mu/mu_inf = T^(3/2) (1 + s)/(T + s), s = S/T_inf, S = 110.4 K (T non-dimensional).
/// Reference: White, Viscous Fluid Flow (3rd ed., 2006), eq. 1-36; NASA TMR uses the same law.
///
/// Conservative variables U = (rho, rho u, rho v, rho E, rho nu_tilde); primitive variables
/// W = (rho, u, v, p, nu_tilde). NV = 5 for RANS-SA, NV = 4 for laminar flow (no nu_tilde).
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>

#include "solver/physics/dual.hpp"

namespace flow {

template <int NV>
using Vec = Eigen::Matrix<double, NV, 1>;
template <int NV>
using Mat = Eigen::Matrix<double, NV, NV>;
using Vec2 = Eigen::Vector2d;

/// A state in the templated kernels (scalar S = double or Dual<N>).
template <class S, int NV>
using State = std::array<S, NV>;

/// Copies between Eigen vectors and kernel states.
template <int NV>
inline State<double, NV> to_state(const Vec<NV>& U) {
  State<double, NV> s;
  for (int k = 0; k < NV; ++k) s[k] = U[k];
  return s;
}
template <int NV>
inline Vec<NV> to_vec(const State<double, NV>& s) {
  return Eigen::Map<const Vec<NV>>(s.data());
}

/// Perfect-gas constants in non-dimensional units (see the file comment).
struct Gas {
  double gamma = 1.4;      ///< ratio of specific heats
  double r_gas = 1.0;      ///< gas constant R = 1/(gamma M^2) so that T_inf = 1
  double prandtl = 0.72;   ///< laminar Prandtl number
  double prandtl_t = 0.9;  ///< turbulent Prandtl number
  double cp() const { return gamma * r_gas / (gamma - 1.0); }  ///< specific heat at constant p
  double cv() const { return r_gas / (gamma - 1.0); }          ///< specific heat at constant v
};

/// Laminar viscosity law mu(T), T non-dimensional (T_inf = 1).
struct ViscosityLaw {
  enum class Kind { sutherland, constant };
  Kind kind = Kind::sutherland;
  double mu_inf = 1.0;             ///< viscosity at T = 1 (= 1/Re)
  double s_ratio = 110.4 / 300.0;  ///< Sutherland constant over the freestream temperature, S/T_inf

  /// Viscosity at non-dimensional temperature T (> 0).
  template <class S>
  S mu(const S& T) const {
    if (kind == Kind::constant) return S(mu_inf);
    return mu_inf * (1.0 + s_ratio) * T * sqrt(T) / (T + s_ratio);
  }
  /// Lower-case name ("sutherland" or "constant").
  std::string name() const { return kind == Kind::sutherland ? "sutherland" : "constant"; }
};

/// Sutherland's constant of air in kelvin.
inline constexpr double kSutherlandKelvin = 110.4;

/// Primitive (rho, u, v, p[, nu_tilde]) from conservative U. Requires rho > 0.
template <class S, int NV>
inline State<S, NV> to_primitive(const State<S, NV>& U, const Gas& g) {
  State<S, NV> W;
  const S inv_rho = 1.0 / U[0];
  W[0] = U[0];
  W[1] = U[1] * inv_rho;
  W[2] = U[2] * inv_rho;
  W[3] = (g.gamma - 1.0) * (U[3] - 0.5 * (U[1] * W[1] + U[2] * W[2]));
  if constexpr (NV == 5) W[4] = U[4] * inv_rho;
  return W;
}

/// Conservative U from primitive W = (rho, u, v, p[, nu_tilde]).
template <class S, int NV>
inline State<S, NV> to_conservative(const State<S, NV>& W, const Gas& g) {
  State<S, NV> U;
  U[0] = W[0];
  U[1] = W[0] * W[1];
  U[2] = W[0] * W[2];
  U[3] = W[3] / (g.gamma - 1.0) + 0.5 * W[0] * (W[1] * W[1] + W[2] * W[2]);
  if constexpr (NV == 5) U[4] = W[0] * W[4];
  return U;
}

/// Chain rule from primitive to conservative variables: given J_W = dF/dW at the state with
/// primitive W, returns dF/dU = J_W dW/dU, with (rho, u, v, p, nt) = W(U):
///   du/dU = (-u/rho, 1/rho, 0, 0[, 0]),   dv/dU = (-v/rho, 0, 1/rho, 0[, 0]),
///   dp/dU = (gamma - 1)(|u|^2/2, -u, -v, 1[, 0]),   dnt/dU = (-nt/rho, 0, 0, 0, 1/rho).
/// Used by the hand-assembled flux Jacobians (inviscid.hpp, viscous.hpp).
template <int NV>
inline Mat<NV> primitive_to_conservative_chain(const Mat<NV>& JW, const Vec<NV>& W, const Gas& g) {
  const double gm1 = g.gamma - 1.0;
  const double inv_rho = 1.0 / W[0];
  const double u = W[1], v = W[2];
  Mat<NV> JU;
  JU.col(0) = JW.col(0) - (u * inv_rho) * JW.col(1) - (v * inv_rho) * JW.col(2) +
              (0.5 * gm1 * (u * u + v * v)) * JW.col(3);
  JU.col(1) = inv_rho * JW.col(1) - (gm1 * u) * JW.col(3);
  JU.col(2) = inv_rho * JW.col(2) - (gm1 * v) * JW.col(3);
  JU.col(3) = gm1 * JW.col(3);
  if constexpr (NV == 5) {
    JU.col(0) -= (W[4] * inv_rho) * JW.col(4);
    JU.col(4) = inv_rho * JW.col(4);
  }
  return JU;
}

/// Temperature T = p/(rho R) (non-dimensional, T_inf = 1).
template <class S>
inline S temperature(const S& rho, const S& p, const Gas& g) {
  return p / (rho * g.r_gas);
}
/// Speed of sound c = sqrt(gamma p/rho).
template <class S>
inline S sound_speed(const S& rho, const S& p, const Gas& g) {
  return sqrt(g.gamma * p / rho);
}

/// Eigen-vector wrappers of the conversions.
template <int NV>
inline Vec<NV> primitive(const Vec<NV>& U, const Gas& g) {
  State<double, NV> u;
  for (int k = 0; k < NV; ++k) u[k] = U[k];
  const auto w = to_primitive<double, NV>(u, g);
  return Eigen::Map<const Vec<NV>>(w.data());
}
template <int NV>
inline Vec<NV> conservative(const Vec<NV>& W, const Gas& g) {
  State<double, NV> w;
  for (int k = 0; k < NV; ++k) w[k] = W[k];
  const auto u = to_conservative<double, NV>(w, g);
  return Eigen::Map<const Vec<NV>>(u.data());
}

/// Mach number |u|/c of a primitive state.
template <int NV>
inline double mach_number(const Vec<NV>& W, const Gas& g) {
  return std::hypot(W[1], W[2]) / sound_speed(W[0], W[3], g);
}
/// Total temperature T0 = T (1 + (gamma-1)/2 M^2) of a primitive state.
template <int NV>
inline double total_temperature(const Vec<NV>& W, const Gas& g) {
  const double m = mach_number<NV>(W, g);
  return temperature(W[0], W[3], g) * (1.0 + 0.5 * (g.gamma - 1.0) * m * m);
}
/// Isentropic total pressure p0 = p (1 + (gamma-1)/2 M^2)^(gamma/(gamma-1)).
template <int NV>
inline double total_pressure(const Vec<NV>& W, const Gas& g) {
  const double m = mach_number<NV>(W, g);
  return W[3] * std::pow(1.0 + 0.5 * (g.gamma - 1.0) * m * m, g.gamma / (g.gamma - 1.0));
}
/// Total enthalpy H = cp T + |u|^2/2.
template <int NV>
inline double total_enthalpy(const Vec<NV>& W, const Gas& g) {
  return g.gamma / (g.gamma - 1.0) * W[3] / W[0] + 0.5 * (W[1] * W[1] + W[2] * W[2]);
}

/// The freestream: inputs and the derived non-dimensional state (see the file comment).
struct Freestream {
  double mach = 0.2;             ///< freestream Mach number (> 0)
  double reynolds = 1e5;         ///< Reynolds number per chord (> 0)
  double alpha_deg = 0.0;        ///< angle of attack in degrees
  double temperature_k = 300.0;  ///< freestream temperature in kelvin (for Sutherland)
  double nu_tilde_factor = 3.0;  ///< nu_tilde_inf / nu_inf (TMR: 3)
  Gas gas;                       ///< gas with R = 1/(gamma M^2)

  double rho = 1.0;       ///< density
  double u = 1.0;         ///< x velocity = cos(alpha)
  double v = 0.0;         ///< y velocity = sin(alpha)
  double p = 0.0;         ///< pressure = 1/(gamma M^2)
  double mu = 0.0;        ///< laminar viscosity = 1/Re
  double nu_tilde = 0.0;  ///< SA working variable = nu_tilde_factor * mu / rho

  /// Builds the freestream. Throws std::invalid_argument naming the offending argument and its
  /// allowed range (mach in (0, 10], reynolds > 0, |alpha_deg| < 90, temperature_k > 0,
  /// nu_tilde_factor >= 0, gamma > 1, prandtl > 0, prandtl_t > 0).
  static Freestream make(double mach, double reynolds, double alpha_deg, double temperature_k,
                         double nu_tilde_factor = 3.0, double gamma = 1.4, double prandtl = 0.72,
                         double prandtl_t = 0.9);

  /// Viscosity law consistent with this freestream (mu_inf = 1/Re, s = 110.4 K / T_inf).
  ViscosityLaw viscosity(ViscosityLaw::Kind kind) const;

  /// Primitive state (rho, u, v, p[, nu_tilde]).
  template <int NV>
  Vec<NV> primitive() const {
    Vec<NV> W;
    W[0] = rho;
    W[1] = u;
    W[2] = v;
    W[3] = p;
    if constexpr (NV == 5) W[4] = nu_tilde;
    return W;
  }
  /// Conservative state.
  template <int NV>
  Vec<NV> conservative() const {
    return flow::conservative<NV>(primitive<NV>(), gas);
  }
};

}  // namespace flow
