// Unit tests with analytic answers: two-particle parallel bond (stiffness, breakage), linear contact
// (stiffness, slip), the broken-at-first-step equivalence.
#include <gtest/gtest.h>

#include "helpers.hpp"
#include "pcc_lab/engine/contact_law.hpp"

using namespace pcc;
using namespace pcc_test;

namespace {
const double R = 0.3e-3, t = 1.0, E = 35e9;

// analytic parallel-bond stiffnesses (P&C 2004): kbar_n*A, kbar_s*A, kbar_n*I
double knA(double R1, double R2) { return E / (R1 + R2) * 2 * std::fmin(R1, R2) * t; }
double knI(double R1, double R2) {
  const double rb = std::fmin(R1, R2);
  return E / (R1 + R2) * (2.0 / 3.0) * rb * rb * rb * t;
}
}  // namespace

TEST(ParallelBond, GeometryAreaInertia) {
  Bonds b;
  b.add(0, 1, R, 1.0, 1.0, 1.0, 1.0, t);
  EXPECT_DOUBLE_EQ(b.area[0], 2 * R * t);
  EXPECT_DOUBLE_EQ(b.inertia[0], 2.0 / 3.0 * R * R * R * t);
  EXPECT_DOUBLE_EQ(b.rbar[0], R);
}

TEST(ParallelBond, NormalShearBendingStiffnessMatchKAandKI) {
  for (double R2 : {R, 1.5 * R}) {
    // normal: impose a relative normal velocity v for one step -> Fn = -kbar_n*A*v*dt
    for (int mode = 0; mode < 3; ++mode) {
      Simulation s(engine_params(quiet_config()));
      two_disks(s, R, R2, 0.0, 1e12);
      bond_them(s, 1e30, 1e30);
      s.dt = 1e-8;
      const double v = 1e-3, w = 1.0;
      if (mode == 0) s.particles.vx[1] = v;
      if (mode == 1) s.particles.vy[1] = v;
      if (mode == 2) s.particles.w[1] = w;
      s.step();
      if (mode == 0) { EXPECT_NEAR(-s.bonds.fn[0] / (v * s.dt), knA(R, R2), 1e-9 * knA(R, R2)); }
      if (mode == 1) { EXPECT_NEAR(-s.bonds.fs[0] / (v * s.dt), knA(R, R2), 1e-9 * knA(R, R2)); }  // ks = kn
      if (mode == 2) { EXPECT_NEAR(-s.bonds.mom[0] / (w * s.dt), knI(R, R2), 1e-9 * knI(R, R2)); }
    }
  }
}

TEST(ParallelBond, ShearStiffnessFollowsRatio) {
  Config c = quiet_config();
  c.material.bond_stiffness_ratio = 2.5;
  Simulation s(engine_params(c));
  two_disks(s, R, R, 0.0, 1e12);
  bond_them(s, 1e30, 1e30, c.material);
  s.dt = 1e-8;
  s.particles.vy[1] = 1e-3;
  s.step();
  EXPECT_NEAR(-s.bonds.fs[0] / (1e-3 * s.dt), knA(R, R) / 2.5, 1e-9 * knA(R, R));
}

TEST(ParallelBond, ForcesOnParticlesAreEqualAndOpposite) {
  Simulation s(engine_params(quiet_config()));
  two_disks(s, R, 1.3 * R, 0.0, 1e12);
  bond_them(s, 1e30, 1e30);
  s.dt = 1e-8;
  s.particles.vx[1] = 2e-3;
  s.particles.vy[1] = 1e-3;
  s.particles.w[0] = 3.0;
  s.step();
  EXPECT_NEAR(s.particles.fx[0], -s.particles.fx[1], 1e-12);
  EXPECT_NEAR(s.particles.fy[0], -s.particles.fy[1], 1e-12);
  // moments balance about the origin: sum of torques + r x F = 0
  const double m0 = s.particles.mz[0], m1 = s.particles.mz[1];
  // positions before the step moved by v*dt: use the step's start positions
  const double x0 = 0.02 - 0.0, x1 = 0.02 + R + 1.3 * R;
  const double total = m0 + m1 + (x0 * s.particles.fy[0]) + (x1 * s.particles.fy[1]) - 0.05 * (s.particles.fx[0] + s.particles.fx[1]);
  EXPECT_NEAR(total, 0.0, 1e-9 * std::fabs(s.particles.fy[1]) * R + 1e-15);
}

