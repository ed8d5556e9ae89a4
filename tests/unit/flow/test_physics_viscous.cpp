// Viscous flux: stress, heat flux and SA diffusion against hand-derived values, the
// face-gradient correction, and the compact two-point Jacobian against finite differences.
#include <gtest/gtest.h>

#include <random>

#include "solver/physics/viscous.hpp"
#include "test_physics_util.hpp"

namespace flow {
namespace {

const Freestream kFs = Freestream::make(0.2, 1e5, 0.0, 300.0);

TEST(PhysicsViscous, LaminarStressAndHeatFlux) {
  const Gas& g = kFs.gas;
  const ViscosityLaw visc = kFs.viscosity(ViscosityLaw::Kind::constant);
  Vec<5> W;
  W << 1.0, 0.3, -0.2, kFs.p, -1e-5;  // nt < 0: mu_t = 0
  const double mu = 1e-5;
  Gradients G = Gradients::Zero();
  G(1, 0) = 2.0;   // du/dy
  G(0, 0) = 0.5;   // du/dx
  G(1, 1) = -0.1;  // dv/dy
  G(0, 2) = 3.0;   // dT/dx
  G(1, 3) = 4e-3;  // dnt/dy
  const Vec2 n(0.6, 0.8);
  const Vec<5> F = viscous_flux<5>(W, G, n, g, visc);
  const double div = 0.5 - 0.1;
  const double txx = mu * (2 * 0.5 - 2.0 / 3.0 * div), tyy = mu * (2 * -0.1 - 2.0 / 3.0 * div);
  const double txy = mu * 2.0;
  EXPECT_DOUBLE_EQ(F[0], 0.0);
  EXPECT_NEAR(F[1], txx * 0.6 + txy * 0.8, 1e-18);
  EXPECT_NEAR(F[2], txy * 0.6 + tyy * 0.8, 1e-18);
  const double k = g.cp() * mu / 0.72;
  EXPECT_NEAR(F[3], 0.3 * F[1] - 0.2 * F[2] + k * 3.0 * 0.6, 1e-15);
  const double chi = -1.0;  // nt/nu
  const double fn = (16.0 + chi * chi * chi) / (16.0 - chi * chi * chi);
  EXPECT_NEAR(F[4], 1.5 * 1.0 * (1e-5 + (-1e-5) * fn) * 4e-3 * 0.8, 1e-20);
  // Laminar nvar = 4 gives the same first four entries.
  const Vec<4> W4 = W.head<4>();
  EXPECT_LT((viscous_flux<4>(W4, G, n, g, visc) - F.head<4>()).norm(), 1e-18);
}

TEST(PhysicsViscous, EddyViscosityEntersStressAndHeatFlux) {
  const Gas& g = kFs.gas;
  const ViscosityLaw visc = kFs.viscosity(ViscosityLaw::Kind::sutherland);
  Vec<5> W;
  W << 1.0, 0.0, 0.0, kFs.p, 1e-3;  // T = 1: mu = 1e-5, chi = 100
  Gradients G = Gradients::Zero();
  G(1, 0) = 1.0;
  G(1, 2) = 2.0;
  G(1, 3) = 1.0;
  const Vec<5> F = viscous_flux<5>(W, G, Vec2(0, 1), g, visc);
  const double fv1 = 1e6 / (1e6 + std::pow(7.1, 3));
  const double mut = 1e-3 * fv1;
  EXPECT_NEAR(F[1], 1e-5 + mut, 1e-15);
  EXPECT_NEAR(F[3], g.cp() * (1e-5 / 0.72 + mut / 0.9) * 2.0, 1e-12);
  EXPECT_NEAR(F[4], 1.5 * (1e-5 + 1e-3), 1e-15);
}

TEST(PhysicsViscous, FaceGradientCorrection) {
  std::mt19937 rng(31);
  std::normal_distribution<double> nd;
  for (int t = 0; t < 10; ++t) {
    Gradients avg;
    for (int i = 0; i < 8; ++i) avg.data()[i] = nd(rng);
    const Eigen::Vector4d qL(nd(rng), nd(rng), nd(rng), nd(rng));
    const Eigen::Vector4d qR(nd(rng), nd(rng), nd(rng), nd(rng));
    const Vec2 d(0.3 + std::abs(nd(rng)), nd(rng));
    const Gradients gf = face_gradient(avg, qL, qR, d);
    const Vec2 e = d.normalized(), tang(-e[1], e[0]);
    for (int j = 0; j < 4; ++j) {
      // Along e: exactly the two-point difference; across e: the averaged gradient.
      EXPECT_NEAR(gf.col(j).dot(e), (qR[j] - qL[j]) / d.norm(), 1e-14);
      EXPECT_NEAR(gf.col(j).dot(tang), avg.col(j).dot(tang), 1e-14);
    }
  }
}

TEST(PhysicsViscous, CompactJacobianMatchesFiniteDifferences) {
  const Gas& g = kFs.gas;
  const SaConstants sa;
  std::mt19937 rng(32);
  std::normal_distribution<double> nd;
  for (auto kind : {ViscosityLaw::Kind::sutherland, ViscosityLaw::Kind::constant}) {
    const ViscosityLaw visc = kFs.viscosity(kind);
    for (int t = 0; t < 30; ++t) {
      Vec<5> WL = ptest::random_primitive<5>(rng, g), WR = ptest::random_primitive<5>(rng, g);
      if (std::abs(WL[4] + WR[4]) < 1e-5) continue;  // mu_t switches at nt_face = 0
      const Vec<5> UL = conservative<5>(WL, g), UR = conservative<5>(WR, g);
      Gradients avg;
      for (int i = 0; i < 8; ++i) avg.data()[i] = nd(rng);
      avg.col(3) *= 1e-3;
      const Vec2 d(0.02 + 0.01 * std::abs(nd(rng)), 0.01 * nd(rng));
      const Vec2 n = ptest::random_normal(rng);
      const auto flux = [&](const Vec<5>& ul, const Vec<5>& ur) {
        const Gradients G = face_gradient(avg, gradient_variables<5>(primitive<5>(ul, g), g),
                                          gradient_variables<5>(primitive<5>(ur, g), g), d);
        return viscous_flux<5>(viscous_face_state<5>(ul, ur, g), G, n, g, visc, sa);
      };
      Vec<5> F;
      Mat<5> JL, JR;
      viscous_flux_compact_jacobian<5>(UL, UR, avg, d, n, g, visc, sa, F, JL, JR);
      EXPECT_LT((F - flux(UL, UR)).norm(), 1e-12 * F.norm());
      // Against the all-dual derivative of the same flux: equal to round-off.
      Vec<5> Fad;
      Mat<5> JLad, JRad;
      viscous_flux_compact_jacobian_ad<5>(UL, UR, avg, d, n, g, visc, sa, Fad, JLad, JRad);
      EXPECT_LT((F - Fad).norm(), 1e-13 * Fad.norm());
      EXPECT_LT((JL - JLad).norm(), 1e-12 * JLad.norm());
      EXPECT_LT((JR - JRad).norm(), 1e-12 * JRad.norm());
      const auto fl = [&](const Vec<5>& u) { return flux(u, UR); };
      const auto fr = [&](const Vec<5>& u) { return flux(UL, u); };
      // Mass row is identically zero; rel_error floors the scale at 1e-12.
      EXPECT_LT(ptest::rel_error(JL, ptest::fd_jacobian<5, 5>(fl, UL)), 1e-6);
      EXPECT_LT(ptest::rel_error(JR, ptest::fd_jacobian<5, 5>(fr, UR)), 1e-6);
      Vec<4> F4;
      Mat<4> JL4, JR4;
      viscous_flux_compact_jacobian<4>(UL.head<4>(), UR.head<4>(), avg, d, n, g, visc, sa, F4, JL4,
                                       JR4);
      const auto fl4 = [&](const Vec<4>& u) {
        const Vec<4> ur = UR.head<4>();
        const Gradients G = face_gradient(avg, gradient_variables<4>(primitive<4>(u, g), g),
                                          gradient_variables<4>(primitive<4>(ur, g), g), d);
        return viscous_flux<4>(viscous_face_state<4>(u, ur, g), G, n, g, visc, sa);
      };
      const Vec<4> ul4 = UL.head<4>();
      EXPECT_LT(ptest::rel_error(JL4, ptest::fd_jacobian<4, 4>(fl4, ul4)), 1e-6);
      Vec<4> F4ad;
      Mat<4> JL4ad, JR4ad;
      viscous_flux_compact_jacobian_ad<4>(UL.head<4>(), UR.head<4>(), avg, d, n, g, visc, sa, F4ad,
                                          JL4ad, JR4ad);
      EXPECT_LT((JL4 - JL4ad).norm(), 1e-12 * JL4ad.norm());
      EXPECT_LT((JR4 - JR4ad).norm(), 1e-12 * JR4ad.norm());
    }
  }
}

}  // namespace
}  // namespace flow
