#pragma once
/// Viscous (and SA diffusion) flux through a face, and its compact two-point Jacobian.
///
/// Face state: the average of the left and right primitive states, W_f = (W_L + W_R)/2 with
/// W = (rho, u, v, p, nt), T_f = p_f/(rho_f R). Gradient variables q = (u, v, T, nt).
/// With mu = mu(T_f) (gas.hpp), mu_t = rho nt fv1 for nt >= 0 and 0 for nt < 0 (SA-neg),
/// the flux per unit face length along the unit normal n is (Boussinesq stress without the
/// -(2/3) rho k delta term; TMR "Implementing turbulence models into the compressible RANS
/// equations"):
///   tau = (mu + mu_t) [grad u + grad u^T - (2/3)(div u) I],
///   Fv = ( 0, (tau n)_x, (tau n)_y, u.(tau n) + cp (mu/Pr + mu_t/Pr_t) grad T . n,
///          (1/sigma) rho (nu + nt fn) grad nt . n ),
/// fn = 1 for nt >= 0 and the SA-neg fn otherwise (sa_model.hpp). The residual of a cell is
/// sum over faces of (F_inviscid - Fv) length; the sign convention is that Fv is the diffusive
/// flux leaving through n.
///
/// Face gradient with the face-gradient correction (e.g. Mavriplis, AIAA 2003-3986; Blazek,
/// Computational Fluid Dynamics, 3rd ed., sec. 5.4):
///   grad_f = avg_grad + [(q_R - q_L)/|d| - avg_grad . e] e,   e = d/|d|,
/// d = centroid_R - centroid_L. For the compact ("two-point") preconditioner Jacobian avg_grad
/// is frozen and the two-point part, the face state and mu(T_f), mu_t(W_f) are differentiated
/// exactly with respect to U_L and U_R (by the chain rule through W_f and q_R - q_L,
/// viscous_flux_compact_jacobian; the all-dual viscous_flux_compact_jacobian_ad is its test
/// reference).
#include <Eigen/Core>

#include "solver/physics/dual.hpp"
#include "solver/physics/gas.hpp"
#include "solver/physics/sa_model.hpp"

