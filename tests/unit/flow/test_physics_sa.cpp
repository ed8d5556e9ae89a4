// SA-neg source: values checked against an independent numpy evaluation of docs/sa-model.md,
// sign behaviour of the negative branch, and the exact state Jacobian against finite
// differences.
//
// Reference values: /usr/bin/python3 with the script below (run once, output pasted):
//   import numpy as np
//   cb1=0.1355; sig=2/3; cb2=0.622; kap=0.41; cw2=0.3; cw3=2.0; cv1=7.1; ct3=1.2; ct4=0.5
//   cn1=16.0; cw1=cb1/kap**2+(1+cb2)/sig
//   def Q(rho,nt,mu,Om,d,grn,gn2,ft2on=False):
//       nu=mu/rho; chi=nt/nu
//       if nt<0:
//           fn=(cn1+chi**3)/(cn1-chi**3)
//           return rho*(cb1*(1-ct3)*Om*nt+cw1*(nt/d)**2)+(cb2*rho*gn2-(nu+nt*fn)*grn)/sig
//       fv1=chi**3/(chi**3+cv1**3); fv2=1-chi/(1+chi*fv1)
//       Sb=nt*fv2/(kap**2*d**2)
//       St=Om+Sb if Sb>=-0.7*Om else Om+Om*(0.49*Om+0.9*Sb)/((0.9-1.4)*Om-Sb)
//       r=10.0 if St==0 else min(nt/(St*kap**2*d**2),10.0)
//       g=r+cw2*(r**6-r); fw=g*((1+cw3**6)/(g**6+cw3**6))**(1/6)
//       ft2=ct3*np.exp(-ct4*chi**2) if ft2on else 0.0
//       return (rho*(cb1*(1-ft2)*St*nt-(cw1*fw-cb1/kap**2*ft2)*(nt/d)**2)
//               +(cb2*rho*gn2-(nu+nt)*grn)/sig)
//   for c in cases: print("%.17g" % Q(*c))
#include <gtest/gtest.h>

#include <random>

#include "solver/physics/sa_model.hpp"
#include "test_physics_util.hpp"

