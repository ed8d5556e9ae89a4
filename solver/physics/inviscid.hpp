#pragma once
/// Inviscid fluxes on a moving (ALE) face: physical flux, Roe and HLLC numerical fluxes, and
/// their exact Jacobians with respect to both states.
///
/// A face with unit normal n (pointing from the left state L to the right state R) moving with
/// normal grid speed vgn = v_g . n carries the relative flux
///   F_n(U) = F(U).n - vgn U = ( rho Vr, rho u Vr + p nx, rho v Vr + p ny, rho E Vr + p Vn,
///                               rho nt Vr ),   Vn = u.n, Vr = Vn - vgn,
/// per unit face length (the caller multiplies by the face length). The SA variable is a passive
/// scalar carried by the mass flux (its upwinding follows the entropy/shear wave).
///
/// Roe (Roe, JCP 43, 1981) with Roe averages  w = sqrt(rho_L)/(sqrt(rho_L) + sqrt(rho_R)),
/// u~ = w u_L + (1-w) u_R (same for v, H, nt), rho~ = sqrt(rho_L rho_R),
/// c~^2 = (gamma-1)(H~ - |u~|^2/2), eigenvalues Vr~ - c~, Vr~, Vr~ + c~ of the relative system:
///   F = (F_n(U_L) + F_n(U_R))/2 - (1/2) sum_k |lambda_k| alpha_k r_k,
///   alpha_1,3 = (dp -/+ rho~ c~ dVn)/(2 c~^2), alpha_2 = drho - dp/c~^2, shear rho~ (du - dVn n),
///   passive scalar rho~ dnt on the entropy wave.
/// Harten's entropy fix on the acoustic waves (Harten, JCP 49, 1983):
///   |lambda| -> (lambda^2 + delta^2)/(2 delta) where |lambda| < delta,
///   delta = entropy_fix * (|Vr~| + c~)  (a fraction of the spectral radius; default 0.05).
/// It is not applied to the linear (entropy/shear) waves, whose eigenvalue vanishes at walls and
/// would otherwise add dissipation inside boundary layers.
///
/// Low Mach numbers: the acoustic part of the Roe dissipation puts (1/2) rho~ c~ dVn into the
/// momentum flux. With c~ = 1/M in our units and dVn = O(h) at second order, this is
/// O(h/M) against physical pressure differences of O(rho |u|^2) = O(1): plain Roe's pressure
/// error grows like 1/M (in terms of p/p_inf, discrete fluctuations scale as O(M) instead of the
/// continuous O(M^2); Guillard & Viozat, Comput. Fluids 28, 1999). At M = 0.09-0.2 this is a
/// 5-11x amplification of the dissipation on pressure compared with M = 1: acceptable on
/// fine grids, visible as smeared suction peaks and extra drag on coarse ones. Option
/// `low_mach = rieper` applies Rieper's LMRoe fix (Rieper, JCP 230, 2011): the normal velocity
/// jump in the acoustic wave strengths is scaled by z = min(1, |u~|/c~), which restores the
/// O(M^2) pressure fluctuations; for M >= 1 it is plain Roe.
///
/// HLLC (Toro, Spruce & Speares, Shock Waves 4, 1994; Batten et al., SISC 18, 1997) with Einfeldt
/// wave speeds S_L = min(Vn_L - c_L, Vn~ - c~), S_R = max(Vn_R + c_R, Vn~ + c~), contact S_M,
/// star states U*_K = rho_K (S_K - Vn_K)/(S_K - S_M) (1, u_K + (S_M - Vn_K) n,
/// E_K/rho_K + (S_M - Vn_K)(S_M + p_K/(rho_K (S_K - Vn_K))), nt_K); the flux of the region
/// containing the face speed vgn, F_K + S_K (U*_K - U_K) - vgn U*_K in the star regions.
///
/// Jacobians: exact derivatives of the complete flux (Roe average, |lambda|, entropy fix and
/// low-Mach factor included; at a switch the active branch's one-sided derivative). HLLC's come
/// from the same templated code evaluated with forward-mode duals (dual.hpp). Roe's are
/// assembled by the chain rule through the flux's structure, with duals only through the
/// dissipation kernel (roe_flux_jacobian); the all-dual version (roe_flux_jacobian_ad) is kept
/// as its test reference.
#include <string>

