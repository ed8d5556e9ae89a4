#pragma once
/// Spalart-Allmaras model, SA-neg form, as pointwise functions (docs/sa-model.md).
///
/// Reference: NASA Turbulence Modeling Resource (TMR), "The Spalart-Allmaras Turbulence Model",
/// https://tmbwg.github.io/turbmodels/spalart.html (standard SA, SA-noft2, note 1(c) on limiting
/// S_tilde, the compressible form), and Allmaras, Johnson & Spalart, ICCFD7-1902 (2012) (SA-neg).
///
/// Compressible form (TMR), per unit volume, in the rho nu_tilde equation:
///   d(rho nt)/dt + div(rho u nt) = Q + (1/sigma) div(rho (nu + nt fn) grad nt),
///   nu_tilde >= 0:
///     Q = rho cb1 (1 - ft2) S_tilde nt - rho [cw1 fw - (cb1/kappa^2) ft2] (nt/d)^2
///         + (1/sigma) [cb2 rho |grad nt|^2 - (nu + nt) grad rho . grad nt]
///     chi = nt/nu, nu = mu/rho, fv1 = chi^3/(chi^3 + cv1^3), fv2 = 1 - chi/(1 + chi fv1),
///     S_bar = nt fv2/(kappa^2 d^2), S_tilde = Omega + S_bar if S_bar >= -c2 Omega,
///     else Omega + Omega (c2^2 Omega + c3 S_bar)/((c3 - 2 c2) Omega - S_bar)  (TMR note 1(c)),
///     r = min(nt/(S_tilde kappa^2 d^2), 10), r = 10 where S_tilde = 0,
///     g = r + cw2 (r^6 - r), fw = g [(1 + cw3^6)/(g^6 + cw3^6)]^(1/6),
///     ft2 = ct3 exp(-ct4 chi^2) (only with the ft2 policy; SA-noft2 sets ft2 = 0),
///   nu_tilde < 0 (SA-neg, ICCFD7-1902 eq. 20-21; ct3 = 1.2 kept with noft2):
///     Q = rho cb1 (1 - ct3) Omega nt + rho cw1 (nt/d)^2
///         + (1/sigma) [cb2 rho |grad nt|^2 - (nu + nt fn) grad rho . grad nt],
///     fn = (cn1 + chi^3)/(cn1 - chi^3).
/// The compressible correction -(1/sigma) D grad rho . grad nt comes from
/// rho div(D grad nt) = div(rho D grad nt) - D grad rho . grad nt with the same diffusivity D as
/// the conservative diffusion flux (D = nu + nt fn, fn = 1 for nt >= 0), so it is consistent
/// with the viscous flux of viscous.hpp in both branches.
/// Eddy viscosity for the mean flow: mu_t = rho nt fv1 for nt >= 0, 0 otherwise.
/// cw1 = cb1/kappa^2 + (1 + cb2)/sigma = 3.23907 (TMR; the journal value has a typo).
#include <cmath>

#include "solver/physics/dual.hpp"
#include "solver/physics/gas.hpp"

