// Inviscid fluxes: consistency, upwinding, ALE form, and exact Jacobians against central
// finite differences. Tolerance 1e-6 of the row's largest entry: with relative step h = 1e-5
// the truncation error is O(h^2) = 1e-10 and the cancellation error O(eps |F|/(h |x| |J|)),
// about 1e-8 in the worst rows (energy flux ~ 100 against entries ~ 1e-2 near full upwinding).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "solver/physics/inviscid.hpp"
#include "test_physics_util.hpp"

namespace flow {
namespace {

using ptest::fd_jacobian;
using ptest::headline_gas;
using ptest::random_normal;
using ptest::random_primitive;
using ptest::rel_error;

TEST(PhysicsInviscid, PhysicalFluxMatchesDefinition) {
  const Gas g = headline_gas();
  Vec<5> W;
  W << 1.2, 0.7, -0.3, 15.0, 1e-4;
  const Vec<5> U = conservative<5>(W, g);
  const FaceMotion f{Vec2(0.6, 0.8), 0.1};
  const Vec<5> F = physical_flux<5>(U, f, g);
  const double vn = 0.7 * 0.6 - 0.3 * 0.8, vr = vn - 0.1;
  EXPECT_NEAR(F[0], 1.2 * vr, 1e-14);
  EXPECT_NEAR(F[1], 1.2 * 0.7 * vr + 15.0 * 0.6, 1e-13);
  EXPECT_NEAR(F[2], -1.2 * 0.3 * vr + 15.0 * 0.8, 1e-13);
  EXPECT_NEAR(F[3], U[3] * vr + 15.0 * vn, 1e-12);
  EXPECT_NEAR(F[4], 1.2 * 1e-4 * vr, 1e-17);
}

TEST(PhysicsInviscid, ConsistencyRoeAndHllc) {
  const Gas g = headline_gas();
  std::mt19937 rng(1);
  for (int t = 0; t < 50; ++t) {
    const Vec<5> U = conservative<5>(random_primitive<5>(rng, g), g);
    const FaceMotion f{random_normal(rng), 0.3 * (t % 3 - 1)};
    const Vec<5> F = physical_flux<5>(U, f, g);
    const double scale = F.cwiseAbs().maxCoeff();
    EXPECT_LT((roe_flux<5>(U, U, f, g) - F).cwiseAbs().maxCoeff(), 1e-13 * scale);
    EXPECT_LT((hllc_flux<5>(U, U, f, g) - F).cwiseAbs().maxCoeff(), 1e-13 * scale);
    RoeOptions lm;
    lm.low_mach = RoeOptions::LowMach::rieper;
    EXPECT_LT((roe_flux<5>(U, U, f, g, lm) - F).cwiseAbs().maxCoeff(), 1e-13 * scale);
    // Laminar nvar = 4 agrees with the first four entries of nvar = 5.
    const Vec<4> U4 = U.head<4>();
    const Vec<5> UR = conservative<5>(random_primitive<5>(rng, g), g);
    const Vec<4> UR4 = UR.head<4>();
    EXPECT_LT((roe_flux<4>(U4, UR4, f, g) - roe_flux<5>(U, UR, f, g).head<4>()).norm(),
              1e-13 * scale);
  }
}

TEST(PhysicsInviscid, RoeEqualsEigenDecompositionOfRoeMatrix) {
  // Independent reference: F = (F_L + F_R)/2 - |A~ - vgn I| (U_R - U_L)/2 with A~ the flux
  // Jacobian at the Roe-average state (the Roe matrix of a perfect gas, passive scalar
  // included) and |.| from a numerical eigen-decomposition. No entropy fix.
  const Gas g = ptest::headline_gas();
  std::mt19937 rng(7);
  RoeOptions nofix;
  nofix.entropy_fix = 0.0;
  for (int t = 0; t < 30; ++t) {
    const Vec<5> WL = random_primitive<5>(rng, g), WR = random_primitive<5>(rng, g);
    const Vec<5> UL = conservative<5>(WL, g), UR = conservative<5>(WR, g);
    const FaceMotion f{random_normal(rng), 0.3 * std::cos(t)};
    const double sl = std::sqrt(WL[0]), sr = std::sqrt(WR[0]);
    const auto avg = [&](double a, double b) { return (sl * a + sr * b) / (sl + sr); };
    const double hl = (UL[3] + WL[3]) / WL[0], hr = (UR[3] + WR[3]) / WR[0];
    Vec<5> Wt;
    Wt[0] = sl * sr;
    Wt[1] = avg(WL[1], WR[1]);
    Wt[2] = avg(WL[2], WR[2]);
    const double ht = avg(hl, hr);
    Wt[3] = 0.4 / 1.4 * Wt[0] * (ht - 0.5 * (Wt[1] * Wt[1] + Wt[2] * Wt[2]));
    Wt[4] = avg(WL[4], WR[4]);
    const Mat<5> A = physical_flux_jacobian<5>(conservative<5>(Wt, g), f, g);
    Eigen::EigenSolver<Mat<5>> es(A);
    const Eigen::Matrix<std::complex<double>, 5, 5> R = es.eigenvectors();
    const Eigen::Matrix<std::complex<double>, 5, 1> lam = es.eigenvalues();
    const Eigen::Matrix<std::complex<double>, 5, 5> absA =
        R * lam.cwiseAbs().cast<std::complex<double>>().asDiagonal() * R.inverse();
    const Vec<5> ref = 0.5 * (physical_flux<5>(UL, f, g) + physical_flux<5>(UR, f, g)) -
                       0.5 * absA.real() * (UR - UL);
    const Vec<5> F = roe_flux<5>(UL, UR, f, g, nofix);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(F[i], ref[i], 1e-9 * (1.0 + std::abs(ref[i]))) << "component " << i;
    }
  }
}

TEST(PhysicsInviscid, SupersonicIsFullyUpwind) {
  const Gas g = headline_gas();  // c = sqrt(gamma p/rho) = 5 at p = p_inf, rho = 1
  std::mt19937 rng(2);
  for (int t = 0; t < 20; ++t) {
    Vec<5> WL = random_primitive<5>(rng, g, 0.2);
    Vec<5> WR = random_primitive<5>(rng, g, 0.2);
    const double sign = t % 2 ? 1.0 : -1.0;
    WL[1] += sign * 20.0;  // Mach ~ 3-4 in +x or -x
    WR[1] += sign * 20.0;
    const Vec<5> UL = conservative<5>(WL, g), UR = conservative<5>(WR, g);
    const FaceMotion f{Vec2(1.0, 0.0), 0.0};
    const Vec<5> up = physical_flux<5>(sign > 0 ? UL : UR, f, g);
    const double scale = up.cwiseAbs().maxCoeff();
    EXPECT_LT((roe_flux<5>(UL, UR, f, g) - up).cwiseAbs().maxCoeff(), 1e-12 * scale);
    EXPECT_LT((hllc_flux<5>(UL, UR, f, g) - up).cwiseAbs().maxCoeff(), 1e-12 * scale);
  }
}

TEST(PhysicsInviscid, MovingFaceIsGalileanShift) {
  // A face moving with the flow normal speed sees zero mass flux for a uniform state, and
  // the flux of a uniform state is F.n - vgn U for any grid speed.
  const Gas g = headline_gas();
  Vec<5> W;
  W << 1.0, 0.8, 0.2, 17.857, 3e-5;
  const Vec<5> U = conservative<5>(W, g);
  const Vec2 n(0.0, 1.0);
  const FaceMotion with_flow{n, 0.2};
  EXPECT_NEAR(roe_flux<5>(U, U, with_flow, g)[0], 0.0, 1e-15);
  EXPECT_NEAR(hllc_flux<5>(U, U, with_flow, g)[0], 0.0, 1e-15);
  const FaceMotion moving{n, -0.7}, fixed{n, 0.0};
  const Vec<5> diff = roe_flux<5>(U, U, moving, g) - roe_flux<5>(U, U, fixed, g);
  EXPECT_LT((diff - 0.7 * U).norm(), 1e-12);
}

TEST(PhysicsInviscid, MirrorStateGivesZeroMassFlux) {
  const Gas g = headline_gas();
  std::mt19937 rng(3);
  for (int t = 0; t < 20; ++t) {
    const Vec<5> W = random_primitive<5>(rng, g);
    const Vec2 n = random_normal(rng);
    Vec<5> Wm = W;
    const double vn = W[1] * n[0] + W[2] * n[1];
    Wm[1] -= 2.0 * vn * n[0];
    Wm[2] -= 2.0 * vn * n[1];
    const FaceMotion f{n, 0.0};
    const Vec<5> F = roe_flux<5>(conservative<5>(W, g), conservative<5>(Wm, g), f, g);
    EXPECT_NEAR(F[0], 0.0, 1e-13);
    EXPECT_NEAR(F[4], 0.0, 1e-16);
  }
}

TEST(PhysicsInviscid, PassiveScalarFollowsMassFlux) {
  // Equal nt on both sides: the SA flux is exactly nt times the mass flux.
  const Gas g = headline_gas();
  std::mt19937 rng(4);
  for (int t = 0; t < 20; ++t) {
    Vec<5> WL = random_primitive<5>(rng, g), WR = random_primitive<5>(rng, g);
    WR[4] = WL[4];
    const FaceMotion f{random_normal(rng), 0.1};
    const Vec<5> UL = conservative<5>(WL, g), UR = conservative<5>(WR, g);
    const Vec<5> F = roe_flux<5>(UL, UR, f, g);
    EXPECT_NEAR(F[4], WL[4] * F[0], 1e-15 + 1e-12 * std::abs(WL[4] * F[0]));
    const Vec<5> H = hllc_flux<5>(UL, UR, f, g);
    EXPECT_NEAR(H[4], WL[4] * H[0], 1e-15 + 1e-12 * std::abs(WL[4] * H[0]));
  }
}

template <int NV>
void check_jacobians(const Vec<NV>& UL, const Vec<NV>& UR, const FaceMotion& f, const Gas& g,
                     InviscidScheme scheme, const RoeOptions& opt) {
  Vec<NV> F;
  Mat<NV> JL, JR;
  inviscid_flux_jacobian<NV>(scheme, UL, UR, f, g, opt, F, JL, JR);
  EXPECT_LT((F - inviscid_flux<NV>(scheme, UL, UR, f, g, opt)).norm(), 1e-12 * F.norm());
  const auto fl = [&](const Vec<NV>& u) { return inviscid_flux<NV>(scheme, u, UR, f, g, opt); };
  const auto fr = [&](const Vec<NV>& u) { return inviscid_flux<NV>(scheme, UL, u, f, g, opt); };
  EXPECT_LT(rel_error(JL, fd_jacobian<NV, NV>(fl, UL)), 1e-6);
  EXPECT_LT(rel_error(JR, fd_jacobian<NV, NV>(fr, UR)), 1e-6);
  if (scheme == InviscidScheme::roe) {
    // The chain-rule Jacobian against the all-dual derivative of the same kernel: equal to
    // round-off (a few ulps of the largest entry, amplified by at most the conditioning of the
    // 5x5 products), far tighter than the finite-difference check above.
    Vec<NV> Fad;
    Mat<NV> JLad, JRad;
    roe_flux_jacobian_ad<NV>(UL, UR, f, g, opt, Fad, JLad, JRad);
    EXPECT_LT((F - Fad).norm(), 1e-13 * Fad.norm());
    EXPECT_LT((JL - JLad).norm(), 1e-12 * JLad.norm());
    EXPECT_LT((JR - JRad).norm(), 1e-12 * JRad.norm());
  }
}

TEST(PhysicsInviscid, JacobiansMatchFiniteDifferencesAtRandomStates) {
  const Gas g = headline_gas();
  std::mt19937 rng(5);
  RoeOptions plain, lowmach, nofix;
  lowmach.low_mach = RoeOptions::LowMach::rieper;
  nofix.entropy_fix = 0.0;
  for (int t = 0; t < 40; ++t) {
    const Vec<5> UL = conservative<5>(random_primitive<5>(rng, g), g);  // nt in [-2e-4, 2e-3]
    const Vec<5> UR = conservative<5>(random_primitive<5>(rng, g), g);
    const FaceMotion f{random_normal(rng), 0.2 * std::sin(t)};
    check_jacobians<5>(UL, UR, f, g, InviscidScheme::roe, plain);
    check_jacobians<5>(UL, UR, f, g, InviscidScheme::roe, lowmach);
    check_jacobians<5>(UL, UR, f, g, InviscidScheme::roe, nofix);
    check_jacobians<5>(UL, UR, f, g, InviscidScheme::hllc, plain);
    check_jacobians<4>(UL.head<4>(), UR.head<4>(), f, g, InviscidScheme::roe, plain);
  }
}

TEST(PhysicsInviscid, RoeJacobianInsideEntropyFixRegion) {
  // Near-sonic face: Vn~ - c~ is inside (-delta, delta) so the smoothed |lambda| is active
  // (away from the C1 switch at |lambda| = delta).
  const Gas g = headline_gas();
  RoeOptions opt;
  opt.entropy_fix = 0.1;
  Vec<5> WL, WR;
  WL << 1.0, 5.05, 0.3, 17.857, 1e-4;  // c = 5, Vn ~ 5
  WR << 1.05, 4.95, 0.25, 18.5, -5e-5;
  const Vec<5> UL = conservative<5>(WL, g), UR = conservative<5>(WR, g);
  const FaceMotion f{Vec2(1.0, 0.0), 0.0};
  check_jacobians<5>(UL, UR, f, g, InviscidScheme::roe, opt);
  // The fixed eigenvalue differs from the unfixed one here: the fix is really active.
  RoeOptions none = opt;
  none.entropy_fix = 0.0;
  EXPECT_GT((roe_flux<5>(UL, UR, f, g, opt) - roe_flux<5>(UL, UR, f, g, none)).norm(), 1e-6);
}

TEST(PhysicsInviscid, PhysicalFluxJacobian) {
  const Gas g = headline_gas();
  std::mt19937 rng(6);
  for (int t = 0; t < 10; ++t) {
    const Vec<5> U = conservative<5>(random_primitive<5>(rng, g), g);
    const FaceMotion f{random_normal(rng), 0.15};
    const auto fu = [&](const Vec<5>& u) { return physical_flux<5>(u, f, g); };
    EXPECT_LT(rel_error(physical_flux_jacobian<5>(U, f, g), fd_jacobian<5, 5>(fu, U)), 1e-6);
  }
}

TEST(PhysicsInviscid, LowMachFixReducesAcousticDissipation) {
  // A pure normal-velocity jump at M ~ 0.1: Rieper's fix scales the acoustic dissipation in
  // the momentum equation by z = M~.
  const Gas g = headline_gas();
  Vec<5> WL, WR;
  WL << 1.0, 0.5, 0.0, 17.857, 0.0;
  WR << 1.0, 0.4, 0.0, 17.857, 0.0;
  const FaceMotion f{Vec2(1.0, 0.0), 0.0};
  const Vec<5> UL = conservative<5>(WL, g), UR = conservative<5>(WR, g);
  RoeOptions plain, lm;
  lm.low_mach = RoeOptions::LowMach::rieper;
  const Vec<5> central = 0.5 * (physical_flux<5>(UL, f, g) + physical_flux<5>(UR, f, g));
  const double d_plain = std::abs(roe_flux<5>(UL, UR, f, g, plain)[1] - central[1]);
  const double d_lm = std::abs(roe_flux<5>(UL, UR, f, g, lm)[1] - central[1]);
  EXPECT_LT(d_lm, 0.2 * d_plain);
  EXPECT_GT(d_lm, 0.0);
}

}  // namespace
}  // namespace flow
