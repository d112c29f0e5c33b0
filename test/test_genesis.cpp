// Material genesis: porosity and contacts in range, no floaters, every contact bonded, seeded.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <set>
#include <thread>
#include <memory>

#include "pcc_lab/jobs/app.hpp"
#include "pcc_lab/io/hdf5_io.hpp"
#include "pcc_lab/pcc/probe.hpp"

#include "pcc_lab/lab/genesis.hpp"
#include "small_sample.hpp"
#include "helpers.hpp"

using namespace pcc;

namespace {
struct Built {
  Config cfg;
  Simulation sim;
  GenesisReport rep;
  explicit Built(const Config& c) : cfg(c), sim(engine_params(c)) { rep = run_genesis(sim, cfg); }
};
}  // namespace

TEST(Genesis, PorosityContactsAndBonds) {
  Built b(pcc_test::small_config());
  const auto& c = b.cfg;
  // golden values of this sample (seed 1; the same bits on every machine, thread count and backend: the CLI's
  // `pcc_lab genesis --set sample.width=0.02 --set sample.height=0.04 --set sample.rmin=0.4e-3 --seed 1`
  // gives them too); a change of the genesis or a law moves them (regenerate once and say so, as
  // test/golden/biaxial_small_seed1.yaml)
  EXPECT_EQ(b.rep.particles, 749);
  EXPECT_EQ(b.rep.bonds, 1543);
  EXPECT_NEAR(b.rep.porosity, 0.17258394570358715, 1e-12);  // dense 2D polydisperse disks
  EXPECT_NEAR(b.rep.radius_scale, 0.9732021586957502, 1e-12);
  // radii within [Rmin, ratio*Rmin] (up to the isotropic-stress scaling of a few per cent)
  for (double R : b.sim.particles.r) {
    EXPECT_GT(R, 0.9 * c.sample.rmin);
    EXPECT_LT(R, 1.1 * c.sample.rmin * c.sample.radius_ratio);
  }
  // the walls hold the nominal box
  std::printf("box %.5f x %.5f m\n", b.sim.width(), b.sim.height());
  EXPECT_NEAR(b.sim.width(), c.sample.width, 0.02 * c.sample.width);
  EXPECT_NEAR(b.sim.height(), c.sample.height, 0.02 * c.sample.height);
}

TEST(Genesis, NoFloatersAndEveryContactBonded) {
  Built b(pcc_test::small_config(3));
  auto& s = b.sim;
  s.update_lists();
  std::set<std::pair<int, int>> bonded;
  std::vector<int> nb(s.particles.size(), 0);
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    bonded.insert({s.bonds.i[k], s.bonds.j[k]});
    ++nb[s.bonds.i[k]];
    ++nb[s.bonds.j[k]];
  }
  // every overlapping ball-ball pair carries a bond
  std::size_t contacts = 0, unbonded = 0;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const int a = s.pairs.i[k], bb = s.pairs.j[k];
    const double d = std::hypot(s.particles.x[bb] - s.particles.x[a], s.particles.y[bb] - s.particles.y[a]);
    if (d < s.particles.r[a] + s.particles.r[bb]) {
      ++contacts;
      if (!bonded.count({a, bb})) ++unbonded;
    }
  }
  EXPECT_GT(contacts, 0u);
  EXPECT_EQ(unbonded, 0u);
  // no floaters but the rattlers genesis reports (left in place, never removed): every other particle has at
  // least min_contacts bonds or wall neighbours. Bonds are installed on
  // neighbours within the bond gap; the relaxation that follows (genesis step 6, a 10x lower wall stress)
  // lets the walls back off by a fraction of the gap, so a wall neighbour counts within twice the gap.
  const double wgap = 2 * b.cfg.genesis.bond_gap * b.cfg.sample.rmin;
  auto walls = s.contact_counts(true, wgap);
  auto balls = s.contact_counts(false, wgap);
  std::size_t floaters = 0;
  for (std::size_t q = 0; q < nb.size(); ++q)
    if (nb[q] + (walls[q] - balls[q]) < b.cfg.genesis.min_contacts) ++floaters;
  EXPECT_LE(floaters, static_cast<std::size_t>(b.rep.rattlers));
  EXPECT_LT(floaters, 0.01 * nb.size());
  EXPECT_EQ(b.sim.intact_bonds(), b.sim.bonds.size());
}

