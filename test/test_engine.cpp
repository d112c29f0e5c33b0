// Engine-level tests: energy conservation (undamped), damping to rest, determinism across thread
// counts, neighbour list correctness, numerical blow-up detection, spatial sort invariance.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "helpers.hpp"
#include "pcc_lab/jobs/app.hpp"
#include "pcc_lab/engine/contact_law.hpp"
#include "pcc_lab/lab/genesis.hpp"
#include "small_sample.hpp"
#include "pcc_lab/engine/neighbor.hpp"
#include "pcc_lab/base/rng.hpp"

using namespace pcc;
using namespace pcc_test;

namespace {
/// A bonded hexagonal-ish raft of n x n disks, unbreakable bonds, random initial velocities.
void bonded_raft(Simulation& s, int n, double R, std::uint64_t seed, const MaterialConfig& mat = quiet_config().material) {
  s.particles = Particles{};
  s.bonds = Bonds{};
  Rng rng(seed);
  const double rho = s.params.density, t = s.params.thickness;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const double x = 0.01 + 2 * R * a + (b % 2) * R, y = 0.01 + std::sqrt(3.0) * R * b;
      const double m = rho * kPi * R * R * t;
      s.particles.add(x, y, R, m, 0.5 * m * R * R, a * n + b);
    }
  for (auto& w : s.walls) w.active = false;
  install_bonds(s, mat, 1e-9, 7);
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    s.bonds.sigma_c[k] = 1e30;
    s.bonds.tau_c[k] = 1e30;
  }
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    s.particles.vx[k] = rng.uniform(-0.01, 0.01);
    s.particles.vy[k] = rng.uniform(-0.01, 0.01);
    s.particles.w[k] = rng.uniform(-10, 10);
  }
  s.invalidate();
}
double total_energy(const Simulation& s) {
  return s.kinetic_energy() + s.bond_strain_energy() + s.contact_strain_energy();
}
}  // namespace

TEST(Energy, UndampedBondedSystemConservesEnergy) {
  // leapfrog with incremental bond forces: total energy (kinetic from the half-step velocities, so
  // an O(omega*dt) offset) stays within 1 % over 20 000 steps at 0.05 dt_crit
  // Table 3's stiffness ratios (kn/ks = 1), as the test was designed: with the calibrated limestone's 1.69
  // the same raft's energy range is 1.03 % (the incremental shear force is softer, its rotation error larger)
  for (double ratio : {1.0, 1.6906290201941137}) {
  Config c = quiet_config();
  c.simulation.timestep_safety = 0.05;
  c.material.friction = 0.0;  // Coulomb slip dissipates: keep the contacts elastic
  c.material.stiffness_ratio = c.material.bond_stiffness_ratio = ratio;
  const double bound = ratio == 1.0 ? 0.01 : 0.02;
  Simulation s(engine_params(c));
  bonded_raft(s, 8, 0.3e-3, 3);
  ASSERT_GT(s.bonds.size(), 100u);
  s.update_timestep();
  run_cycles(s, 10);  // bond forces start at zero: let the first increments in
  const double e0 = total_energy(s);
  double emax = e0, emin = e0;
  for (int k = 0; k < 200; ++k) {
    run_cycles(s, 100);
    const double e = total_energy(s);
    emax = std::max(emax, e);
    emin = std::min(emin, e);
  }
  EXPECT_GT(e0, 0);
  EXPECT_LT((emax - emin) / e0, bound) << "kn/ks " << ratio << ": e0 " << e0 << " range " << emin << " .. " << emax;
  EXPECT_EQ(s.count_cracks(CrackMode::tensile) + s.count_cracks(CrackMode::shear), 0u);
  }
}

TEST(Energy, DampedSystemComesToRest) {
  Config c = quiet_config();
  c.simulation.damping = 0.7;
  Simulation s(engine_params(c));
  bonded_raft(s, 8, 0.3e-3, 3);
  s.update_timestep();
  run_cycles(s, 5);
  const double k0 = s.kinetic_energy();
  run_cycles(s, 20000);
  EXPECT_LT(s.kinetic_energy(), 1e-6 * k0);
}

