// Material genesis: porosity and contacts in range, no floaters, every contact bonded, seeded.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "pcc_lab/genesis.hpp"
#include "small_sample.hpp"

using namespace pcc;

namespace {
struct Built {
  Simulation sim;
  GenesisReport rep;
  explicit Built(const Config& c) : sim(c) { rep = run_genesis(sim); }
};
}  // namespace

TEST(Genesis, PorosityContactsAndBonds) {
  Built b(pcc_test::small_config());
  const auto& c = b.sim.config;
  EXPECT_GT(b.rep.particles, 600u);
  EXPECT_LT(b.rep.particles, 900u);
  EXPECT_GT(b.rep.porosity, 0.10);  // dense 2D polydisperse disks: ~0.15-0.18
  EXPECT_LT(b.rep.porosity, 0.22);
  const double bonds_per_particle = 2.0 * b.rep.bonds / b.rep.particles;
  EXPECT_GT(bonds_per_particle, 3.5);
  EXPECT_LT(bonds_per_particle, 5.5);
  // radii within [Rmin, ratio*Rmin] (up to the isotropic-stress scaling of a few per cent)
  for (double R : b.sim.particles.r) {
    EXPECT_GT(R, 0.9 * c.sample.rmin);
    EXPECT_LT(R, 1.1 * c.sample.rmin * c.sample.radius_ratio);
  }
  // the walls hold the nominal box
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
  // no floaters: every particle has at least min_contacts bonds or wall neighbours
  auto walls = s.contact_counts(true, s.config.genesis.bond_gap * s.config.sample.rmin);
  auto balls = s.contact_counts(false, s.config.genesis.bond_gap * s.config.sample.rmin);
  std::size_t floaters = 0;
  for (std::size_t q = 0; q < nb.size(); ++q)
    if (nb[q] + (walls[q] - balls[q]) < s.config.genesis.min_contacts) ++floaters;
  EXPECT_EQ(floaters, 0u);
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
  EXPECT_NEAR(mean, 185e6, 4 * 45e6 / std::sqrt(n));
  EXPECT_NEAR(sd, 45e6, 0.1 * 45e6);
}