TEST(Genesis, SeedFixesTheSample) {
  Built a(pcc_test::small_config(5)), b(pcc_test::small_config(5)), c(pcc_test::small_config(6));
  EXPECT_EQ(a.sim.particles.x, b.sim.particles.x);
  EXPECT_EQ(a.sim.bonds.sigma_c, b.sim.bonds.sigma_c);
  EXPECT_NE(a.sim.particles.x, c.sim.particles.x);
}

TEST(Genesis, StrengthsFollowTheTruncatedNormal) {
  Config cfg = pcc_test::small_config(2);
  Built b(cfg);
  double s = 0, s2 = 0;
  const auto& sc = b.sim.bonds.sigma_c;
  for (double v : sc) {
    EXPECT_GT(v, 0);
    s += v;
    s2 += v * v;
  }
  const double n = sc.size(), mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  const double m0 = cfg.material.bond_normal_strength_mean, s0 = cfg.material.bond_normal_strength_std;
  EXPECT_NEAR(mean, m0, 4 * s0 / std::sqrt(n));
  EXPECT_NEAR(sd, s0, 0.1 * s0);
}

// Every radius stays in scale*[Rmin, ratio*Rmin]: the floater growth is capped at the largest drawn radius
// and the isotropic-stress servo scales all radii together. The sample records its quality.
TEST(Genesis, RadiiKeepTheConfiguredRatioAndTheSampleRecordsItsQuality) {
  for (int seed : {1, 2, 3}) {
    Built b(pcc_test::small_config(seed));
    const auto& c = b.cfg;
    const auto& r = b.sim.particles.r;
    const double lo = *std::min_element(r.begin(), r.end()), hi = *std::max_element(r.begin(), r.end());
    EXPECT_LE(hi / lo, c.sample.radius_ratio * (1 + 1e-12)) << "seed " << seed;
    EXPECT_NEAR(lo, b.rep.radius_scale * c.sample.rmin, 0.02 * c.sample.rmin) << "seed " << seed;
    const auto& q = b.sim.genesis;
    EXPECT_TRUE(q.known);
    EXPECT_TRUE(q.converged);
    EXPECT_EQ(q.particles, static_cast<std::int64_t>(r.size()));
    EXPECT_DOUBLE_EQ(q.radius_min, lo);
    EXPECT_DOUBLE_EQ(q.radius_max, hi);
    EXPECT_LT(q.isotropic_stress_error, c.genesis.stress_tolerance);
    EXPECT_GT(q.locked_in_bond_stress_ratio, 0.0);
    EXPECT_LT(q.locked_in_bond_stress_ratio, 1.0);  // no bond is loaded to its strength by genesis
    EXPECT_NO_THROW(check_genesis_quality(b.rep, c));
  }
}

TEST(Genesis, QualityRecordSurvivesSaveAndLoad) {
  Built b(pcc_test::small_config(2));
  const std::string path = ::testing::TempDir() + "genesis_quality.h5";
  save_sample(path, b.sim, b.cfg);
  Simulation s2(engine_params(b.cfg));
  load_sample(path, s2);
  EXPECT_TRUE(s2.genesis.known);
  EXPECT_EQ(s2.genesis.particles, b.sim.genesis.particles);
  EXPECT_DOUBLE_EQ(s2.genesis.porosity, b.sim.genesis.porosity);
  EXPECT_DOUBLE_EQ(s2.genesis.locked_in_bond_stress_ratio, b.sim.genesis.locked_in_bond_stress_ratio);
  EXPECT_EQ(s2.genesis.converged, b.sim.genesis.converged);
  std::remove(path.c_str());
}

TEST(Genesis, IsotropicStressNotReachedIsAnError) {
  Config c = pcc_test::small_config(1);
  c.genesis.max_steps = 20;  // far too few cycles to install the isotropic stress
  Simulation sim(engine_params(c));
  try {
    run_genesis(sim, c);
    FAIL() << "genesis accepted an unconverged isotropic stress";
  } catch (const GenesisError& e) {
    EXPECT_NE(std::string(e.what()).find("genesis.max_steps"), std::string::npos) << e.what();
  }
}

TEST(Genesis, QualityCheckNamesTheMissedTolerance) {
  Built b(pcc_test::small_config(1));
  GenesisReport r = b.rep;
  r.radius_max = r.radius_min * 2.3;  // the old floater growth: ratio 2.3 instead of 1.66
  try {
    check_genesis_quality(r, b.cfg);
    FAIL() << "ratio 2.3 accepted";
  } catch (const GenesisError& e) {
    EXPECT_NE(std::string(e.what()).find("radius ratio"), std::string::npos) << e.what();
  }
}