// The engine's force loop (the widest backend this CPU runs; Backends.* hold the others equal to it) against the cited
// kernels of contact_law.hpp: one cycle of a bonded, overlapping, moving and spinning pair; the bond
// forces, the contact forces and the resultants of both particles are the same bits (the laws fix the order
// of every operation and the build contracts no multiply-add, -ffp-contract=off). Guards every copy of the
// laws the engine runs.
TEST(Law, EngineCycleEqualsTheCitedKernels) {
  Config c = quiet_config(1);
  Simulation s(engine_params(c));
  const double t = c.sample.thickness, rho = c.sample.density;
  const double Ri = 1.0e-3, Rj = 0.8e-3, d0 = 1.75e-3;  // overlap 0.05 mm
  const double ang = 0.3;                              // pair axis 17 degrees from +x
  for (int k = 0; k < 2; ++k) {
    const double R = k ? Rj : Ri, m = rho * kPi * R * R * t;
    s.particles.add(0.01 + k * d0 * std::cos(ang), 0.01 + k * d0 * std::sin(ang), R, m, 0.5 * m * R * R, k);
  }
  s.particles.vx = {0.002, -0.011};
  s.particles.vy = {-0.004, 0.007};
  s.particles.w = {3.0, -5.0};
  for (auto& w : s.walls) w.active = false;
  const double lambda = 1.0, rbar = lambda * std::min(Ri, Rj), knb = 2.1e13, ksb = 0.8e13;
  s.bonds.add(0, 1, rbar, knb, ksb, 1e12, 1e12, t);
  s.bonds.update_geometry(0, t);
  s.bonds.fn[0] = 3.0;   // a bond with history
  s.bonds.fs[0] = -1.5;
  s.bonds.mom[0] = 2e-4;
  s.invalidate();
  s.dt = 2e-8;
  // the kernels, from the state before the cycle
  const auto& P = s.particles;
  const double dx = P.x[1] - P.x[0], dy = P.y[1] - P.y[0], d = std::sqrt(dx * dx + dy * dy);
  const PairKinematics kin = pair_kinematics(dx, dy, d, Ri, Rj, P.vx[1] - P.vx[0], P.vy[1] - P.vy[0], P.w[0], P.w[1]);
  const double knc = contact_kn(Ri, Rj, t, c.material.contact_modulus), ksc = knc / c.material.stiffness_ratio;
  double fnc = 0, fsc = 0;
  ASSERT_TRUE(linear_contact(kin.overlap, kin.vs, s.dt, knc, ksc, c.material.friction, fnc, fsc));
  double fnb = 3.0, fsb = -1.5, mb = 2e-4;
  ASSERT_EQ(parallel_bond(kin.vn, kin.vs, kin.dw, s.dt, knb, ksb, s.bonds.area[0], s.bonds.inertia[0], s.bonds.rbar[0],
                          1e12, 1e12, fnb, fsb, mb),
            CrackMode::none);
  const double Fn = fnc + fnb, Fs = fsc + fsb;
  const double fxj = Fn * kin.nx - Fs * kin.ny, fyj = Fn * kin.ny + Fs * kin.nx;
  s.step();
  auto same = [](double a, double b) { return a == b; };  // bitwise
  EXPECT_PRED2(same, s.bonds.fn[0], fnb);
  EXPECT_PRED2(same, s.bonds.fs[0], fsb);
  EXPECT_PRED2(same, s.bonds.mom[0], mb);
  ASSERT_EQ(s.pairs.size(), 1u);
  EXPECT_PRED2(same, s.pairs.fn[0], fnc);
  EXPECT_PRED2(same, s.pairs.fs[0], fsc);
  EXPECT_PRED2(same, s.particles.fx[1], fxj);
  EXPECT_PRED2(same, s.particles.fy[1], fyj);
  EXPECT_PRED2(same, s.particles.fx[0], -fxj);
  EXPECT_PRED2(same, s.particles.fy[0], -fyj);
  EXPECT_PRED2(same, s.particles.mz[1], mb - kin.rj * Fs);
  EXPECT_PRED2(same, s.particles.mz[0], -kin.ri * Fs - mb);
  // and the test sees a wrong law: 1 % on the bond's normal stiffness is far outside the tolerance
  EXPECT_FALSE(same(s.bonds.fn[0], 3.0 - 1.01 * knb * s.bonds.area[0] * kin.vn * s.dt));
}