namespace {
// A bonded pair of equal disks (heavy: imposed velocities stay constant), driven to the bond's break.
DriveResult break_pair(bool shear, double sigma_c, double tau_c) {
  Simulation s(engine_params(quiet_config()));
  two_disks(s, R, R, 0.0, 1e15);
  bond_them(s, sigma_c, tau_c);
  return drive_to_break(s, shear);
}
double increment(bool shear, double sigma_c, double tau_c) {  // force added per cycle by drive_to_break [N]
  const double A = 2 * R * t, target = (shear ? tau_c : sigma_c) * A;
  return target / 20000.0;
}
}  // namespace

TEST(ParallelBond, TensileBreakAtSigmaC) {
  const double sc = 185e6, A = 2 * R * t;
  auto r = break_pair(false, sc, 1e30);
  ASSERT_EQ(r.cracks, 1u);
  EXPECT_EQ(r.mode, CrackMode::tensile);
  // the break happens within one load increment above sigma_c*A
  EXPECT_NEAR(r.force_before + increment(false, sc, 1e30), sc * A, 0.005 * sc * A);
  EXPECT_LE(r.force_before, sc * A);
}

TEST(ParallelBond, ShearBreakAtTauC) {
  const double tc = 120e6, A = 2 * R * t;
  auto r = break_pair(true, 1e30, tc);
  ASSERT_EQ(r.cracks, 1u);
  EXPECT_EQ(r.mode, CrackMode::shear);
  EXPECT_NEAR(r.force_before + increment(true, 1e30, tc), tc * A, 0.005 * tc * A);
}

TEST(ParallelBond, BendingMomentCountsInTensileStress) {
  // pure relative rotation: sigma_max = |M|*Rbar/I reaches sigma_c -> tensile crack
  Simulation s(engine_params(quiet_config()));
  two_disks(s, R, R, 0.0, 1e15);
  const double sc = 100e6;
  bond_them(s, sc, 1e30);
  s.dt = 1e-8;
  const double I = 2.0 / 3.0 * R * R * R * t;
  const double Mc = sc * I / R;
  s.particles.w[1] = Mc / knI(R, R) / s.dt / 10000.0;
  double mbefore = 0;
  for (int k = 0; k < 20000 && s.cracks.empty(); ++k) {
    mbefore = std::fabs(s.bonds.mom[0]);
    s.step();
  }
  ASSERT_EQ(s.cracks.size(), 1u);
  EXPECT_EQ(s.cracks[0].mode, CrackMode::tensile);
  EXPECT_NEAR(mbefore, Mc, 0.005 * Mc);
  // crack event geometry: centre at the contact point, size 2*Rbar, crack line normal to the bond
  EXPECT_NEAR(s.cracks[0].x, 0.02 + R, 1e-6);
  EXPECT_NEAR(s.cracks[0].size, 2 * R, 1e-12);
  EXPECT_NEAR(s.cracks[0].orientation, kPi / 2, 1e-3);
}