// The largest empty circle of a square lattice of touching disks (radius R, spacing 2R, filling the box to
// its walls) is the pore, (sqrt 2 - 1) R; with one disk taken out it is R (its place, up to its neighbours).
TEST(GenesisVoid, LargestEmptyCircleOfALatticeWithAndWithoutAHole) {
  const double R = 0.5e-3;
  const int n = 20;
  auto lattice = [&](bool hole) {
    Config c = pcc_test::small_config(1);
    auto sim = std::make_unique<Simulation>(engine_params(c));
    sim->walls[kBottom].pos = 0; sim->walls[kTop].pos = 2 * R * n;
    sim->walls[kLeft].pos = 0; sim->walls[kRight].pos = 2 * R * n;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (!(hole && i == n / 2 && j == n / 2)) sim->particles.add(R + 2 * R * i, R + 2 * R * j, R, 1.0, 1.0, i * n + j);
    return largest_void_radius(*sim);
  };
  const double h = 0.25 * R / std::sqrt(2.0);  // the grid's bound: Rmin/4 spacing
  const double pore = (std::sqrt(2.0) - 1) * R;
  EXPECT_LE(lattice(false), pore + 1e-12);
  EXPECT_GE(lattice(false), pore - h);
  EXPECT_LE(lattice(true), R + 1e-12);
  EXPECT_GE(lattice(true), R - h);
}

// Issue 25, Found 1: floaters are grown and re-seated, never removed (a removal cascade carved holes the size
// of a flaw); the few left are rattlers and no void is larger than a pore.
TEST(Genesis, FloatersAreNeverRemovedAndNoVoidExceedsTwoRmax) {
  for (int seed : {1, 2, 3}) {
    Built b(pcc_test::small_config(seed));
    const auto& q = b.sim.genesis;
    EXPECT_EQ(q.floaters_removed, 0) << seed;
    EXPECT_EQ(q.particles, q.placed) << seed;
    EXPECT_LT(q.rattlers, 0.02 * q.particles) << seed;
    EXPECT_LE(q.largest_void_radius, 2 * b.cfg.sample.rmin * b.cfg.sample.radius_ratio) << seed;
    EXPECT_GE(q.contact_coordination, 3.0) << seed;
    EXPECT_TRUE(q.converged) << seed << ": " << q.failures;
    EXPECT_TRUE(q.failures.empty());
  }
}

// Issue 25, Found 3: a sample that is not what was asked (56 disks, ratio 7 for 10, Rmin 1.07 for 0.8 mm) is
// refused naming the quantities; genesis.keep_failed (--force) keeps it with converged: false.
TEST(Genesis, ASampleThatIsNotWhatWasAskedIsRefused) {
  Config c = pcc::default_config();
  c.sample.rmin = 0.0008;
  c.sample.radius_ratio = 10;
  c.output.progress = false;
  c.simulation.threads = 1;
  {
    Simulation sim(engine_params(c));
    std::string e = "<no GenesisError>";
    try {
      run_genesis(sim, c);
    } catch (const GenesisError& err) {
      e = err.what();
    }
    EXPECT_NE(e.find("largest particles across"), std::string::npos) << e;
    EXPECT_NE(e.find("radius ratio"), std::string::npos) << e;
    EXPECT_NE(e.find("smallest radius"), std::string::npos) << e;
  }
  c.genesis.keep_failed = true;
  Simulation sim(engine_params(c));
  const auto rep = run_genesis(sim, c);
  EXPECT_FALSE(rep.converged);
  EXPECT_FALSE(sim.genesis.converged);
  EXPECT_NE(sim.genesis.failures.find("radius ratio"), std::string::npos);
}