TEST(Determinism, SameResultForAnyThreadCountAndRun) {
  // the blocks are fixed (4 here); threads only share them out: bit for bit on 1, 2 and 3 threads
  auto run = [](int threads) {
    Config c = quiet_config(threads);
    c.simulation.damping = 0.7;
    c.simulation.blocks = 4;
    Simulation s(engine_params(c));
    bonded_raft(s, 12, 0.3e-3, 11);
    s.update_timestep();
    run_cycles(s, 3000);
    std::vector<double> v = s.particles.x;
    v.insert(v.end(), s.particles.y.begin(), s.particles.y.end());
    v.insert(v.end(), s.particles.w.begin(), s.particles.w.end());
    v.insert(v.end(), s.bonds.fn.begin(), s.bonds.fn.end());
    v.insert(v.end(), s.bonds.mom.begin(), s.bonds.mom.end());
    return v;
  };
  const auto a = run(1);
  EXPECT_EQ(a, run(1));  // bit for bit, same thread count
  EXPECT_EQ(a, run(2));  // and on any other
  EXPECT_EQ(a, run(3));
  // the block count is part of the summation order: another count is equal to rounding only
  auto other = [](int blocks) {
    Config c = quiet_config(2);
    c.simulation.blocks = blocks;
    Simulation s(engine_params(c));
    bonded_raft(s, 12, 0.3e-3, 11);
    s.update_timestep();
    run_cycles(s, 3000);
    return s.particles.x;
  };
  const auto b1 = other(1), b4 = other(4);
  ASSERT_EQ(b1.size(), b4.size());
  for (std::size_t k = 0; k < b1.size(); ++k) EXPECT_NEAR(b1[k], b4[k], 1e-12);
}

TEST(ThreadCount, WholeTestBitIdenticalOnOneAndTwoThreads) {
  // genesis, corrosion (pH3, 40 d) and loading to the residual stop, several blocks: the JSON (minus the
  // wall time and the thread count) and the crack log are identical on 1 and 2 threads
  auto run = [](int threads) {
    Config c = small_config(3);
    c.simulation.threads = threads;
    c.simulation.blocks = 4;
    c.set("corrosion.solution", "pH3");
    c.set("corrosion.days", "40");
    c.test.stop_at_fraction_of_peak = 0.9;  // the post-peak branch adds time, not coverage
    BiaxialJob job;
    job.config = c;
    auto j = run_biaxial_job(job);
    for (const char* k : {"wall_seconds", "threads"}) j.erase(k);
    return j.dump();
  };
  const std::string one = run(1), two = run(2);
  EXPECT_EQ(one, two);
  EXPECT_NE(one.find("peak_axial_stress_mpa"), std::string::npos);
}

