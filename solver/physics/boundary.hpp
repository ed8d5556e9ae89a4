#pragma once
/// Boundary states as pure functions of the interior state, with exact Jacobians dU_b/dU_i.
///
/// Each function returns the conservative state U_b on the boundary face (the "right" state of
/// the face whose outward unit normal n points out of the domain), given the interior cell state
/// U_i. The face loop evaluates the numerical flux F(U_i, U_b) (far field, inflow, outflow,
/// symmetry ghost) or, at walls, the physical flux F_n(U_b) (exactly zero mass flux, pressure
/// only) and uses U_b as the face value in the gradients and the viscous flux.
///  - Adiabatic no-slip wall moving with velocity u_w: rho_b = rho_i, u_b = u_w, p_b = p_i (zero
///    normal pressure gradient, so T_b = T_i, zero heat flux), nt_b = 0 (TMR).
///  - Characteristic far field (Riemann invariants of the 1D normal problem; Blazek, CFD
///    Principles and Applications, 3rd ed., sec. 8.3; Jameson & Baker AIAA 83-1929):
///      R+ = Vr_i + 2 c_i/(gamma-1),  R- = Vr_inf - 2 c_inf/(gamma-1),  Vr = u.n - vgn,
///      Vr_b = (R+ + R-)/2,  c_b = (gamma-1)(R+ - R-)/4,
///    tangential velocity, entropy p/rho^gamma and nt from the interior where Vr_b > 0 (outflow),
///    from the freestream otherwise; supersonic normal flow takes all from the upwind side.
///  - Point-vortex far-field correction for a lifting airfoil (Thomas & Salas, AIAA J. 24, 1986;
///    Blazek sec. 8.3.1): Gamma = |u_inf| c CL/2, beta = sqrt(1 - M^2), theta the polar angle
///    about the vortex point (quarter chord),
///      u = u_inf + Gamma beta sin(theta) / (2 pi r (1 - M^2 sin^2(theta - alpha))),
///      v = v_inf - Gamma beta cos(theta) / (2 pi r (1 - M^2 sin^2(theta - alpha))),
///    p and rho from constant total enthalpy and entropy.
///  - Subsonic inflow: total pressure p0, total temperature T0, flow direction and nt given;
///    the static pressure is extrapolated from the interior (the one outgoing characteristic),
///      M^2 = 2/(gamma-1) [(p0/p)^((gamma-1)/gamma) - 1]  (clipped at 0 if p > p0),
///      T = T0/(1 + (gamma-1)/2 M^2), rho = p/(R T), u = M c dir.
///  - Subsonic outflow: static pressure imposed, rho, u, v, nt extrapolated; a supersonic normal
///    outflow (Vr_i >= c_i) extrapolates everything.
///  - Symmetry: mirror ghost, u_b = u_i - 2 (u_i.n) n, other primitives copied. The Roe flux
///    F(U_i, U_b) then has exactly zero mass flux.
#include <cmath>
#include <numbers>

#include "solver/physics/dual.hpp"
#include "solver/physics/gas.hpp"
#include "solver/physics/inviscid.hpp"