namespace flow {

/// SA model constants (TMR standard values).
struct SaConstants {
  double cb1 = 0.1355;
  double sigma = 2.0 / 3.0;
  double cb2 = 0.622;
  double kappa = 0.41;
  double cw2 = 0.3;
  double cw3 = 2.0;
  double cv1 = 7.1;
  double ct3 = 1.2;
  double ct4 = 0.5;
  double cn1 = 16.0;
  double c2 = 0.7;  ///< S_tilde limiter (TMR note 1(c))
  double c3 = 0.9;  ///< S_tilde limiter (TMR note 1(c))
  double r_max = 10.0;
  double cw1() const { return cb1 / (kappa * kappa) + (1.0 + cb2) / sigma; }
};

/// ft2 policies: SA-noft2 (default) and standard SA with ft2 = ct3 exp(-ct4 chi^2).
struct SaNoFt2 {
  template <class S>
  static S ft2(const S& /*chi*/, const SaConstants& /*c*/) {
    return S(0.0);
  }
};
struct SaWithFt2 {
  template <class S>
  static S ft2(const S& chi, const SaConstants& c) {
    return c.ct3 * exp(-c.ct4 * chi * chi);
  }
};

/// Runtime choice of the SA variant (config value "noft2" or "ft2").
enum class SaVariant { noft2, ft2 };

/// fv1(chi) = chi^3/(chi^3 + cv1^3) (TMR).
template <class S>
inline S sa_fv1(const S& chi, const SaConstants& c) {
  const S chi3 = chi * chi * chi;
  return chi3 / (chi3 + c.cv1 * c.cv1 * c.cv1);
}

/// SA-neg diffusion function fn = (cn1 + chi^3)/(cn1 - chi^3) for chi < 0, 1 otherwise.
template <class S>
inline S sa_fn(const S& chi, const SaConstants& c) {
  if (value(chi) >= 0.0) return S(1.0);
  const S chi3 = chi * chi * chi;
  return (c.cn1 + chi3) / (c.cn1 - chi3);
}

/// Eddy viscosity mu_t = rho nt fv1(nt rho/mu) for nt >= 0, 0 for nt < 0 (SA-neg).
template <class S>
inline S sa_eddy_viscosity(const S& rho, const S& nu_tilde, const S& mu, const SaConstants& c) {
  if (value(nu_tilde) <= 0.0) return S(0.0);
  return rho * nu_tilde * sa_fv1<S>(nu_tilde * rho / mu, c);
}

/// Inputs of the SA source at one cell besides the cell state: frozen numbers (T = double, the
/// residual and the preconditioner's source Jacobian) or duals carrying the direction of the
/// exact Jacobian-vector product (T = Dual<1>; the gradients depend on the neighbours' states).
template <class T>
struct SaSourceInputsT {
  T vorticity = T(0.0);             ///< |omega| = |dv/dx - du/dy|, >= 0
  double wall_distance = 1.0;       ///< d > 0
  T grad_rho_dot_grad_nt = T(0.0);  ///< grad rho . grad nu_tilde
  T grad_nt_sq = T(0.0);            ///< |grad nu_tilde|^2
};
using SaSourceInputs = SaSourceInputsT<double>;

/// SA source Q per unit volume in the rho nu_tilde equation (file comment), for density rho,
/// working variable nt = nu_tilde, laminar viscosity mu. Policy Ft2 is SaNoFt2 or SaWithFt2.
template <class Ft2, class S, class In = SaSourceInputs>
inline S sa_source(const S& rho, const S& nt, const S& mu, const In& in, const SaConstants& c) {
  const S omega(in.vorticity);
  const double d2 = in.wall_distance * in.wall_distance;
  const double k2d2 = c.kappa * c.kappa * d2;
  const S nu = mu / rho;
  const S chi = nt / nu;
  const S inv_d2_nt2 = nt * nt / d2;
  if (value(nt) < 0.0) {
    // SA-neg branch (ICCFD7-1902): restoring production and "+" destruction.
    const S fn = sa_fn<S>(chi, c);
    return rho * (c.cb1 * (1.0 - c.ct3) * omega * nt + c.cw1() * inv_d2_nt2) +
           (1.0 / c.sigma) *
               (c.cb2 * rho * in.grad_nt_sq - (nu + nt * fn) * in.grad_rho_dot_grad_nt);
  }
  const S fv1 = sa_fv1<S>(chi, c);
  const S fv2 = 1.0 - chi / (1.0 + chi * fv1);
  const S s_bar = nt * fv2 / k2d2;
  S s_tilde;
  if (value(s_bar) >= -c.c2 * value(omega)) {
    s_tilde = omega + s_bar;
  } else {
    // TMR note 1(c): keeps S_tilde >= 0.1 Omega > 0 without clipping.
    s_tilde = omega +
              omega * (c.c2 * c.c2 * omega + c.c3 * s_bar) / ((c.c3 - 2.0 * c.c2) * omega - s_bar);
  }
  S r;
  if (value(s_tilde) <= 0.0) {
    r = S(c.r_max);  // TMR: r = 10 where S_tilde = 0
  } else {
    r = min_of<S>(nt / (s_tilde * k2d2), S(c.r_max));
  }
  const S r2 = r * r;
  const S r6 = r2 * r2 * r2;
  const S g = r + c.cw2 * (r6 - r);
  const S g2 = g * g;
  const S g6 = g2 * g2 * g2;
  const double cw3_6 = std::pow(c.cw3, 6);
  const S fw = g * pow((1.0 + cw3_6) / (g6 + cw3_6), 1.0 / 6.0);
  const S ft2 = Ft2::template ft2<S>(chi, c);
  const S production = c.cb1 * (1.0 - ft2) * s_tilde * nt;
  const S destruction = (c.cw1() * fw - c.cb1 / (c.kappa * c.kappa) * ft2) * inv_d2_nt2;
  return rho * (production - destruction) +
         (1.0 / c.sigma) * (c.cb2 * rho * in.grad_nt_sq - (nu + nt) * in.grad_rho_dot_grad_nt);
}

/// Runtime-dispatched SA source for plain numbers (hand checks, post-processing).
inline double sa_source_value(double rho, double nu_tilde, double mu, const SaSourceInputs& in,
                              const SaConstants& c = {}, SaVariant variant = SaVariant::noft2) {
  return variant == SaVariant::ft2 ? sa_source<SaWithFt2, double>(rho, nu_tilde, mu, in, c)
                                   : sa_source<SaNoFt2, double>(rho, nu_tilde, mu, in, c);
}

/// SA source of a cell and its exact derivative with respect to the conservative state
/// U = (rho, rho u, rho v, rho E, rho nu_tilde) of that cell (laminar viscosity mu(T(U)) is
/// differentiated; vorticity, wall distance and gradients are frozen inputs).
/// Outputs: `q` source per unit volume; `dq_du` row dQ/dU.
inline void sa_source_jacobian(const Vec<5>& U, const SaSourceInputs& in, const Gas& gas,
                               const ViscosityLaw& visc, const SaConstants& c, SaVariant variant,
                               double& q, Vec<5>& dq_du) {
  // The source depends on U through rho, nt = U_4/rho and mu(T), T = p/(rho R): duals on
  // (rho, nt, mu), then the chain rule to U (dp/dU = (gamma - 1)(|u|^2/2, -u, -v, 1, 0)).
  const Vec<5> W = primitive<5>(U, gas);
  const double T = temperature<double>(W[0], W[3], gas);
  const Dual<1> mu1 = visc.mu<Dual<1>>(Dual<1>::seed(T, 0));
  using D = Dual<3>;
  const D rho = D::seed(W[0], 0), nt = D::seed(W[4], 1), mu = D::seed(mu1.v, 2);
  const D s = variant == SaVariant::ft2 ? sa_source<SaWithFt2, D>(rho, nt, mu, in, c)
                                        : sa_source<SaNoFt2, D>(rho, nt, mu, in, c);
  q = s.v;
  const double gm1 = gas.gamma - 1.0, inv_rho = 1.0 / W[0];
  const double s_T = s.d[2] * mu1.d[0];  // dq/dT
  const double s_p = s_T * inv_rho / gas.r_gas;
  dq_du[0] = s.d[0] - s.d[1] * W[4] * inv_rho - s_T * T * inv_rho +
             s_p * 0.5 * gm1 * (W[1] * W[1] + W[2] * W[2]);
  dq_du[1] = -s_p * gm1 * W[1];
  dq_du[2] = -s_p * gm1 * W[2];
  dq_du[3] = s_p * gm1;
  dq_du[4] = s.d[1] * inv_rho;
}

}  // namespace flow