// ---------------------------------------------------------------- backends
TEST(Backends, EveryBackendOfThisCpuGivesTheSameBits) {
  // a bonded raft with strengths that some bonds reach: positions, resultants, bond forces and the crack
  // log after 3000 steps are identical, bit for bit, on every backend this CPU runs
  const std::vector<std::string> have = available_backends();
  ASSERT_GE(have.size(), 1u);
  EXPECT_EQ(have.front(), "scalar");
  auto run = [](const std::string& backend) {
    Config c = quiet_config(2);
    c.simulation.damping = 0.3;
    c.simulation.blocks = 4;
    c.simulation.backend = backend;
    Simulation s(engine_params(c));
    EXPECT_EQ(s.backend(), backend);
    bonded_raft(s, 12, 0.3e-3, 5);
    s.update_timestep();
    run_cycles(s, 200);
    double smax = 0, tmax = 0;  // strengths at 80 % of the largest stresses so far: some bonds break
    for (std::size_t k = 0; k < s.bonds.size(); ++k) {
      double sg, ta;
      bond_stresses(s.bonds.fn[k], s.bonds.fs[k], s.bonds.mom[k], s.bonds.area[k], s.bonds.inertia[k],
                    s.bonds.rbar[k], sg, ta);
      smax = std::max(smax, sg);
      tmax = std::max(tmax, ta);
    }
    for (std::size_t k = 0; k < s.bonds.size(); ++k) {
      s.bonds.sigma_c[k] = 0.8 * smax;
      s.bonds.tau_c[k] = 0.8 * tmax;
    }
    s.bonds_changed();
    run_cycles(s, 2800);
    std::vector<double> v;
    for (const auto* a : {&s.particles.x, &s.particles.y, &s.particles.w, &s.particles.fx, &s.particles.fy,
                          &s.particles.mz, &s.bonds.fn, &s.bonds.fs, &s.bonds.mom, &s.pairs.fs, &s.pairs.fn})
      v.insert(v.end(), a->begin(), a->end());
    for (const auto& e : s.cracks) {
      v.push_back(static_cast<double>(e.bond));
      v.push_back(static_cast<double>(e.step));
      v.push_back(static_cast<double>(static_cast<int>(e.mode)));
    }
    v.push_back(static_cast<double>(s.cracks.size()));
    return std::make_pair(v, s.cracks.size());
  };
  const auto ref = run("scalar");
  EXPECT_GT(ref.second, 5u) << "the check needs bonds that break";
  EXPECT_LT(ref.second, 200u);
  for (const auto& b : have) {
    const auto r = run(b);
    ASSERT_EQ(r.first.size(), ref.first.size()) << b;
    std::size_t diff = 0;
    for (std::size_t k = 0; k < r.first.size(); ++k)
      if (std::memcmp(&r.first[k], &ref.first[k], sizeof(double)) != 0) ++diff;
    EXPECT_EQ(diff, 0u) << "backend " << b << " differs from scalar in " << diff << " values";
  }
}

TEST(Backends, WholeTestIdenticalOnEveryBackend) {
  // genesis, corrosion and loading (walls, servo, breakage) of the small sample: the JSON (minus wall
  // time and backend) is the same on every backend
  auto run = [](const std::string& backend) {
    Config c = small_config(2);
    c.simulation.threads = 2;
    c.simulation.backend = backend;
    c.set("corrosion.solution", "pH5");
    c.set("corrosion.days", "30");
    c.test.stop_at_fraction_of_peak = 0.95;
    BiaxialJob job;
    job.config = c;
    auto j = run_biaxial_job(job);
    EXPECT_EQ(j["backend"], backend);
    for (const char* k : {"wall_seconds", "backend"}) j.erase(k);
    return j.dump();
  };
  const std::string ref = run("scalar");
  for (const auto& b : available_backends()) {
    if (b == "scalar") continue;
    EXPECT_EQ(run(b), ref) << "backend " << b;
  }
}

TEST(Backends, UnknownOrMissingBackendIsAnInputError) {
  Config c = quiet_config(1);
  c.simulation.backend = "sse9";
  try {
    Simulation s(engine_params(c));
    FAIL() << "accepted an unknown backend";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("simulation.backend"), std::string::npos);
  }
  const auto have = available_backends();
  for (const char* b : {"avx2", "avx512"})
    if (std::find(have.begin(), have.end(), b) == have.end()) {
      c.simulation.backend = b;
      EXPECT_THROW(Simulation s(engine_params(c)), InputError) << b;
    }
}