namespace flow {

/// Point-vortex correction of the far-field state.
struct PointVortex {
  bool enabled = false;
  double cl = 0.0;                ///< lift coefficient (from the current solution)
  double chord = 1.0;             ///< reference chord
  Vec2 center = Vec2(0.25, 0.0);  ///< vortex position (quarter chord)
};

/// Freestream primitive state at point x, with the point-vortex correction if enabled.
/// For NV = 5 the last entry is the freestream nu_tilde.
template <int NV>
inline Vec<NV> farfield_primitive(const Freestream& fs, const Vec2& x, const PointVortex& pv) {
  Vec<NV> W = fs.primitive<NV>();
  if (!pv.enabled) return W;
  const Vec2 r = x - pv.center;
  const double rad = r.norm();
  if (rad <= 0.0) return W;
  const double g = fs.gas.gamma;
  const double m2 = fs.mach * fs.mach;
  const double vinf2 = fs.u * fs.u + fs.v * fs.v;
  const double circ = 0.5 * std::sqrt(vinf2) * pv.chord * pv.cl;
  const double beta = std::sqrt(1.0 - m2);
  const double theta = std::atan2(r[1], r[0]);
  const double alpha = fs.alpha_deg * std::numbers::pi / 180.0;
  const double s = std::sin(theta - alpha);
  const double f = circ * beta / (2.0 * std::numbers::pi * rad * (1.0 - m2 * s * s));
  W[1] = fs.u + f * std::sin(theta);
  W[2] = fs.v - f * std::cos(theta);
  const double q2 = W[1] * W[1] + W[2] * W[2];
  const double e = (g - 1.0) / g;
  W[3] = std::pow(std::pow(fs.p, e) + e * fs.rho / std::pow(fs.p, 1.0 / g) * 0.5 * (vinf2 - q2),
                  1.0 / e);
  W[0] = fs.rho * std::pow(W[3] / fs.p, 1.0 / g);
  return W;
}

/// Wall kernel: no-slip adiabatic wall with wall velocity uw.
template <class S, int NV>
inline State<S, NV> wall_state_t(const State<S, NV>& Ui, const Vec2& uw, const Gas& g) {
  const State<S, NV> Wi = to_primitive<S, NV>(Ui, g);
  State<S, NV> Wb;
  Wb[0] = Wi[0];
  Wb[1] = S(uw[0]);
  Wb[2] = S(uw[1]);
  Wb[3] = Wi[3];
  if constexpr (NV == 5) Wb[4] = S(0.0);
  return to_conservative<S, NV>(Wb, g);
}

/// Far-field kernel: n outward unit normal, vgn normal grid speed, Winf freestream primitive.
template <class S, int NV>
inline State<S, NV> farfield_state_t(const State<S, NV>& Ui, const Vec2& n, double vgn,
                                     const Vec<NV>& Winf, const Gas& g) {
  const double gm1 = g.gamma - 1.0;
  const State<S, NV> Wi = to_primitive<S, NV>(Ui, g);
  const S ci = sound_speed<S>(Wi[0], Wi[3], g);
  const S vri = Wi[1] * n[0] + Wi[2] * n[1] - vgn;
  const double cinf = std::sqrt(g.gamma * Winf[3] / Winf[0]);
  const double vrinf = Winf[1] * n[0] + Winf[2] * n[1] - vgn;
  State<S, NV> Wb;
  if (value(vri) >= value(ci)) return Ui;  // supersonic outflow
  if (value(vri) <= -value(ci)) {          // supersonic inflow
    for (int k = 0; k < NV; ++k) Wb[k] = S(Winf[k]);
    return to_conservative<S, NV>(Wb, g);
  }
  const S rp = vri + 2.0 * ci / gm1;
  const double rm = vrinf - 2.0 * cinf / gm1;
  const S vrb = 0.5 * (rp + rm);
  const S cb = 0.25 * gm1 * (rp - rm);
  S entropy;
  if (value(vrb) > 0.0) {
    entropy = Wi[3] / pow(Wi[0], g.gamma);
    Wb[1] = Wi[1] + (vrb - vri) * n[0];
    Wb[2] = Wi[2] + (vrb - vri) * n[1];
    if constexpr (NV == 5) Wb[4] = Wi[4];
  } else {
    entropy = S(Winf[3] / std::pow(Winf[0], g.gamma));
    Wb[1] = Winf[1] + (vrb - vrinf) * n[0];
    Wb[2] = Winf[2] + (vrb - vrinf) * n[1];
    if constexpr (NV == 5) Wb[4] = S(Winf[4]);
  }
  Wb[0] = pow(cb * cb / (g.gamma * entropy), 1.0 / gm1);
  Wb[3] = Wb[0] * cb * cb / g.gamma;
  return to_conservative<S, NV>(Wb, g);
}

/// Subsonic inflow data.
struct InflowData {
  double total_pressure = 1.0;      ///< p0 (non-dimensional)
  double total_temperature = 1.0;   ///< T0 (non-dimensional, T_inf = 1)
  Vec2 direction = Vec2(1.0, 0.0);  ///< unit flow direction (into the domain)
  double nu_tilde = 0.0;            ///< inflow nu_tilde (3 nu_inf)
};

/// Subsonic-inflow kernel (static pressure extrapolated).
template <class S, int NV>
inline State<S, NV> inflow_state_t(const State<S, NV>& Ui, const InflowData& in, const Gas& g) {
  const double gm1 = g.gamma - 1.0;
  const State<S, NV> Wi = to_primitive<S, NV>(Ui, g);
  const S p = Wi[3];
  S m2 = (2.0 / gm1) * (pow(in.total_pressure / p, gm1 / g.gamma) - 1.0);
  if (value(m2) < 0.0) m2 = S(0.0);
  const S T = in.total_temperature / (1.0 + 0.5 * gm1 * m2);
  // m2 = 0 (interior pressure at or above p0: the inflow stagnates) has speed 0; sqrt would
  // give an infinite derivative there, so the branch is taken explicitly (derivative 0).
  const S speed = value(m2) > 0.0 ? S(sqrt(m2 * g.gamma * g.r_gas * T)) : S(0.0);
  State<S, NV> Wb;
  Wb[0] = p / (g.r_gas * T);
  Wb[1] = speed * in.direction[0];
  Wb[2] = speed * in.direction[1];
  Wb[3] = p;
  if constexpr (NV == 5) Wb[4] = S(in.nu_tilde);
  return to_conservative<S, NV>(Wb, g);
}

/// Subsonic-outflow kernel: static pressure p_out imposed unless the normal outflow is
/// supersonic.
template <class S, int NV>
inline State<S, NV> outflow_state_t(const State<S, NV>& Ui, const Vec2& n, double vgn, double p_out,
                                    const Gas& g) {
  State<S, NV> Wb = to_primitive<S, NV>(Ui, g);
  const S ci = sound_speed<S>(Wb[0], Wb[3], g);
  const S vri = Wb[1] * n[0] + Wb[2] * n[1] - vgn;
  if (value(vri) >= value(ci)) return Ui;
  Wb[3] = S(p_out);
  return to_conservative<S, NV>(Wb, g);
}

/// Symmetry kernel: mirror ghost state.
template <class S, int NV>
inline State<S, NV> symmetry_state_t(const State<S, NV>& Ui, const Vec2& n) {
  State<S, NV> Ub = Ui;
  const S mn = Ui[1] * n[0] + Ui[2] * n[1];
  Ub[1] = Ui[1] - 2.0 * mn * n[0];
  Ub[2] = Ui[2] - 2.0 * mn * n[1];
  return Ub;
}

/// Evaluates a one-state kernel with duals; returns U_b and dU_b/dU_i.
template <int NV, class Kernel>
inline Vec<NV> one_state_jacobian(const Vec<NV>& Ui, Kernel&& kernel, Mat<NV>& dUb_dUi) {
  using D = Dual<NV>;
  State<D, NV> u;
  for (int k = 0; k < NV; ++k) u[k] = D::seed(Ui[k], k);
  const State<D, NV> b = kernel(u);
  Vec<NV> Ub;
  for (int i = 0; i < NV; ++i) {
    Ub[i] = b[i].v;
    for (int k = 0; k < NV; ++k) dUb_dUi(i, k) = b[i].d[k];
  }
  return Ub;
}

/// No-slip adiabatic wall state (conservative) for wall velocity uw, and dU_b/dU_i.
template <int NV>
inline Vec<NV> wall_state(const Vec<NV>& Ui, const Vec2& uw, const Gas& g, Mat<NV>& J) {
  return one_state_jacobian<NV>(
      Ui, [&](const auto& u) { return wall_state_t<Dual<NV>, NV>(u, uw, g); }, J);
}
/// Characteristic far-field state (n outward, Winf from farfield_primitive), and dU_b/dU_i.
template <int NV>
inline Vec<NV> farfield_state(const Vec<NV>& Ui, const Vec2& n, double vgn, const Vec<NV>& Winf,
                              const Gas& g, Mat<NV>& J) {
  return one_state_jacobian<NV>(
      Ui, [&](const auto& u) { return farfield_state_t<Dual<NV>, NV>(u, n, vgn, Winf, g); }, J);
}
/// Subsonic-inflow state and dU_b/dU_i.
template <int NV>
inline Vec<NV> inflow_state(const Vec<NV>& Ui, const InflowData& in, const Gas& g, Mat<NV>& J) {
  return one_state_jacobian<NV>(
      Ui, [&](const auto& u) { return inflow_state_t<Dual<NV>, NV>(u, in, g); }, J);
}
/// Subsonic-outflow state and dU_b/dU_i.
template <int NV>
inline Vec<NV> outflow_state(const Vec<NV>& Ui, const Vec2& n, double vgn, double p_out,
                             const Gas& g, Mat<NV>& J) {
  return one_state_jacobian<NV>(
      Ui, [&](const auto& u) { return outflow_state_t<Dual<NV>, NV>(u, n, vgn, p_out, g); }, J);
}
/// Symmetry (mirror) ghost state and dU_b/dU_i.
template <int NV>
inline Vec<NV> symmetry_state(const Vec<NV>& Ui, const Vec2& n, Mat<NV>& J) {
  return one_state_jacobian<NV>(
      Ui, [&](const auto& u) { return symmetry_state_t<Dual<NV>, NV>(u, n); }, J);
}

/// Value-only versions (residual evaluation).
template <int NV>
inline Vec<NV> wall_state(const Vec<NV>& Ui, const Vec2& uw, const Gas& g) {
  return to_vec<NV>(wall_state_t<double, NV>(to_state<NV>(Ui), uw, g));
}
template <int NV>
inline Vec<NV> farfield_state(const Vec<NV>& Ui, const Vec2& n, double vgn, const Vec<NV>& Winf,
                              const Gas& g) {
  return to_vec<NV>(farfield_state_t<double, NV>(to_state<NV>(Ui), n, vgn, Winf, g));
}
template <int NV>
inline Vec<NV> inflow_state(const Vec<NV>& Ui, const InflowData& in, const Gas& g) {
  return to_vec<NV>(inflow_state_t<double, NV>(to_state<NV>(Ui), in, g));
}
template <int NV>
inline Vec<NV> outflow_state(const Vec<NV>& Ui, const Vec2& n, double vgn, double p_out,
                             const Gas& g) {
  return to_vec<NV>(outflow_state_t<double, NV>(to_state<NV>(Ui), n, vgn, p_out, g));
}
template <int NV>
inline Vec<NV> symmetry_state(const Vec<NV>& Ui, const Vec2& n) {
  return to_vec<NV>(symmetry_state_t<double, NV>(to_state<NV>(Ui), n));
}

}  // namespace flow