#include "solver/physics/dual.hpp"
#include "solver/physics/gas.hpp"

namespace flow {

/// Dissipation options of the Roe flux.
struct RoeOptions {
  double entropy_fix = 0.05;  ///< Harten delta as a fraction of |Vr~| + c~ (0 disables)
  enum class LowMach { none, rieper };
  LowMach low_mach = LowMach::none;  ///< low-Mach correction of the acoustic dissipation
};

/// Inviscid numerical flux choice (config values "roe", "hllc").
enum class InviscidScheme { roe, hllc };

/// Geometry of one face for the inviscid flux.
struct FaceMotion {
  Vec2 n = Vec2(1.0, 0.0);  ///< unit normal from L to R
  double vgn = 0.0;         ///< normal grid speed v_g . n
};

/// Relative physical flux F(U).n - vgn U of conservative state U (templated kernel).
template <class S, int NV>
inline State<S, NV> physical_flux_t(const State<S, NV>& U, const FaceMotion& f, const Gas& g) {
  const State<S, NV> W = to_primitive<S, NV>(U, g);
  const S vn = W[1] * f.n[0] + W[2] * f.n[1];
  const S vr = vn - f.vgn;
  State<S, NV> F;
  F[0] = U[0] * vr;
  F[1] = U[1] * vr + W[3] * f.n[0];
  F[2] = U[2] * vr + W[3] * f.n[1];
  F[3] = U[3] * vr + W[3] * vn;
  if constexpr (NV == 5) F[4] = U[4] * vr;
  return F;
}

/// Roe-averaged face state (rho~, u~, v~, H~, nt~; nt~ unused when NV = 4).
template <class S>
struct RoeAverages {
  S rho, u, v, H, nt;
};
/// Jumps W_R - W_L of the primitive variables (rho, u, v, p, nt).
template <class S>
struct PrimitiveJumps {
  S rho, u, v, p, nt;
};

/// Roe averages of two primitive states (W: State<S, NV> or Vec<NV>) from sL, sR = sqrt(rho),
/// the weight wl = sL/(sL + sR) and the total enthalpies HL, HR, and the jumps W_R - W_L.
template <class S, int NV, class W>
inline void roe_averages_t(const W& WL, const W& WR, const S& sL, const S& sR, const S& wl,
                           const S& HL, const S& HR, RoeAverages<S>& a, PrimitiveJumps<S>& j) {
  const S wr = 1.0 - wl;
  a.rho = sL * sR;
  a.u = wl * WL[1] + wr * WR[1];
  a.v = wl * WL[2] + wr * WR[2];
  a.H = wl * HL + wr * HR;
  j.rho = WR[0] - WL[0];
  j.u = WR[1] - WL[1];
  j.v = WR[2] - WL[2];
  j.p = WR[3] - WL[3];
  if constexpr (NV == 5) {
    a.nt = wl * WL[4] + wr * WR[4];
    j.nt = WR[4] - WL[4];
  } else {
    a.nt = S(0.0);
    j.nt = S(0.0);
  }
}

/// Wave speeds of the Roe-averaged state: sound speed, normal and relative velocity, the
/// absolute eigenvalues with Harten's fix on the acoustic ones, and Rieper's factor z (1 when
/// the low-Mach fix is off).
template <class S>
struct RoeWaves {
  S q2, c2, c, vn, l1, l2, l3, z;
};
template <class S>
inline RoeWaves<S> roe_waves_t(const RoeAverages<S>& a, const FaceMotion& f, const Gas& g,
                               const RoeOptions& opt) {
  RoeWaves<S> w;
  w.q2 = a.u * a.u + a.v * a.v;
  w.c2 = (g.gamma - 1.0) * (a.H - 0.5 * w.q2);
  w.c = sqrt(w.c2);
  w.vn = a.u * f.n[0] + a.v * f.n[1];
  const S vr = w.vn - f.vgn;
  w.l1 = abs(vr - w.c);
  w.l2 = abs(vr);
  w.l3 = abs(vr + w.c);
  if (opt.entropy_fix > 0.0) {
    const S delta = opt.entropy_fix * (w.l2 + w.c);
    if (value(w.l1) < value(delta)) w.l1 = (w.l1 * w.l1 + delta * delta) / (2.0 * delta);
    if (value(w.l3) < value(delta)) w.l3 = (w.l3 * w.l3 + delta * delta) / (2.0 * delta);
  }
  w.z = S(1.0);
  if (opt.low_mach == RoeOptions::LowMach::rieper && value(w.q2) > 0.0)
    w.z = min_of<S>(sqrt(w.q2) / w.c, S(1.0));
  return w;
}

/// Roe dissipation sum_k |lambda_k| alpha_k r_k (file comment) from the Roe averages, their
/// waves and the primitive jumps; the Roe flux is the central flux minus half of it. Linear in
/// the jumps. The jumps' scalar type J is S or double (for derivatives in the averages alone).
template <class S, class J, int NV>
inline State<S, NV> roe_dissipation_t(const RoeAverages<S>& a, const RoeWaves<S>& w,
                                      const PrimitiveJumps<J>& j, const FaceMotion& f) {
  const double nx = f.n[0], ny = f.n[1];
  const J dvn = j.u * nx + j.v * ny;
  const S inv_c2 = 1.0 / w.c2;
  const S rc = a.rho * w.c * w.z * dvn;
  const S a1 = w.l1 * (0.5 * (j.p - rc) * inv_c2);
  const S a3 = w.l3 * (0.5 * (j.p + rc) * inv_c2);
  const S a2 = w.l2 * (j.rho - j.p * inv_c2);
  const S sh = w.l2 * a.rho;  // shear-wave strength factor

  const S a13 = a1 + a3;
  const S a31 = (a3 - a1) * w.c;
  const S d0 = a13 + a2;
  State<S, NV> D;
  D[0] = d0;
  D[1] = d0 * a.u + a31 * nx + sh * (j.u - dvn * nx);
  D[2] = d0 * a.v + a31 * ny + sh * (j.v - dvn * ny);
  D[3] = a13 * a.H + a31 * w.vn + a2 * (0.5 * w.q2) + sh * (a.u * j.u + a.v * j.v - w.vn * dvn);
  if constexpr (NV == 5) D[4] = d0 * a.nt + sh * j.nt;
  return D;
}

/// dD/d(jumps) of roe_dissipation_t (columns rho, u, v, p, nt) at fixed averages: the Roe
/// matrix |A~| in primitive jumps, written out from the formulas above.
template <int NV>
inline Mat<NV> roe_dissipation_jump_jacobian(const RoeAverages<double>& a,
                                             const RoeWaves<double>& w, const FaceMotion& f) {
  const double nx = f.n[0], ny = f.n[1];
  const double inv_c2 = 1.0 / w.c2;
  const double p1 = 0.5 * w.l1 * inv_c2, p3 = 0.5 * w.l3 * inv_c2;
  const double rcz = a.rho * w.c * w.z;
  const double sh = w.l2 * a.rho;
  // Gradients of a1 + a3, (a3 - a1) c and a2 over the jumps (rho, u, v, p, nt).
  Vec<NV> g13 = Vec<NV>::Zero(), g31 = Vec<NV>::Zero(), g2 = Vec<NV>::Zero();
  g13[1] = (p3 - p1) * rcz * nx;
  g13[2] = (p3 - p1) * rcz * ny;
  g13[3] = p1 + p3;
  g31[1] = w.c * (p3 + p1) * rcz * nx;
  g31[2] = w.c * (p3 + p1) * rcz * ny;
  g31[3] = w.c * (p3 - p1);
  g2[0] = w.l2;
  g2[3] = -w.l2 * inv_c2;
  const Vec<NV> gd0 = g13 + g2;
  Mat<NV> M;
  M.row(0) = gd0.transpose();
  M.row(1) = (a.u * gd0 + nx * g31).transpose();
  M.row(2) = (a.v * gd0 + ny * g31).transpose();
  M.row(3) = (a.H * g13 + w.vn * g31 + (0.5 * w.q2) * g2).transpose();
  // Shear terms sh (du - dvn nx), sh (dv - dvn ny), sh (u du + v dv - vn dvn), sh dnt.
  M(1, 1) += sh * (1.0 - nx * nx);
  M(1, 2) -= sh * nx * ny;
  M(2, 1) -= sh * nx * ny;
  M(2, 2) += sh * (1.0 - ny * ny);
  M(3, 1) += sh * (a.u - w.vn * nx);
  M(3, 2) += sh * (a.v - w.vn * ny);
  if constexpr (NV == 5) {
    M.row(4) = (a.nt * gd0).transpose();
    M(4, 4) += sh;
  }
  return M;
}

/// Roe flux with Harten's entropy fix and optional low-Mach fix (templated kernel).
template <class S, int NV>
inline State<S, NV> roe_flux_t(const State<S, NV>& UL, const State<S, NV>& UR, const FaceMotion& f,
                               const Gas& g, const RoeOptions& opt) {
  const double nx = f.n[0], ny = f.n[1];
  const State<S, NV> WL = to_primitive<S, NV>(UL, g);
  const State<S, NV> WR = to_primitive<S, NV>(UR, g);
  const S vnL = WL[1] * nx + WL[2] * ny;
  const S vnR = WR[1] * nx + WR[2] * ny;
  const S HL = (UL[3] + WL[3]) / WL[0];
  const S HR = (UR[3] + WR[3]) / WR[0];

  // Central part: average of the relative physical fluxes.
  State<S, NV> F;
  {
    const S vrL = vnL - f.vgn, vrR = vnR - f.vgn;
    F[0] = 0.5 * (UL[0] * vrL + UR[0] * vrR);
    F[1] = 0.5 * (UL[1] * vrL + UR[1] * vrR + (WL[3] + WR[3]) * nx);
    F[2] = 0.5 * (UL[2] * vrL + UR[2] * vrR + (WL[3] + WR[3]) * ny);
    F[3] = 0.5 * (UL[3] * vrL + UR[3] * vrR + WL[3] * vnL + WR[3] * vnR);
    if constexpr (NV == 5) F[4] = 0.5 * (UL[4] * vrL + UR[4] * vrR);
  }

  // Roe averages and jumps.
  const S sL = sqrt(WL[0]), sR = sqrt(WR[0]);
  const S wl = sL / (sL + sR);
  RoeAverages<S> a;
  PrimitiveJumps<S> j;
  roe_averages_t<S, NV>(WL, WR, sL, sR, wl, HL, HR, a, j);
  const State<S, NV> D = roe_dissipation_t<S, S, NV>(a, roe_waves_t<S>(a, f, g, opt), j, f);
  for (int k = 0; k < NV; ++k) F[k] -= 0.5 * D[k];
  return F;
}

/// HLLC flux on a moving face (templated kernel).
template <class S, int NV>
inline State<S, NV> hllc_flux_t(const State<S, NV>& UL, const State<S, NV>& UR, const FaceMotion& f,
                                const Gas& g) {
  const double nx = f.n[0], ny = f.n[1];
  const State<S, NV> WL = to_primitive<S, NV>(UL, g);
  const State<S, NV> WR = to_primitive<S, NV>(UR, g);
  const S vnL = WL[1] * nx + WL[2] * ny;
  const S vnR = WR[1] * nx + WR[2] * ny;
  const S cL = sound_speed<S>(WL[0], WL[3], g);
  const S cR = sound_speed<S>(WR[0], WR[3], g);
  // Einfeldt speeds from the Roe average.
  const S sqL = sqrt(WL[0]), sqR = sqrt(WR[0]);
  const S wl = sqL / (sqL + sqR), wr = 1.0 - wl;
  const S u = wl * WL[1] + wr * WR[1];
  const S v = wl * WL[2] + wr * WR[2];
  const S H = wl * (UL[3] + WL[3]) / WL[0] + wr * (UR[3] + WR[3]) / WR[0];
  const S c = sqrt((g.gamma - 1.0) * (H - 0.5 * (u * u + v * v)));
  const S vn = u * nx + v * ny;
  const S sl = min_of<S>(vnL - cL, vn - c);
  const S sr = max_of<S>(vnR + cR, vn + c);
  const S mL = WL[0] * (sl - vnL);
  const S mR = WR[0] * (sr - vnR);
  const S sm = (WR[3] - WL[3] + mL * vnL - mR * vnR) / (mL - mR);

  const auto star = [&](const State<S, NV>& U, const State<S, NV>& W, const S& vnK, const S& sK) {
    const S fac = W[0] * (sK - vnK) / (sK - sm);
    State<S, NV> us;
    us[0] = fac;
    us[1] = fac * (W[1] + (sm - vnK) * nx);
    us[2] = fac * (W[2] + (sm - vnK) * ny);
    us[3] = fac * (U[3] / W[0] + (sm - vnK) * (sm + W[3] / (W[0] * (sK - vnK))));
    if constexpr (NV == 5) us[4] = fac * W[4];
    return us;
  };
  const FaceMotion fixed{f.n, 0.0};
  State<S, NV> F;
  if (f.vgn <= value(sl)) {
    F = physical_flux_t<S, NV>(UL, f, g);
  } else if (f.vgn >= value(sr)) {
    F = physical_flux_t<S, NV>(UR, f, g);
  } else if (f.vgn <= value(sm)) {
    const State<S, NV> fl = physical_flux_t<S, NV>(UL, fixed, g);
    const State<S, NV> us = star(UL, WL, vnL, sl);
    for (int k = 0; k < NV; ++k) F[k] = fl[k] + sl * (us[k] - UL[k]) - f.vgn * us[k];
  } else {
    const State<S, NV> fr = physical_flux_t<S, NV>(UR, fixed, g);
    const State<S, NV> us = star(UR, WR, vnR, sr);
    for (int k = 0; k < NV; ++k) F[k] = fr[k] + sr * (us[k] - UR[k]) - f.vgn * us[k];
  }
  return F;
}

/// Evaluates a two-state kernel `kernel(UL, UR)` with duals seeded on both states; returns the
/// flux and the exact Jacobians dF/dU_L, dF/dU_R.
template <int NV, class Kernel>
inline void two_state_jacobian(const Vec<NV>& UL, const Vec<NV>& UR, Kernel&& kernel, Vec<NV>& flux,
                               Mat<NV>& dF_dUL, Mat<NV>& dF_dUR) {
  using D = Dual<2 * NV>;
  State<D, NV> l, r;
  for (int k = 0; k < NV; ++k) {
    l[k] = D::seed(UL[k], k);
    r[k] = D::seed(UR[k], NV + k);
  }
  const State<D, NV> F = kernel(l, r);
  for (int i = 0; i < NV; ++i) {
    flux[i] = F[i].v;
    for (int k = 0; k < NV; ++k) {
      dF_dUL(i, k) = F[i].d[k];
      dF_dUR(i, k) = F[i].d[NV + k];
    }
  }
}

/// Relative physical flux F(U).n - vgn U per unit face length (conservative U).
template <int NV>
inline Vec<NV> physical_flux(const Vec<NV>& U, const FaceMotion& f, const Gas& g) {
  return to_vec<NV>(physical_flux_t<double, NV>(to_state<NV>(U), f, g));
}
/// Exact Jacobian d(F.n - vgn U)/dU.
template <int NV>
inline Mat<NV> physical_flux_jacobian(const Vec<NV>& U, const FaceMotion& f, const Gas& g) {
  using D = Dual<NV>;
  State<D, NV> u;
  for (int k = 0; k < NV; ++k) u[k] = D::seed(U[k], k);
  const State<D, NV> F = physical_flux_t<D, NV>(u, f, g);
  Mat<NV> J;
  for (int i = 0; i < NV; ++i)
    for (int k = 0; k < NV; ++k) J(i, k) = F[i].d[k];
  return J;
}

/// Roe flux per unit face length between conservative states UL, UR.
template <int NV>
inline Vec<NV> roe_flux(const Vec<NV>& UL, const Vec<NV>& UR, const FaceMotion& f, const Gas& g,
                        const RoeOptions& opt = {}) {
  return to_vec<NV>(roe_flux_t<double, NV>(to_state<NV>(UL), to_state<NV>(UR), f, g, opt));
}
/// Roe flux and its exact Jacobians by forward-mode duals through the whole kernel (10
/// directions for NV = 5). The reference for roe_flux_jacobian in the unit tests.
template <int NV>
inline void roe_flux_jacobian_ad(const Vec<NV>& UL, const Vec<NV>& UR, const FaceMotion& f,
                                 const Gas& g, const RoeOptions& opt, Vec<NV>& flux,
                                 Mat<NV>& dF_dUL, Mat<NV>& dF_dUR) {
  using D = Dual<2 * NV>;
  two_state_jacobian<NV>(
      UL, UR,
      [&](const State<D, NV>& l, const State<D, NV>& r) {
        return roe_flux_t<D, NV>(l, r, f, g, opt);
      },
      flux, dF_dUL, dF_dUR);
}

/// Relative physical flux F(U).n - vgn U (conservative U, primitive W of the same state) and
/// its Jacobian with respect to W = (rho, u, v, p[, nt]).
template <int NV>
inline void physical_flux_primitive_jacobian(const Vec<NV>& U, const Vec<NV>& W,
                                             const FaceMotion& f, const Gas& g, Vec<NV>& F,
                                             Mat<NV>& A) {
  const double nx = f.n[0], ny = f.n[1];
  const double rho = W[0], u = W[1], v = W[2], p = W[3];
  const double vn = u * nx + v * ny, vr = vn - f.vgn;
  F[0] = U[0] * vr;
  F[1] = U[1] * vr + p * nx;
  F[2] = U[2] * vr + p * ny;
  F[3] = U[3] * vr + p * vn;
  A(0, 0) = vr;
  A(0, 1) = rho * nx;
  A(0, 2) = rho * ny;
  A(0, 3) = 0.0;
  A(1, 0) = u * vr;
  A(1, 1) = rho * vr + U[1] * nx;
  A(1, 2) = U[1] * ny;
  A(1, 3) = nx;
  A(2, 0) = v * vr;
  A(2, 1) = U[2] * nx;
  A(2, 2) = rho * vr + U[2] * ny;
  A(2, 3) = ny;
  A(3, 0) = 0.5 * (u * u + v * v) * vr;
  A(3, 1) = U[1] * vr + (U[3] + p) * nx;
  A(3, 2) = U[2] * vr + (U[3] + p) * ny;
  A(3, 3) = vr / (g.gamma - 1.0) + vn;
  if constexpr (NV == 5) {
    F[4] = U[4] * vr;
    A(0, 4) = A(1, 4) = A(2, 4) = A(3, 4) = 0.0;
    A(4, 0) = W[4] * vr;
    A(4, 1) = U[4] * nx;
    A(4, 2) = U[4] * ny;
    A(4, 3) = 0.0;
    A(4, 4) = U[0] * vr;
  }
}

/// Roe flux and its exact Jacobians with respect to U_L and U_R, assembled by the chain rule
/// through the structure of the flux rather than by duals through all of it:
///   F = (F_n(W_L) + F_n(W_R))/2 - D(a, dW)/2,   a = Roe averages (rho~, u~, v~, H~, nt~),
///   dF/dW_L = A(W_L)/2 - (dD/da da/dW_L - dD/d(dW))/2,
///   dF/dW_R = A(W_R)/2 - (dD/da da/dW_R + dD/d(dW))/2,   dF/dU = dF/dW dW/dU,
/// with A the analytic primitive Jacobian of the physical flux, da/dW from the formulas of the
/// averages (sparse), dD/da from a dual pass seeded on the averages alone through the waves and
/// the dissipation kernel (|lambda|, entropy fix and low-Mach factor included), and dD/d(dW)
/// written out (roe_dissipation_jump_jacobian; D is linear in the jumps). Equal to
/// roe_flux_jacobian_ad to round-off (unit test), at a fraction of its cost (bench_physics).
/// roe_flux_primitive_jacobian gives dF/dW_L, dF/dW_R (WL, WR the primitives of UL, UR), for
/// callers that add other primitive Jacobians before the one chain rule to U.
template <int NV>
inline void roe_flux_primitive_jacobian(const Vec<NV>& UL, const Vec<NV>& UR, const Vec<NV>& WL,
                                        const Vec<NV>& WR, const FaceMotion& f, const Gas& g,
                                        const RoeOptions& opt, Vec<NV>& flux, Mat<NV>& JWL,
                                        Mat<NV>& JWR) {
  Vec<NV> FL, FR;
  Mat<NV> AL, AR;
  physical_flux_primitive_jacobian<NV>(UL, WL, f, g, FL, AL);
  physical_flux_primitive_jacobian<NV>(UR, WR, f, g, FR, AR);

  // Roe averages, and their derivatives with respect to W_L and W_R (rows rho~, u~, v~, H~,
  // nt~; columns rho, u, v, p, nt).
  const double sL = std::sqrt(WL[0]), sR = std::sqrt(WR[0]), s = sL + sR;
  const double wl = sL / s, wr = 1.0 - wl;
  const double HL = (UL[3] + WL[3]) / WL[0], HR = (UR[3] + WR[3]) / WR[0];
  const double wl_rL = sR / (2.0 * sL * s * s);   // d wl / d rho_L
  const double wl_rR = -sL / (2.0 * sR * s * s);  // d wl / d rho_R
  const double kh = g.gamma / (g.gamma - 1.0);    // H = kh p/rho + |u|^2/2
  Mat<NV> aL = Mat<NV>::Zero(), aR = Mat<NV>::Zero();
  aL(0, 0) = 0.5 * sR / sL;
  aR(0, 0) = 0.5 * sL / sR;
  for (int k = 1; k <= 2; ++k) {
    aL(k, 0) = (WL[k] - WR[k]) * wl_rL;
    aR(k, 0) = (WL[k] - WR[k]) * wl_rR;
    aL(k, k) = wl;
    aR(k, k) = wr;
  }
  aL(3, 0) = (HL - HR) * wl_rL - wl * kh * WL[3] / (WL[0] * WL[0]);
  aR(3, 0) = (HL - HR) * wl_rR - wr * kh * WR[3] / (WR[0] * WR[0]);
  aL(3, 1) = wl * WL[1];
  aR(3, 1) = wr * WR[1];
  aL(3, 2) = wl * WL[2];
  aR(3, 2) = wr * WR[2];
  aL(3, 3) = wl * kh / WL[0];
  aR(3, 3) = wr * kh / WR[0];

  RoeAverages<double> av;
  PrimitiveJumps<double> j;
  roe_averages_t<double, NV>(WL, WR, sL, sR, wl, HL, HR, av, j);
  if constexpr (NV == 5) {
    aL(4, 0) = (WL[4] - WR[4]) * wl_rL;
    aR(4, 0) = (WL[4] - WR[4]) * wl_rR;
    aL(4, 4) = wl;
    aR(4, 4) = wr;
  }
  // dD/da by duals seeded on the averages (jumps plain numbers); the waves depend on (u~, v~, H~)
  // alone, so they run with those three directions and are then placed among the NV.
  using D3 = Dual<3>;
  RoeAverages<D3> a3{D3(av.rho), D3::seed(av.u, 0), D3::seed(av.v, 1), D3::seed(av.H, 2),
                     D3(av.nt)};
  const RoeWaves<D3> w3 = roe_waves_t<D3>(a3, f, g, opt);
  using D = Dual<NV>;
  const auto lift = [](const D3& x) {
    D r(x.v);
    for (int k = 0; k < 3; ++k) r.d[1 + k] = x.d[k];
    return r;
  };
  const RoeWaves<D> wd{lift(w3.q2), lift(w3.c2), lift(w3.c),  lift(w3.vn),
                       lift(w3.l1), lift(w3.l2), lift(w3.l3), lift(w3.z)};
  RoeAverages<D> a;
  a.rho = D::seed(av.rho, 0);
  a.u = D::seed(av.u, 1);
  a.v = D::seed(av.v, 2);
  a.H = D::seed(av.H, 3);
  a.nt = D(0.0);
  if constexpr (NV == 5) a.nt = D::seed(av.nt, 4);
  const State<D, NV> Dis = roe_dissipation_t<D, double, NV>(a, wd, j, f);
  const RoeWaves<double> wv{w3.q2.v, w3.c2.v, w3.c.v, w3.vn.v, w3.l1.v, w3.l2.v, w3.l3.v, w3.z.v};
  const Mat<NV> Dj = roe_dissipation_jump_jacobian<NV>(av, wv, f);
  Mat<NV> Da;
  for (int i = 0; i < NV; ++i) {
    flux[i] = 0.5 * (FL[i] + FR[i]) - 0.5 * Dis[i].v;
    for (int k = 0; k < NV; ++k) Da(i, k) = Dis[i].d[k];
  }
  // Da * da/dW with the sparsity of da/dW (column 0 full; u~, v~, nt~ on their own column;
  // H~ on u, v, p).
  const auto chain_avg = [&Da](const Mat<NV>& da) {
    Mat<NV> P;
    P.col(0) = Da * da.col(0);
    P.col(1) = Da.col(1) * da(1, 1) + Da.col(3) * da(3, 1);
    P.col(2) = Da.col(2) * da(2, 2) + Da.col(3) * da(3, 2);
    P.col(3) = Da.col(3) * da(3, 3);
    if constexpr (NV == 5) P.col(4) = Da.col(4) * da(4, 4);
    return P;
  };
  JWL = 0.5 * (AL - chain_avg(aL) + Dj);
  JWR = 0.5 * (AR - chain_avg(aR) - Dj);
}
template <int NV>
inline void roe_flux_jacobian(const Vec<NV>& UL, const Vec<NV>& UR, const FaceMotion& f,
                              const Gas& g, const RoeOptions& opt, Vec<NV>& flux, Mat<NV>& dF_dUL,
                              Mat<NV>& dF_dUR) {
  const Vec<NV> WL = primitive<NV>(UL, g), WR = primitive<NV>(UR, g);
  Mat<NV> JWL, JWR;
  roe_flux_primitive_jacobian<NV>(UL, UR, WL, WR, f, g, opt, flux, JWL, JWR);
  dF_dUL = primitive_to_conservative_chain<NV>(JWL, WL, g);
  dF_dUR = primitive_to_conservative_chain<NV>(JWR, WR, g);
}

/// HLLC flux per unit face length between conservative states UL, UR.
template <int NV>
inline Vec<NV> hllc_flux(const Vec<NV>& UL, const Vec<NV>& UR, const FaceMotion& f, const Gas& g) {
  return to_vec<NV>(hllc_flux_t<double, NV>(to_state<NV>(UL), to_state<NV>(UR), f, g));
}
/// HLLC flux and its exact Jacobians with respect to U_L and U_R.
template <int NV>
inline void hllc_flux_jacobian(const Vec<NV>& UL, const Vec<NV>& UR, const FaceMotion& f,
                               const Gas& g, Vec<NV>& flux, Mat<NV>& dF_dUL, Mat<NV>& dF_dUR) {
  using D = Dual<2 * NV>;
  two_state_jacobian<NV>(
      UL, UR,
      [&](const State<D, NV>& l, const State<D, NV>& r) { return hllc_flux_t<D, NV>(l, r, f, g); },
      flux, dF_dUL, dF_dUR);
}

/// Runtime-selected numerical flux (scheme from the configuration).
template <int NV>
inline Vec<NV> inviscid_flux(InviscidScheme scheme, const Vec<NV>& UL, const Vec<NV>& UR,
                             const FaceMotion& f, const Gas& g, const RoeOptions& opt) {
  return scheme == InviscidScheme::roe ? roe_flux<NV>(UL, UR, f, g, opt)
                                       : hllc_flux<NV>(UL, UR, f, g);
}
/// Runtime-selected numerical flux with exact Jacobians.
template <int NV>
inline void inviscid_flux_jacobian(InviscidScheme scheme, const Vec<NV>& UL, const Vec<NV>& UR,
                                   const FaceMotion& f, const Gas& g, const RoeOptions& opt,
                                   Vec<NV>& flux, Mat<NV>& dF_dUL, Mat<NV>& dF_dUR) {
  if (scheme == InviscidScheme::roe)
    roe_flux_jacobian<NV>(UL, UR, f, g, opt, flux, dF_dUL, dF_dUR);
  else
    hllc_flux_jacobian<NV>(UL, UR, f, g, flux, dF_dUL, dF_dUR);
}

}  // namespace flow