TEST(Neighbor, VerletListHoldsEveryCloseAndNoFarPair) {
  Particles p;
  Rng rng(5);
  for (int k = 0; k < 2000; ++k) p.add(rng.uniform(0, 0.05), rng.uniform(0, 0.05), rng.uniform(2e-4, 3.3e-4), 1, 1, k);
  NeighborSearch ns;
  PairList pl;
  const double skin = 1e-4;
  ns.rebuild(p, skin, pl);
  std::size_t brute = 0;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      const double d = std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]);
      if (d < p.r[a] + p.r[b] + skin) ++brute;
    }
  EXPECT_EQ(pl.size(), brute);
  for (std::size_t k = 1; k < pl.size(); ++k)
    EXPECT_TRUE(pl.i[k - 1] < pl.i[k] || (pl.i[k - 1] == pl.i[k] && pl.j[k - 1] < pl.j[k]));
}

TEST(Neighbor, ShearHistorySurvivesRebuild) {
  Particles p;
  p.add(0, 0, 1e-3, 1, 1, 0);
  p.add(1.9e-3, 0, 1e-3, 1, 1, 1);
  NeighborSearch ns;
  PairList pl;
  ns.rebuild(p, 1e-4, pl);
  ASSERT_EQ(pl.size(), 1u);
  pl.fs[0] = 42.0;
  ns.rebuild(p, 1e-4, pl);
  EXPECT_EQ(pl.fs[0], 42.0);
}

TEST(Stability, ForcedTimeStepFarAboveCriticalIsDetected) {
  Config c = quiet_config();
  c.simulation.damping = 0.0;
  Simulation s(engine_params(c));
  bonded_raft(s, 8, 0.3e-3, 3);
  const double dtc = s.critical_timestep() / c.simulation.timestep_safety;
  s.dt = 20 * dtc;
  bool thrown = false;
  std::string msg;
  try {
    run_cycles(s, 5000);
  } catch (const NumericalError& e) {
    thrown = true;
    msg = e.what();
  }
  EXPECT_TRUE(thrown);
  EXPECT_NE(msg.find("blow-up"), std::string::npos) << msg;
}

TEST(Stability, CriticalTimeStepScalesWithSqrtMassOverStiffness) {
  Simulation s(engine_params(quiet_config()));
  two_disks(s, 0.3e-3, 0.3e-3, 0.0);
  bond_them(s, 1e30, 1e30);
  const double dt1 = s.critical_timestep();
  Config c2 = quiet_config();
  c2.material.bond_modulus *= 4;
  c2.material.contact_modulus *= 4;
  Simulation s2(engine_params(c2));
  two_disks(s2, 0.3e-3, 0.3e-3, 0.0);
  bond_them(s2, 1e30, 1e30, c2.material);
  EXPECT_NEAR(s2.critical_timestep() / dt1, 0.5, 1e-9);
}

TEST(Sort, HilbertOrderIsLocalInEveryDirection) {
  // 64 x 64 cells, one particle each, given in row-major order: the Hilbert order visits them so that
  // consecutive particles are always neighbouring cells (unit steps), and reading the positions in any
  // input order gives the same order of ids
  Particles p;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) p.add(x + 0.5, y + 0.5, 0.4, 1, 1, y * 64 + x);
  const std::vector<int> perm = spatial_order(p, 1.0);
  for (std::size_t k = 1; k < perm.size(); ++k) {
    const double d = std::fabs(p.x[perm[k]] - p.x[perm[k - 1]]) + std::fabs(p.y[perm[k]] - p.y[perm[k - 1]]);
    ASSERT_DOUBLE_EQ(d, 1.0) << "step " << k;
  }
  EXPECT_GT(spatial_disorder(p, 1.0), 0.2);  // row-major is far from the curve
  Particles q;
  for (int k = static_cast<int>(perm.size()) - 1; k >= 0; --k) {  // reversed curve order
    const int o = perm[k];
    q.add(p.x[o], p.y[o], p.r[o], 1, 1, p.id[o]);
  }
  const std::vector<int> perm2 = spatial_order(q, 1.0);
  for (std::size_t k = 0; k < perm.size(); ++k) ASSERT_EQ(q.id[perm2[k]], p.id[perm[k]]);
  Particles sorted;
  for (int o : perm) sorted.add(p.x[o], p.y[o], p.r[o], 1, 1, p.id[o]);
  EXPECT_EQ(spatial_disorder(sorted, 1.0), 0.0);
}