TEST(ParallelBond, BrokenAtFirstStepIsExactlyAnUnbondedContact) {
  auto run = [](bool bonded) {
    Simulation s(engine_params(quiet_config()));
    two_disks(s, R, 1.2 * R, -0.02 * R);  // slight overlap
    if (bonded) bond_them(s, 1e-3, 1e-3);  // breaks at its first step
    s.particles.vx[0] = 0.3;
    s.particles.vy[1] = -0.2;
    s.particles.w[1] = 50.0;
    s.dt = 2e-9;  // the same step for both (the critical step would count the bond)
    run_cycles(s, 2000);
    return s;
  };
  Simulation a = run(true), b = run(false);
  ASSERT_EQ(a.cracks.size(), 1u);
  EXPECT_EQ(a.cracks[0].step, 0);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(a.particles.x[k], b.particles.x[k]);
    EXPECT_EQ(a.particles.y[k], b.particles.y[k]);
    EXPECT_EQ(a.particles.vx[k], b.particles.vx[k]);
    EXPECT_EQ(a.particles.w[k], b.particles.w[k]);
  }
}

TEST(LinearContact, NormalStiffnessByDeformabilityMethod) {
  // kn = 2*min(R)*t*E*/(R1+R2); overlap d -> Fn = kn*d, no tension when apart
  const double R2 = 1.4 * R;
  Simulation s(engine_params(quiet_config()));
  const double ov = 1e-6;
  two_disks(s, R, R2, -ov, 1e12);
  s.dt = 1e-9;
  s.step();
  const double kn = 2 * R * t * E / (R + R2);
  EXPECT_NEAR(s.pairs.fn[0], kn * ov, 1e-6 * kn * ov);
  EXPECT_NEAR(s.particles.fx[1], kn * ov, 1e-6 * kn * ov);
  Simulation g(engine_params(quiet_config()));
  two_disks(g, R, R2, +1e-7, 1e12);
  g.dt = 1e-9;
  g.step();
  EXPECT_EQ(g.particles.fx[1], 0.0);  // a gap carries nothing: no tension
}

TEST(LinearContact, FrictionalSlipAtMuFn) {
  Simulation s(engine_params(quiet_config()));
  const double ov = 1e-6;
  two_disks(s, R, R, -ov, 1e15);
  s.dt = 1e-8;
  s.particles.vy[1] = 0.05;  // sliding: the elastic shear force would exceed mu*Fn quickly
  const double kn = E * t;  // equal radii
  double worst = 0;  // largest |Fs|/(mu*Fn) seen
  for (int k = 0; k < 2000; ++k) {
    s.step();
    worst = std::max(worst, std::fabs(s.pairs.fs[0]) / (0.5 * s.pairs.fn[0]));
  }
  const double fn = s.pairs.fn[0];
  EXPECT_NEAR(fn, kn * ov, 0.01 * kn * ov);
  EXPECT_NEAR(std::fabs(s.pairs.fs[0]), 0.5 * fn, 1e-9 * fn);  // sliding: |Fs| = mu*Fn
  EXPECT_LE(worst, 1.0 + 1e-12);                             // never above the Coulomb limit
}

TEST(LinearContact, KernelLawsDirectly) {
  double fn = 0, fs = 0;
  EXPECT_FALSE(linear_contact(-1e-6, 0.0, 1e-8, 1e9, 1e9, 0.5, fn, fs));
  EXPECT_EQ(fn, 0.0);
  EXPECT_TRUE(linear_contact(1e-6, 1.0, 1e-6, 1e9, 1e9, 0.5, fn, fs));
  EXPECT_DOUBLE_EQ(fn, 1e3);
  EXPECT_DOUBLE_EQ(fs, -500.0);  // elastic -1e3, capped at mu*Fn
  EXPECT_DOUBLE_EQ(local_damping(10.0, 1.0, 0.7), 3.0);
  EXPECT_DOUBLE_EQ(local_damping(10.0, -1.0, 0.7), 17.0);
  EXPECT_DOUBLE_EQ(local_damping(10.0, 0.0, 0.7), 10.0);
}