// The recipe is relative (docs/model.md "Genesis recipe"): the limestone of before issue 25 (E* 43.88 GPa) gets
// its former absolute numbers (1 MPa, ~5 m/s, 4000 / 60 000 / 2000 cycles), the recalibrated one (39.73 GPa)
// 0.91 MPa, a 40x softer rock a 40x lower stress, and an explicit key overrides.
TEST(Genesis, RecipeIsRelativeToTheMaterialAndTheParticleSize) {
  Config c = pcc::default_config();
  const double dt = 2.6e-8;
  const auto r = genesis_recipe(c, dt);
  EXPECT_DOUBLE_EQ(r.isotropic_stress, 2.28e-5 * c.material.contact_modulus);
  EXPECT_NEAR(r.isotropic_stress, 0.906e6, 0.001e6);
  EXPECT_DOUBLE_EQ(r.relax_stress, 0.1 * r.isotropic_stress);
  Config before = c;
  before.material.contact_modulus = 43882390816.757805;
  EXPECT_NEAR(genesis_recipe(before, dt).isotropic_stress, 1.0e6, 0.001e6);
  EXPECT_NEAR(r.wall_velocity, 20 * 2.28e-5 * 0.27e-3 / dt, 1e-9);
  EXPECT_NEAR(r.wall_velocity, 4.7, 0.1);
  EXPECT_NEAR(r.diameters, 0.1 / (0.27e-3 * 2.66), 1e-9);
  EXPECT_EQ(r.expansion_steps, std::lround(30 * r.diameters));
  EXPECT_EQ(r.max_steps, std::lround(430 * r.diameters));
  EXPECT_EQ(r.relax_steps, std::lround(15 * r.diameters));
  EXPECT_NEAR(r.expansion_steps, 4000, 200);  // the former absolute numbers
  EXPECT_NEAR(r.max_steps, 60000, 200);
  EXPECT_NEAR(r.relax_steps, 2000, 100);
  Config soft = c;
  soft.merge_file(std::string(PCC_SOURCE_DIR) + "/config/materials/soft_rock.yaml");
  const auto rs = genesis_recipe(soft, dt);
  EXPECT_NEAR(rs.isotropic_stress, 2.28e-5 * 1e9, 1e-6);
  EXPECT_NEAR(rs.diameters, 0.1 / (0.5e-3 * 2.5), 1e-9);
  c.genesis.isotropic_stress = 3e6;
  c.genesis.wall_velocity = 2;
  c.genesis.max_steps = 123;
  const auto ro = genesis_recipe(c, dt);
  EXPECT_EQ(ro.isotropic_stress, 3e6);
  EXPECT_EQ(ro.relax_stress, 3e5);
  EXPECT_EQ(ro.wall_velocity, 2);
  EXPECT_EQ(ro.max_steps, 123);
}