TEST(Sort, ResortDuringARunKeepsTheHistoryAndThePhysics) {
  // Two copies of a moving bonded raft (random velocities and spins: bond shear forces and moments, contact
  // history); after 150 cycles copy b re-sorts at a list rebuild, copy a does not. The re-sort carries
  // every force over exactly (by id; a bond's moment changes sign when its ends swap), and the motion
  // afterwards equals a's up to the summation order.
  Config c = quiet_config();
  c.simulation.damping = 0.0;
  c.material.wall_friction = 0.5;
  Simulation a(engine_params(c)), b(engine_params(c));
  bonded_raft(a, 14, 0.3e-3, 5);
  bonded_raft(b, 14, 0.3e-3, 5);
  for (Simulation* s : {&a, &b}) {  // frictional platens pressing the first and last rows: wall candidates with shear history
    double ytop = 0;
    for (double y : s->particles.y) ytop = std::max(ytop, y);
    s->walls[kBottom].active = s->walls[kTop].active = true;
    s->walls[kBottom].pos = 0.01 - 0.25e-3;
    s->walls[kTop].pos = ytop + 0.25e-3;
  }
  a.update_timestep();
  b.dt = a.dt;
  run_cycles(a, 150);
  run_cycles(b, 150);
  ASSERT_GT(spatial_disorder(b.particles, 0.6e-3), Simulation::kSpatialDisorderLimit);
  std::vector<int> seen;
  b.on_reorder = [&](const std::vector<int>& perm) { seen = perm; };
  struct Holder : BondHolder {  // a holder of per-bond data (as the creep test's damage) is told each new order
    std::vector<std::size_t> order, name;  // the last order; name[k]: the first name of the bond now at k
    void bonds_reordered(const std::vector<std::size_t>& o) override {
      order = o;
      std::vector<std::size_t> g(o.size());
      for (std::size_t k = 0; k < o.size(); ++k) g[k] = name[o[k]];
      name.swap(g);
    }
  } holder;
  holder.name.resize(b.bonds.size());
  std::iota(holder.name.begin(), holder.name.end(), std::size_t{0});
  b.bond_holders.push_back(&holder);
  b.keep_spatial_order = true;
  a.update_lists();
  b.update_lists();
  ASSERT_EQ(b.spatial_sorts(), 1);
  ASSERT_EQ(seen.size(), b.particles.size());
  EXPECT_LT(spatial_disorder(b.particles, 0.6e-3), 1e-12);
  // the state moved over bit for bit
  const std::size_t n = a.particles.size();
  std::vector<std::size_t> at(n);  // id -> index in b
  for (std::size_t k = 0; k < n; ++k) at[b.particles.id[k]] = k;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t q = at[a.particles.id[k]];
    ASSERT_EQ(a.particles.x[k], b.particles.x[q]);
    ASSERT_EQ(a.particles.vx[k], b.particles.vx[q]);
    ASSERT_EQ(a.particles.w[k], b.particles.w[q]);
  }
  ASSERT_EQ(a.bonds.size(), b.bonds.size());
  // the bonds were put in (i, j) order again (order_bonds): bond k of a is bond kb[k] of b
  ASSERT_EQ(holder.order.size(), b.bonds.size());
  std::vector<std::size_t> kb(b.bonds.size(), b.bonds.size());
  for (std::size_t k = 0; k < holder.order.size(); ++k) kb[holder.order[k]] = k;
  for (std::size_t k = 0; k < kb.size(); ++k) ASSERT_LT(kb[k], b.bonds.size()) << "not a permutation";
  for (std::size_t k = 1; k < b.bonds.size(); ++k)
    ASSERT_TRUE(b.bonds.i[k - 1] < b.bonds.i[k] || (b.bonds.i[k - 1] == b.bonds.i[k] && b.bonds.j[k - 1] < b.bonds.j[k]));
  std::size_t renamed = 0;
  for (std::size_t k = 0; k < kb.size(); ++k) renamed += kb[k] != k;
  EXPECT_GT(renamed, 10u);
  auto same_bond = [&](std::size_t k, double tol) {
    const std::size_t q = kb[k];
    const auto ai = a.particles.id[a.bonds.i[k]], bi = b.particles.id[b.bonds.i[q]], bj = b.particles.id[b.bonds.j[q]];
    const auto aj = a.particles.id[a.bonds.j[k]];
    ASSERT_TRUE((ai == bi && aj == bj) || (ai == bj && aj == bi)) << "bond " << k;
    ASSERT_LT(b.bonds.i[q], b.bonds.j[q]);
    const double sgn = ai == bi ? 1.0 : -1.0;
    const double scale = std::max({std::fabs(a.bonds.fn[k]), std::fabs(a.bonds.fs[k]), 1e-6});
    EXPECT_NEAR(a.bonds.fn[k], b.bonds.fn[q], tol * scale);
    EXPECT_NEAR(a.bonds.fs[k], b.bonds.fs[q], tol * scale);
    EXPECT_NEAR(a.bonds.mom[k], sgn * b.bonds.mom[q], tol * std::max(std::fabs(a.bonds.mom[k]), 1e-9));
    EXPECT_EQ(a.bonds.intact[k], b.bonds.intact[q]);
  };
  std::size_t swapped = 0, loaded = 0;
  for (std::size_t k = 0; k < a.bonds.size(); ++k) {
    same_bond(k, 0.0);
    swapped += a.particles.id[a.bonds.i[k]] != b.particles.id[b.bonds.i[kb[k]]];
    loaded += a.bonds.intact[k] && std::fabs(a.bonds.mom[k]) > 0 && std::fabs(a.bonds.fs[k]) > 0;
  }
  EXPECT_GT(swapped, 10u);  // the test exercises swapped ends
  EXPECT_GT(loaded, a.bonds.size() / 2);
  // contact history by id pair
  auto pair_fs = [](const Simulation& s) {
    std::map<std::pair<std::int64_t, std::int64_t>, double> m;
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
      auto u = s.particles.id[s.pairs.i[k]], v = s.particles.id[s.pairs.j[k]];
      m[{std::min(u, v), std::max(u, v)}] = s.pairs.fs[k];
    }
    return m;
  };
  const auto fa = pair_fs(a), fb = pair_fs(b);
  ASSERT_EQ(fa.size(), fb.size());
  std::size_t with_history = 0;
  for (const auto& kv : fa) {
    ASSERT_EQ(fb.at(kv.first), kv.second);
    with_history += kv.second != 0;
  }
  EXPECT_GT(with_history, 0u);
  // wall candidates by id, with their shear history
  auto wall_fs = [](const Simulation& s) {
    std::map<std::pair<int, std::int64_t>, double> m;
    for (int wi : {kBottom, kTop}) {
      const Wall& w = s.walls[wi];
      for (std::size_t k = 0; k < w.cand.size(); ++k) m[{wi, s.particles.id[w.cand[k]]}] = w.cand_fs[k];
    }
    return m;
  };
  const auto wa = wall_fs(a), wb = wall_fs(b);
  ASSERT_EQ(wa, wb);
  std::size_t wall_history = 0;
  for (const auto& kv : wa) wall_history += kv.second != 0;
  EXPECT_GT(wall_history, 0u);
  EXPECT_TRUE(std::is_sorted(b.walls[kBottom].cand.begin(), b.walls[kBottom].cand.end()));
  EXPECT_TRUE(std::is_sorted(b.walls[kTop].cand.begin(), b.walls[kTop].cand.end()));
  // then the same motion, and the same cracks (by bond, renamed): weaken some bonds now, so that they
  // break after the re-sort
  double smax = 0;
  for (std::size_t k = 0; k < a.bonds.size(); ++k) smax = std::max(smax, std::fabs(a.bonds.fn[k]) / a.bonds.area[k]);
  for (std::size_t k = 0; k < a.bonds.size(); k += 5) {
    a.bonds.sigma_c[k] = b.bonds.sigma_c[kb[k]] = 0.2 * smax;
    a.bonds.tau_c[k] = b.bonds.tau_c[kb[k]] = 0.2 * smax;
  }
  a.bonds_changed();
  b.bonds_changed();
  run_cycles(a, 300);
  run_cycles(b, 300);
  for (std::size_t k = 0; k < n; ++k) at[b.particles.id[k]] = k;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t q = at[a.particles.id[k]];
    EXPECT_NEAR(a.particles.x[k], b.particles.x[q], 1e-15);
    EXPECT_NEAR(a.particles.y[k], b.particles.y[q], 1e-15);
  }
  for (std::size_t k = 0; k < kb.size(); ++k) kb[holder.name[k]] = k;  // renamed again by later re-sorts
  for (std::size_t k = 0; k < a.bonds.size(); ++k) same_bond(k, 1e-6);  // chaos grows rounding ~1e-8 in 300 cycles
  ASSERT_EQ(a.cracks.size(), b.cracks.size());
  EXPECT_GT(a.cracks.size(), 5u);
  // the same bonds broke in the same cycles (in a cycle the log lists its breaks by bond index)
  std::multiset<std::pair<std::int64_t, std::int64_t>> ca, cb;
  for (std::size_t k = 0; k < a.cracks.size(); ++k) {
    ca.insert({a.cracks[k].step, a.cracks[k].bond});
    cb.insert({b.cracks[k].step, static_cast<std::int64_t>(holder.name.at(b.cracks[k].bond))});
  }
  EXPECT_EQ(ca, cb);
  b.bond_holders.clear();
}