namespace flow {
namespace {

struct SaCase {
  double rho, nt, mu, omega, d, grn, gn2;
  bool ft2;
  double expected;
};

TEST(PhysicsSa, Constants) {
  const SaConstants c;
  EXPECT_NEAR(c.cw1(), 3.23907, 5e-6);  // TMR value
}

TEST(PhysicsSa, HandCheckedValues) {
  const SaCase cases[] = {
      // chi = 100, plain branch with all terms
      {1.0, 1e-3, 1e-5, 50.0, 0.01, 0.02, 0.01, false, -0.034287393724417407},
      // chi = 1.8, fv2 < 0: S_tilde limiter branch (S_bar < -c2 Omega)
      {0.9, 2e-5, 1e-5, 0.3, 0.002, -0.05, 0.3, false, 0.25132786617129255},
      {0.9, 2e-5, 1e-5, 0.3, 0.002, 0.0, 0.0, false, -0.00058446716204081748},
      // SA-neg branch
      {1.1, -5e-5, 1.2e-5, 10.0, 0.05, 0.01, 0.2, false, 0.2052777680860895},
      {1.1, -5e-5, 1.2e-5, 10.0, 0.05, 0.0, 0.0, false, 1.8467974598453303e-05},
      // standard SA with ft2, chi = 2
      {1.0, 2e-5, 1e-5, 20.0, 0.01, 0.0, 0.0, true, 4.2874963387372335e-05},
      // r clipped at 10
      {1.0, 1e-2, 1e-5, 0.01, 0.1, 0.0, 0.0, false, -0.064927370093983874},
      // Omega = 0 and S_bar < 0: S_tilde = 0, r = 10
      {1.0, 2e-5, 1e-5, 0.0, 0.01, 0.0, 0.0, false, -2.5979587936112833e-05},
  };
  for (const SaCase& k : cases) {
    const SaSourceInputs in{k.omega, k.d, k.grn, k.gn2};
    const double q = sa_source_value(k.rho, k.nt, k.mu, in, SaConstants{},
                                     k.ft2 ? SaVariant::ft2 : SaVariant::noft2);
    // Same formulas in double precision, different operation order: agreement to ~1e-14.
    EXPECT_NEAR(q, k.expected, 1e-11 * std::abs(k.expected)) << "nt = " << k.nt;
  }
}

TEST(PhysicsSa, NegativeBranchRestoresTowardZero) {
  const SaConstants c;
  const SaSourceInputs in{25.0, 0.02, 0.0, 0.0};
  for (double nt : {-1e-6, -1e-5, -1e-4, -1e-3}) {
    const double q = sa_source_value(1.0, nt, 1e-5, in);
    EXPECT_GT(q, 0.0) << nt;  // pushes rho nt up, toward 0
    // dQ/dnt < 0: linearly stable (production cb1(1-ct3)Omega < 0 and "+" destruction).
    const double h = 1e-3 * std::abs(nt);
    const double dq =
        (sa_source_value(1.0, nt + h, 1e-5, in) - sa_source_value(1.0, nt - h, 1e-5, in)) / (2 * h);
    EXPECT_LT(dq, 0.0);
    EXPECT_NEAR(dq, c.cb1 * (1 - c.ct3) * 25.0 + 2 * c.cw1() * nt / (0.02 * 0.02),
                1e-6 * std::abs(dq));
  }
  // C0 at nt = 0 (the source vanishes from both sides), slopes cb1 Omega and -0.2 cb1 Omega.
  const SaSourceInputs no_d{25.0, 1e3, 0.0, 0.0};
  const double e = 1e-12;
  EXPECT_NEAR(sa_source_value(1.0, e, 1e-5, no_d) / e, c.cb1 * 25.0, 1e-6);
  EXPECT_NEAR(sa_source_value(1.0, -e, 1e-5, no_d) / -e, -0.2 * c.cb1 * 25.0, 1e-6);
}

TEST(PhysicsSa, Ft2VariantOnlyMattersAtSmallChi) {
  const SaSourceInputs in{20.0, 0.01, 0.0, 0.0};
  const double a = sa_source_value(1.0, 2e-5, 1e-5, in, {}, SaVariant::noft2);
  const double b = sa_source_value(1.0, 2e-5, 1e-5, in, {}, SaVariant::ft2);
  EXPECT_GT(std::abs(a - b), 0.1 * std::abs(a));  // chi = 2: ft2 = 1.2 e^-2 = 0.16
  const double c = sa_source_value(1.0, 1e-3, 1e-5, in, {}, SaVariant::noft2);
  const double d = sa_source_value(1.0, 1e-3, 1e-5, in, {}, SaVariant::ft2);
  EXPECT_NEAR(c, d, 1e-12 * std::abs(c));  // chi = 100: ft2 = 1.2 e^-5000 = 0
}

TEST(PhysicsSa, EddyViscosity) {
  const SaConstants c;
  EXPECT_DOUBLE_EQ(sa_eddy_viscosity(1.0, -1e-4, 1e-5, c), 0.0);
  const double chi = 3.0, fv1 = 27.0 / (27.0 + std::pow(7.1, 3));
  EXPECT_NEAR(sa_eddy_viscosity(1.2, 3e-5 / 1.2, 1e-5, c), 3e-5 * fv1, 1e-18);
  EXPECT_NEAR(sa_fv1(chi, c), fv1, 1e-15);
  // Freestream nu_tilde = 3 nu gives nu_t = 0.210438 nu (docs/sa-model.md).
  EXPECT_NEAR(sa_eddy_viscosity(1.0, 3e-5, 1e-5, c) / 1e-5, 0.210438, 5e-7);
}

TEST(PhysicsSa, JacobianMatchesFiniteDifferences) {
  const Gas g = ptest::headline_gas();
  const Freestream fs = Freestream::make(0.2, 1e5, 0.0, 300.0);
  const ViscosityLaw visc = fs.viscosity(ViscosityLaw::Kind::sutherland);
  const SaConstants c;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> r01(0.0, 1.0);
  int tested = 0;
  for (int t = 0; t < 200 && tested < 60; ++t) {
    Vec<5> W = ptest::random_primitive<5>(rng, g, 1.0, -3e-4, 3e-3);
    if (std::abs(W[4]) < 1e-6) continue;  // C0 kink at nt = 0
    const SaSourceInputs in{100.0 * r01(rng), 1e-3 + 0.1 * r01(rng), 0.1 * (r01(rng) - 0.5),
                            0.05 * r01(rng)};
    const Vec<5> U = conservative<5>(W, g);
    for (SaVariant v : {SaVariant::noft2, SaVariant::ft2}) {
      const auto f = [&](const Vec<5>& u) {
        const Vec<5> w = primitive<5>(u, g);
        Eigen::Matrix<double, 1, 1> q;
        q(0) = sa_source_value(w[0], w[4], visc.mu(temperature(w[0], w[3], g)), in, c, v);
        return q;
      };
      double q;
      Vec<5> dq;
      sa_source_jacobian(U, in, g, visc, c, v, q, dq);
      EXPECT_NEAR(q, f(U)(0), 1e-13 * std::abs(q));
      const Eigen::Matrix<double, 1, 5> fd = ptest::fd_jacobian<1, 5>(f, U, 1e-6);
      const double err = (dq.transpose() - fd).cwiseAbs().maxCoeff();
      // Row-relative 1e-5: Q is a difference of large production/destruction terms, so the
      // cancellation error of the difference quotient is larger than for the fluxes.
      EXPECT_LT(err, 1e-5 * fd.cwiseAbs().maxCoeff() + 1e-12) << "W = " << W.transpose();
      // Against duals seeded on the five conservative variables through the whole source
      // (the chain rule of sa_source_jacobian reproduces them to round-off).
      using D5 = Dual<5>;
      State<D5, 5> u;
      for (int k = 0; k < 5; ++k) u[k] = D5::seed(U[k], k);
      const State<D5, 5> w = to_primitive<D5, 5>(u, g);
      const D5 mu = visc.mu<D5>(temperature<D5>(w[0], w[3], g));
      const D5 ad = v == SaVariant::ft2 ? sa_source<SaWithFt2, D5>(w[0], w[4], mu, in, c)
                                        : sa_source<SaNoFt2, D5>(w[0], w[4], mu, in, c);
      double ad_max = 0.0, ad_err = 0.0;
      for (int k = 0; k < 5; ++k) {
        ad_max = std::max(ad_max, std::abs(ad.d[k]));
        ad_err = std::max(ad_err, std::abs(ad.d[k] - dq[k]));
      }
      EXPECT_LT(ad_err, 1e-12 * ad_max) << "W = " << W.transpose();
    }
    ++tested;
  }
  EXPECT_GE(tested, 60);
}

}  // namespace
}  // namespace flow