namespace flow {

/// Gradients of (u, v, T, nt): column j holds d q_j/dx, d q_j/dy.
using Gradients = Eigen::Matrix<double, 2, 4>;

/// The same with a scalar type S (dual numbers): g(i, j) = d q_j / dx_i.
template <class S>
struct DualGradients {
  std::array<std::array<S, 4>, 2> g{};
  const S& operator()(int i, int j) const { return g[i][j]; }
  S& operator()(int i, int j) { return g[i][j]; }
};

/// Gradient variables q = (u, v, T, nt) of a primitive state (nt = 0 when NV = 4).
template <class S, int NV>
inline std::array<S, 4> gradient_variables_t(const State<S, NV>& W, const Gas& g) {
  std::array<S, 4> q;
  q[0] = W[1];
  q[1] = W[2];
  q[2] = temperature<S>(W[0], W[3], g);
  if constexpr (NV == 5)
    q[3] = W[4];
  else
    q[3] = S(0.0);
  return q;
}
template <int NV>
inline Eigen::Vector4d gradient_variables(const Vec<NV>& W, const Gas& g) {
  State<double, NV> w;
  for (int k = 0; k < NV; ++k) w[k] = W[k];
  const auto q = gradient_variables_t<double, NV>(w, g);
  return Eigen::Vector4d(q[0], q[1], q[2], q[3]);
}

/// Face-average primitive state W_f = (W_L + W_R)/2 from conservative states.
template <class S, int NV>
inline State<S, NV> viscous_face_state_t(const State<S, NV>& UL, const State<S, NV>& UR,
                                         const Gas& g) {
  const State<S, NV> WL = to_primitive<S, NV>(UL, g);
  const State<S, NV> WR = to_primitive<S, NV>(UR, g);
  State<S, NV> W;
  for (int k = 0; k < NV; ++k) W[k] = 0.5 * (WL[k] + WR[k]);
  return W;
}
template <int NV>
inline Vec<NV> viscous_face_state(const Vec<NV>& UL, const Vec<NV>& UR, const Gas& g) {
  State<double, NV> l, r;
  for (int k = 0; k < NV; ++k) {
    l[k] = UL[k];
    r[k] = UR[k];
  }
  const auto w = viscous_face_state_t<double, NV>(l, r, g);
  return Eigen::Map<const Vec<NV>>(w.data());
}

/// Corrected face gradient (file comment), templated: avg(2x4) frozen (Gradients) or of the
/// scalar type (DualGradients, for the Jacobian-vector product), qL, qR, d (L -> R).
template <class S, class Avg = Gradients>
inline std::array<std::array<S, 2>, 4> face_gradient_t(const Avg& avg, const std::array<S, 4>& qL,
                                                       const std::array<S, 4>& qR, const Vec2& d) {
  const double len = d.norm();
  const Vec2 e = d / len;
  std::array<std::array<S, 2>, 4> gf;
  for (int j = 0; j < 4; ++j) {
    const auto along = avg(0, j) * e[0] + avg(1, j) * e[1];
    const S jump = (qR[j] - qL[j]) / len - along;
    gf[j][0] = avg(0, j) + jump * e[0];
    gf[j][1] = avg(1, j) + jump * e[1];
  }
  return gf;
}
/// Corrected face gradient grad_f = avg + [(qR - qL)/|d| - avg.e] e for q = (u, v, T, nt).
inline Gradients face_gradient(const Gradients& avg, const Eigen::Vector4d& qL,
                               const Eigen::Vector4d& qR, const Vec2& d) {
  const std::array<double, 4> l{qL[0], qL[1], qL[2], qL[3]}, r{qR[0], qR[1], qR[2], qR[3]};
  const auto gf = face_gradient_t<double>(avg, l, r, d);
  Gradients G;
  for (int j = 0; j < 4; ++j) {
    G(0, j) = gf[j][0];
    G(1, j) = gf[j][1];
  }
  return G;
}

/// The state-dependent coefficients of the viscous flux at face primitive state W: effective
/// viscosity mu + mu_t, heat conductivity cp (mu/Pr + mu_t/Pr_t) and the SA diffusivity
/// (1/sigma) rho (nu + nt fn) (zero when NV = 4). The flux is linear in the gradients with
/// these coefficients.
template <class S>
struct ViscousCoefficients {
  S mu_eff, k, sa_diff;
};
template <class S, int NV>
inline ViscousCoefficients<S> viscous_coefficients_t(const State<S, NV>& W, const Gas& g,
                                                     const ViscosityLaw& visc,
                                                     const SaConstants& sa) {
  const S T = temperature<S>(W[0], W[3], g);
  const S mu = visc.mu<S>(T);
  S mu_t(0.0);
  if constexpr (NV == 5) mu_t = sa_eddy_viscosity<S>(W[0], W[4], mu, sa);
  ViscousCoefficients<S> c{mu + mu_t, g.cp() * (mu / g.prandtl + mu_t / g.prandtl_t), S(0.0)};
  if constexpr (NV == 5) {
    const S nu = mu / W[0];
    const S fn = sa_fn<S>(W[4] / nu, sa);
    c.sa_diff = (1.0 / sa.sigma) * W[0] * (nu + W[4] * fn);
  }
  return c;
}

/// Viscous flux from the coefficients, the face velocity (u, v) = (W[1], W[2]) and gradients
/// gq[j][x|y] of q = (u, v, T, nt), unit normal n. The scalar types of the state (S) and of
/// the gradients (SG) may differ (one of them double), for derivatives in one of the two
/// alone; the result has the dual type of the two.
template <class S, int NV, class SG = S, class R = decltype(S() * SG())>
inline State<R, NV> viscous_flux_from_t(const ViscousCoefficients<S>& c, const State<S, NV>& W,
                                        const std::array<std::array<SG, 2>, 4>& gq, const Vec2& n) {
  const SG& ux = gq[0][0];
  const SG& uy = gq[0][1];
  const SG& vx = gq[1][0];
  const SG& vy = gq[1][1];
  const SG div = ux + vy;
  const R txx = c.mu_eff * (2.0 * ux - (2.0 / 3.0) * div);
  const R tyy = c.mu_eff * (2.0 * vy - (2.0 / 3.0) * div);
  const R txy = c.mu_eff * (uy + vx);
  State<R, NV> F;
  F[0] = R(0.0);
  F[1] = txx * n[0] + txy * n[1];
  F[2] = txy * n[0] + tyy * n[1];
  F[3] = W[1] * F[1] + W[2] * F[2] + c.k * (gq[2][0] * n[0] + gq[2][1] * n[1]);
  if constexpr (NV == 5) F[4] = c.sa_diff * (gq[3][0] * n[0] + gq[3][1] * n[1]);
  return F;
}

/// Viscous flux kernel at face primitive state W (rho, u, v, p[, nt]) with gradients gq[j][x|y]
/// of q = (u, v, T, nt), unit normal n (scalar types as viscous_flux_from_t).
template <class S, int NV, class SG = S, class R = decltype(S() * SG())>
inline State<R, NV> viscous_flux_t(const State<S, NV>& W,
                                   const std::array<std::array<SG, 2>, 4>& gq, const Vec2& n,
                                   const Gas& g, const ViscosityLaw& visc, const SaConstants& sa) {
  return viscous_flux_from_t<S, NV, SG, R>(viscous_coefficients_t<S, NV>(W, g, visc, sa), W, gq, n);
}

/// Viscous flux per unit face length at face primitive state Wf with face gradients G of
/// (u, v, T, nt) (columns), unit normal n. Entry 0 (mass) is zero.
template <int NV>
inline Vec<NV> viscous_flux(const Vec<NV>& Wf, const Gradients& G, const Vec2& n, const Gas& g,
                            const ViscosityLaw& visc, const SaConstants& sa = {}) {
  State<double, NV> w;
  for (int k = 0; k < NV; ++k) w[k] = Wf[k];
  std::array<std::array<double, 2>, 4> gq;
  for (int j = 0; j < 4; ++j) gq[j] = {G(0, j), G(1, j)};
  const auto F = viscous_flux_t<double, NV>(w, gq, n, g, visc, sa);
  return Eigen::Map<const Vec<NV>>(F.data());
}

/// Compact two-point viscous flux and its exact Jacobians for the preconditioner: face state
/// from (U_L + U_R) primitives, face gradient corrected with the two-point difference along
/// d = x_R - x_L and `avg_grad` frozen. Outputs flux, dFv/dU_L, dFv/dU_R. This version runs
/// duals seeded on both conservative states through the whole flux; the reference for
/// viscous_flux_compact_jacobian in the unit tests.
template <int NV>
inline void viscous_flux_compact_jacobian_ad(const Vec<NV>& UL, const Vec<NV>& UR,
                                             const Gradients& avg_grad, const Vec2& d,
                                             const Vec2& n, const Gas& g, const ViscosityLaw& visc,
                                             const SaConstants& sa, Vec<NV>& flux, Mat<NV>& dF_dUL,
                                             Mat<NV>& dF_dUR) {
  using D = Dual<2 * NV>;
  State<D, NV> l, r;
  for (int k = 0; k < NV; ++k) {
    l[k] = D::seed(UL[k], k);
    r[k] = D::seed(UR[k], NV + k);
  }
  const State<D, NV> WL = to_primitive<D, NV>(l, g);
  const State<D, NV> WR = to_primitive<D, NV>(r, g);
  State<D, NV> Wf;
  for (int k = 0; k < NV; ++k) Wf[k] = 0.5 * (WL[k] + WR[k]);
  const auto gq = face_gradient_t<D>(avg_grad, gradient_variables_t<D, NV>(WL, g),
                                     gradient_variables_t<D, NV>(WR, g), d);
  const State<D, NV> F = viscous_flux_t<D, NV>(Wf, gq, n, g, visc, sa);
  for (int i = 0; i < NV; ++i) {
    flux[i] = F[i].v;
    for (int k = 0; k < NV; ++k) {
      dF_dUL(i, k) = F[i].d[k];
      dF_dUR(i, k) = F[i].d[NV + k];
    }
  }
}

/// The compact viscous flux and its exact Jacobians (as viscous_flux_compact_jacobian_ad, to
/// round-off) by the chain rule through the flux's structure: the flux is a function of the
/// face state W_f = (W_L + W_R)/2 and of the face gradient, which depends on the two states
/// only through dq = q_R - q_L, so
///   dF/dW_L = dF/dW_f / 2 - dF/d(dq) dq_L/dW_L,   dF/dW_R = dF/dW_f / 2 + dF/d(dq) dq_R/dW_R,
/// with q = (u, v, T, nt), dT/drho = -T/rho, dT/dp = 1/(rho R), and dF/dU = dF/dW dW/dU. The
/// partial in W_f comes from duals on (rho_f, p_f, nt_f) with the gradient plain (the face
/// velocity enters only u_f F_x + v_f F_y, differentiated by hand); the flux is linear in the
/// gradients, so the partial in dq is written out from the coefficients.
/// viscous_flux_compact_primitive_jacobian gives dF/dW_L, dF/dW_R from the primitive states.
template <int NV>
inline void viscous_flux_compact_primitive_jacobian(const Vec<NV>& WL, const Vec<NV>& WR,
                                                    const Gradients& avg_grad, const Vec2& d,
                                                    const Vec2& n, const Gas& g,
                                                    const ViscosityLaw& visc, const SaConstants& sa,
                                                    Vec<NV>& flux, Mat<NV>& JWL, Mat<NV>& JWR) {
  const State<double, NV> wl = to_state<NV>(WL), wr = to_state<NV>(WR);
  const std::array<double, 4> qL = gradient_variables_t<double, NV>(wl, g);
  const std::array<double, 4> qR = gradient_variables_t<double, NV>(wr, g);

  // dF/dW_f at the frozen face gradient: duals on (rho_f, p_f[, nt_f]); the face velocity
  // enters only the energy flux u_f F_x + v_f F_y, whose derivatives are F_x and F_y.
  using D = Dual<NV - 2>;
  State<D, NV> wf;
  State<double, NV> wf0;
  for (int k = 0; k < NV; ++k) {
    wf0[k] = 0.5 * (WL[k] + WR[k]);
    wf[k] = D(wf0[k]);
  }
  wf[0] = D::seed(wf0[0], 0);
  wf[3] = D::seed(wf0[3], 1);
  if constexpr (NV == 5) wf[4] = D::seed(wf0[4], 2);
  const auto gq = face_gradient_t<double>(avg_grad, qL, qR, d);
  const ViscousCoefficients<D> coef = viscous_coefficients_t<D, NV>(wf, g, visc, sa);
  const State<D, NV> F = viscous_flux_from_t<D, NV, double>(coef, wf, gq, n);

  // dF/d(dq) at the frozen face state, written out: the face gradient of q_j moves by e/|d|
  // per unit of dq_j (face_gradient_t), and the flux is linear in the gradients:
  //   F_x = mu_eff ((4/3 ux - 2/3 vy) nx + (uy + vx) ny),
  //   F_y = mu_eff ((uy + vx) nx + (4/3 vy - 2/3 ux) ny),
  //   F_E = u F_x + v F_y + k dT/dn,   F_nt = sa_diff dnt/dn.
  const double dl = d.norm();
  const double ex = d[0] / dl, ey = d[1] / dl, en = (ex * n[0] + ey * n[1]) / dl;
  const double me = coef.mu_eff.v / dl;
  std::array<std::array<double, 4>, NV> dqm{};  // dqm[i][j] = dF_i/d(dq_j), j: u, v, T, nt
  dqm[1][0] = me * ((4.0 / 3.0) * ex * n[0] + ey * n[1]);
  dqm[1][1] = me * (-(2.0 / 3.0) * ey * n[0] + ex * n[1]);
  dqm[2][0] = me * (ey * n[0] - (2.0 / 3.0) * ex * n[1]);
  dqm[2][1] = me * (ex * n[0] + (4.0 / 3.0) * ey * n[1]);
  dqm[3][0] = wf0[1] * dqm[1][0] + wf0[2] * dqm[2][0];
  dqm[3][1] = wf0[1] * dqm[1][1] + wf0[2] * dqm[2][1];
  dqm[3][2] = coef.k.v * en;
  if constexpr (NV == 5) dqm[4][3] = coef.sa_diff.v * en;

  const double tl_r = -qL[2] / WL[0], tr_r = -qR[2] / WR[0];                    // dT/drho
  const double tl_p = 1.0 / (WL[0] * g.r_gas), tr_p = 1.0 / (WR[0] * g.r_gas);  // dT/dp
  for (int i = 0; i < NV; ++i) {
    flux[i] = F[i].v;
    JWL(i, 0) = JWR(i, 0) = 0.5 * F[i].d[0];
    JWL(i, 1) = JWR(i, 1) = i == 3 ? 0.5 * F[1].v : 0.0;
    JWL(i, 2) = JWR(i, 2) = i == 3 ? 0.5 * F[2].v : 0.0;
    JWL(i, 3) = JWR(i, 3) = 0.5 * F[i].d[1];
    if constexpr (NV == 5) JWL(i, 4) = JWR(i, 4) = 0.5 * F[i].d[2];
    const auto& dq = dqm[i];
    JWL(i, 0) -= dq[2] * tl_r;
    JWR(i, 0) += dq[2] * tr_r;
    JWL(i, 1) -= dq[0];
    JWR(i, 1) += dq[0];
    JWL(i, 2) -= dq[1];
    JWR(i, 2) += dq[1];
    JWL(i, 3) -= dq[2] * tl_p;
    JWR(i, 3) += dq[2] * tr_p;
    if constexpr (NV == 5) {
      JWL(i, 4) -= dq[3];
      JWR(i, 4) += dq[3];
    }
  }
}
template <int NV>
inline void viscous_flux_compact_jacobian(const Vec<NV>& UL, const Vec<NV>& UR,
                                          const Gradients& avg_grad, const Vec2& d, const Vec2& n,
                                          const Gas& g, const ViscosityLaw& visc,
                                          const SaConstants& sa, Vec<NV>& flux, Mat<NV>& dF_dUL,
                                          Mat<NV>& dF_dUR) {
  const Vec<NV> WL = primitive<NV>(UL, g), WR = primitive<NV>(UR, g);
  Mat<NV> JWL, JWR;
  viscous_flux_compact_primitive_jacobian<NV>(WL, WR, avg_grad, d, n, g, visc, sa, flux, JWL, JWR);
  dF_dUL = primitive_to_conservative_chain<NV>(JWL, WL, g);
  dF_dUR = primitive_to_conservative_chain<NV>(JWR, WR, g);
}

}  // namespace flow