TEST(Sort, BondHoldersStayWithTheirSimulation) {
  // a holder registers with one Simulation (by address): a copy, or the Simulation an assignment overwrites,
  // keeps its own list, so a rollback copy never re-orders the holder's arrays
  struct Holder : BondHolder {
    void bonds_reordered(const std::vector<std::size_t>&) override {}
  } h, g;
  Simulation a(engine_params(quiet_config()));
  a.bond_holders.push_back(&h);
  Simulation b(a);
  EXPECT_TRUE(b.bond_holders.empty());
  b.bond_holders.push_back(&g);
  b = a;
  ASSERT_EQ(b.bond_holders.size(), 1u);
  EXPECT_EQ(b.bond_holders[0], &g);
  ASSERT_EQ(a.bond_holders.size(), 1u);
  EXPECT_EQ(a.bond_holders[0], &h);
}

TEST(Sort, SpatialSortKeepsThePhysics) {
  Config c = quiet_config();
  c.simulation.damping = 0.7;
  Simulation a(engine_params(c));
  bonded_raft(a, 10, 0.3e-3, 9);
  Simulation b(engine_params(c));
  bonded_raft(b, 10, 0.3e-3, 9);
  b.sort_spatially();
  a.update_timestep();
  b.dt = a.dt;
  run_cycles(a, 200);
  run_cycles(b, 200);
  // same particle (by id) at the same place: only the summation order changed
  std::vector<double> xb(b.particles.size());
  for (std::size_t k = 0; k < b.particles.size(); ++k) xb[b.particles.id[k]] = b.particles.x[k];
  for (std::size_t k = 0; k < a.particles.size(); ++k) EXPECT_NEAR(a.particles.x[k], xb[a.particles.id[k]], 1e-13);
}