// The material zoo (config/materials): seeds 1-10 of each at about 4 000 disks meet every quality tolerance
// (CTest genesis_zoo): no refusal, contact coordination >= 3, no void above 2 Rmax, porosity in the band.
TEST(GenesisZoo, Seeds1To10OfEveryMaterialMeetTheTolerances) {
  struct M { const char* file; double width, height; };
  const std::vector<M> zoo = {{"limestone", 0.0317, 0.0634}, {"granite_lac_du_bonnet", 0.0317, 0.0634},
                              {"table3_pfc2d", 0.0317, 0.0634}, {"soft_rock", 0.05, 0.1}};
  std::vector<std::string> lines(zoo.size() * 10), errors(zoo.size() * 10);
  auto work = [&](int first) {
    for (std::size_t k = first; k < lines.size(); k += 2) {
      const auto& m = zoo[k / 10];
      Config c = pcc::default_config();
      c.merge_file(std::string(PCC_SOURCE_DIR) + "/config/materials/" + m.file + ".yaml");
      c.sample.width = m.width;
      c.sample.height = m.height;
      c.seed = static_cast<int>(k % 10) + 1;
      c.simulation.threads = 1;
      c.output.progress = false;
      Simulation sim(engine_params(c));
      try {
        const auto r = run_genesis(sim, c);
        const double rmax = c.sample.rmin * c.sample.radius_ratio;
        char buf[256];
        std::snprintf(buf, sizeof buf, "%s seed %2lld: %lld disks, porosity %.4f, contact coordination %.3f, void %.2f Rmax, rattlers %lld",
                      m.file, static_cast<long long>(c.seed), static_cast<long long>(r.particles), r.porosity,
                      r.contact_coordination, r.largest_void_radius / rmax, static_cast<long long>(r.rattlers));
        lines[k] = buf;
        if (r.contact_coordination < 3.0) errors[k] = "contact coordination < 3";
        if (r.largest_void_radius > 2 * rmax) errors[k] = "void > 2 Rmax";
        if (r.particles < 3000 || r.particles > 5000) errors[k] = "not about 4 000 disks";
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
    }
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  for (std::size_t k = 0; k < lines.size(); ++k) {
    std::printf("%s %s\n", lines[k].c_str(), errors[k].c_str());
    EXPECT_TRUE(errors[k].empty()) << zoo[k / 10].file << " seed " << k % 10 + 1 << ": " << errors[k];
  }
}

// Seeds 1-20 at the default resolution (~10 000 disks each; CTest genesis_seeds, about 4 min on 2 cores):
// every sample meets the documented tolerances (docs/model.md, "Genesis quality"), and the seed-to-seed
// spread of porosity and bonds per particle stays small.
TEST(GenesisSeeds, DefaultResolutionSeeds1To20MeetTheTolerances) {
  const int n = 20;
  std::vector<GenesisReport> reps(n);
  std::vector<std::string> errors(n);
  std::vector<double> nmr(n, 0.0);  // the calibrated virtual NMR probe on each virgin sample
  auto work = [&](int first) {
    for (int s = first; s < n; s += 2) {
      Config c = pcc::default_config();
      c.seed = s + 1;
      c.simulation.threads = 1;
      c.output.progress = false;
      Simulation sim(engine_params(c));
      try {
        reps[s] = run_genesis(sim, c);
        check_genesis_quality(reps[s], c);
        nmr[s] = nmr_porosity(measure_porosity(sim).porosity, c.probe.nmr_offset, c.probe.nmr_gain);
      } catch (const std::exception& e) {
        errors[s] = e.what();
      }
    }
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  double pmin = 1, pmax = 0, bmin = 10, bmax = 0;
  for (int s = 0; s < n; ++s) {
    const auto& r = reps[s];
    const double bpp = r.particles ? 2.0 * r.bonds / r.particles : 0;
    std::printf("seed %2d: %lld particles, ratio %.4f, scale %.4f, porosity %.4f, bonds/particle %.3f, floaters %lld, "
                "iso error %.3f, locked-in %.3f, steps %lld, NMR probe %.3f %% %s\n",
                s + 1, static_cast<long long>(r.particles), r.radius_min > 0 ? r.radius_max / r.radius_min : 0,
                r.radius_scale, r.porosity, bpp, static_cast<long long>(r.floaters_removed), r.isotropic_stress_error, r.locked_in_bond_stress_ratio,
                static_cast<long long>(r.steps), 100 * nmr[s], errors[s].c_str());
    EXPECT_TRUE(errors[s].empty()) << "seed " << s + 1 << ": " << errors[s];
    // the probe reads the rock's intact NMR porosity (Table 2: 5.31-5.46 %) on every virgin sample
    EXPECT_NEAR(nmr[s], 0.0537, 0.002) << "seed " << s + 1;
    pmin = std::min(pmin, r.porosity); pmax = std::max(pmax, r.porosity);
    bmin = std::min(bmin, bpp); bmax = std::max(bmax, bpp);
  }
  std::printf("porosity %.4f-%.4f, bonds per particle %.3f-%.3f\n", pmin, pmax, bmin, bmax);
  EXPECT_LT(pmax - pmin, GenesisTolerances{}.porosity_spread);
  EXPECT_LT(bmax - bmin, GenesisTolerances{}.bonds_per_particle_spread);
}

// Seeds 1-5 at 0.15 mm (config/limestone_r015.yaml, about 33 000 disks; CTest genesis_seeds_r015, label heavy):
// every quality tolerance holds (the flawed-sample campaigns at 0.15 mm run on these samples).
TEST(GenesisSeedsR015, Seeds1To5MeetTheTolerances) {
  std::vector<std::string> errors(5);
  auto work = [&](int first) {
    for (int s = first; s < 5; s += 2) {
      Config c = Config::from_file(std::string(PCC_SOURCE_DIR) + "/config/limestone_r015.yaml");
      c.seed = s + 1;
      c.simulation.threads = 1;
      c.output.progress = false;
      Simulation sim(engine_params(c));
      try {
        const auto r = run_genesis(sim, c);
        std::printf("r015 seed %d: %lld disks, porosity %.4f, contact coordination %.3f, void %.3g m, rattlers %lld\n", s + 1,
                    static_cast<long long>(r.particles), r.porosity, r.contact_coordination, r.largest_void_radius,
                    static_cast<long long>(r.rattlers));
      } catch (const std::exception& e) {
        errors[s] = e.what();
      }
    }
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  for (int s = 0; s < 5; ++s) EXPECT_TRUE(errors[s].empty()) << "seed " << s + 1 << ": " << errors[s];
}