// The engine's loop against these kernels: Law.EngineCycleEqualsTheCitedKernels (test_engine.cpp).
TEST(ParallelBond, IncrementAndTensileBreak) {
  double fn = 0, fs = 0, m = 0;
  auto mode = parallel_bond(1.0, 0.0, 0.0, 1e-8, 1e14, 1e14, 1e-4, 1e-12, 1e-4, 1e6, 1e6, fn, fs, m);
  EXPECT_DOUBLE_EQ(fn, -1e14 * 1e-4 * 1e-8);
  EXPECT_EQ(mode, CrackMode::tensile);  // sigma = 1e2/1e-4 = 1e6 >= 1e6
}

TEST(ParallelBond, LoadingAndUnloadingIsLinearAndElastic) {
  // P&C 2004 Eq. 3: dFn = -kbar_n*A*dUn, so a bond pulled for N cycles and pushed back for N cycles
  // follows the same straight line both ways and ends at zero force
  Simulation s(engine_params(quiet_config()));
  two_disks(s, R, R, 0.0, 1e15);
  bond_them(s, 1e30, 1e30);
  s.dt = 1e-8;
  const double v = 1e-3;
  const int n = 500;
  auto up = drive_pair(s, v, 0.0, n, false);
  auto down = drive_pair(s, -v, 0.0, n, false);
  const double k = knA(R, R) * v * s.dt;  // force per cycle
  for (int i = 1; i < n; ++i) {
    EXPECT_NEAR(std::fabs(up.normal_force[i]), k * i, 1e-9 * k * n) << "loading, cycle " << i;
    EXPECT_NEAR(std::fabs(down.normal_force[i]), k * (n - i), 1e-9 * k * n) << "unloading, cycle " << i;
  }
  EXPECT_NEAR(s.bonds.fn[0], 0.0, 1e-9 * k * n);
  EXPECT_NEAR(s.bonds.fs[0], 0.0, 1e-9 * k * n);
}

TEST(ParallelBond, ObjectiveUnderRigidBodyRotation) {
  // the same relative motion seen in a frame turned by 37 deg gives the same bond forces and moment, and
  // the resultant on each disk turns with the frame
  auto run = [](double angle, double& fn, double& fs, double& m, double& fx, double& fy) {
    Simulation s(engine_params(quiet_config()));
    two_disks(s, R, 1.3 * R, 0.0, 1e15);
    bond_them(s, 1e30, 1e30);
    s.dt = 1e-8;
    const double x0 = s.particles.x[0], y0 = s.particles.y[0];
    rotate_rigidly(s, angle, x0, y0);
    const double c = std::cos(angle), sn = std::sin(angle);
    const double vx = 2e-3, vy = 1.5e-3;  // oblique: normal and shear at once
    s.particles.w[1] = 3.0;               // and a relative rotation (bending)
    drive_pair(s, c * vx - sn * vy, sn * vx + c * vy, 300, false);
    fn = s.bonds.fn[0];
    fs = s.bonds.fs[0];
    m = s.bonds.mom[0];
    fx = c * s.particles.fx[1] + sn * s.particles.fy[1];  // back in the unrotated frame
    fy = -sn * s.particles.fx[1] + c * s.particles.fy[1];
  };
  double fn0, fs0, m0, fx0, fy0, fn1, fs1, m1, fx1, fy1;
  run(0.0, fn0, fs0, m0, fx0, fy0);
  run(37.0 * kPi / 180.0, fn1, fs1, m1, fx1, fy1);
  ASSERT_GT(std::fabs(fn0), 0.0);
  ASSERT_GT(std::fabs(fs0), 0.0);
  ASSERT_GT(std::fabs(m0), 0.0);
  const double f = std::hypot(fx0, fy0);
  EXPECT_NEAR(fn1, fn0, 1e-9 * std::fabs(fn0));
  EXPECT_NEAR(fs1, fs0, 1e-9 * std::fabs(fs0) + 1e-12 * f);
  EXPECT_NEAR(m1, m0, 1e-9 * std::fabs(m0));
  EXPECT_NEAR(fx1, fx0, 1e-9 * f);
  EXPECT_NEAR(fy1, fy0, 1e-9 * f);
}
