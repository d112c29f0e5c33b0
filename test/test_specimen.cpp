// The rock lab's test types (lab/specimen.hpp, docs/model.md "Test types"): the carved Brazilian disc, the
// rigid grips of direct tension, the measurement-circle stress against the elastic disc solution, and the
// golden strengths of ucs, brazilian and direct_tension on the small samples.
#include <gtest/gtest.h>

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "pcc_lab/engine/fix.hpp"
#include "pcc_lab/jobs/app.hpp"
#include "pcc_lab/lab/biaxial.hpp"
#include "pcc_lab/lab/envelope.hpp"
#include "pcc_lab/lab/genesis.hpp"
#include "pcc_lab/lab/specimen.hpp"
#include "small_sample.hpp"

using namespace pcc;

namespace {
constexpr double kPi = 3.14159265358979323846;

Config disc_config(double diameter = 0.03) {
  Config c = pcc_test::small_config(1);
  c.sample.shape = "disc";
  c.sample.diameter = diameter;
  c.test.type = "brazilian";
  c.test.confining_stress = 0;
  return c;
}

struct Disc {
  Config cfg;
  Simulation sim;
  double cx = 0, cy = 0;  // the circle's centre
  explicit Disc(const Config& c) : cfg(specimen_box(c)), sim(engine_params(cfg)) {
    run_genesis(sim, cfg);
    cx = 0.5 * (sim.walls[kLeft].pos + sim.walls[kRight].pos);
    cy = 0.5 * (sim.walls[kBottom].pos + sim.walls[kTop].pos);
    carve_disc(sim, cfg.sample.diameter, cfg.sample.loading_angle);
  }
};
}  // namespace

TEST(Specimen, CarvedDiscLiesInsideItsCircleBetweenThePlatens) {
  Disc d(disc_config());
  const double D = d.cfg.sample.diameter;
  ASSERT_GT(d.sim.particles.size(), 300u);
  double top = -1, bottom = 1;
  const auto& P = d.sim.particles;
  std::vector<int> nb(P.size(), 0);
  for (std::size_t k = 0; k < d.sim.bonds.size(); ++k) { ++nb[d.sim.bonds.i[k]]; ++nb[d.sim.bonds.j[k]]; }
  for (std::size_t k = 0; k < P.size(); ++k) {
    EXPECT_LE(std::hypot(P.x[k] - d.cx, P.y[k] - d.cy) + P.r[k], 0.5 * D * (1 + 1e-12));
    EXPECT_LE(std::fabs(P.y[k] - d.cy) + P.r[k], 0.5 * D * std::cos(0.5 * d.cfg.sample.loading_angle) * (1 + 1e-12));
    EXPECT_GE(nb[k], 2) << "a loose grain on the rim";
    top = std::max(top, P.y[k] + P.r[k]);
    bottom = std::min(bottom, P.y[k] - P.r[k]);
  }
  EXPECT_FALSE(d.sim.walls[kLeft].active);
  EXPECT_FALSE(d.sim.walls[kRight].active);
  EXPECT_DOUBLE_EQ(d.sim.walls[kTop].pos, top);
  EXPECT_DOUBLE_EQ(d.sim.walls[kBottom].pos, bottom);
  // the disc keeps most of its circle's area: porosity inside the circle near the genesis porosity
  double a = 0;
  for (double r : d.sim.particles.r) a += kPi * r * r;
  EXPECT_GT(a / (kPi * 0.25 * D * D), 0.75);
  // every bond has both ends in the disc
  for (std::size_t k = 0; k < d.sim.bonds.size(); ++k) {
    EXPECT_LT(d.sim.bonds.i[k], static_cast<int>(d.sim.particles.size()));
    EXPECT_LT(d.sim.bonds.j[k], static_cast<int>(d.sim.particles.size()));
  }
}

TEST(Specimen, ElasticDiscCentreStressIsTheBrazilianSolution) {
  // An unbreakable, linear disc under diametral load: at its centre sigma_xx = -2P/(pi D t) (tension) and
  // sigma_yy = 6P/(pi D t) (compression +; the point-load solution of Hertz and Hondros; Timoshenko & Goodier, the circular disc,
  // Theory of Elasticity). Averaged over the central circle of radius D/4 the exact field gives 0.750 and 0.917 of these
  // centre values (integrated numerically, docs/model.md "Test types"); the measurement circle must give
  // them within 10 % (a random packing of ~1 000 disks, 300 in the circle). The contacts are made soft
  // (E* = 2 GPa) so the bonds, equally stiff in tension and compression, carry the load: the calibrated
  // limestone is bimodular (contacts carry no tension) and gives 0.60 for sigma_xx (docs/results.md).
  Config c = disc_config(0.03);
  c.sample.rmin = 0.3e-3;
  c.sample.loading_angle = 0;  // a round disc: the point-load solution
  c.material.bond_normal_strength_mean = c.material.bond_shear_strength_mean = 1e15;
  c.material.bond_normal_strength_std = c.material.bond_shear_strength_std = 0;
  c.material.contact_modulus = 2e9;  // the bonds carry the load: tension and compression alike (no bimodularity)
  Disc d(c);
  BiaxialTest test(d.sim, d.cfg.test);
  AveragedStress s0;  // the disc's own (locked-in) stress before the platens load it
  bool first = true;
  test.on_sample = [&](const StressStrainSample& r) {
    if (first) s0 = average_stress(d.sim, d.cx, 0.5 * (d.sim.walls[kBottom].pos + d.sim.walls[kTop].pos), 0.25 * c.sample.diameter);
    first = false;
    if (r.axial_stress > 10e6) test.request_stop("measured");  // P/(D t) = 10 MPa: well seated, elastic
  };
  test.run();
  ASSERT_EQ(test.phase(), BiaxialTest::Phase::done);
  const double D = c.sample.diameter, t = c.sample.thickness;
  const double P = 0.5 * (d.sim.walls[kBottom].force + d.sim.walls[kTop].force);
  ASSERT_GT(P / (D * t), 9e6) << "the disc carries load";
  const AveragedStress s = average_stress(d.sim, d.cx, 0.5 * (d.sim.walls[kBottom].pos + d.sim.walls[kTop].pos), 0.25 * D);
  const double st = 2 * P / (kPi * D * t);
  std::printf("P/(Dt) %.3f MPa: circle sigma_xx %.3f, sigma_yy %.3f MPa (exact average %.3f, %.3f), %zu disks\n",
              P / (D * t) / 1e6, s.xx / 1e6, s.yy / 1e6, -0.750 * st / 1e6, 0.917 * 3 * st / 1e6, s.particles);
  EXPECT_GT(s.particles, 150u);
  EXPECT_NEAR(-(s.xx - s0.xx) / st, 0.750, 0.10 * 0.750);
  EXPECT_NEAR((s.yy - s0.yy) / (3 * st), 0.917, 0.10 * 0.917);
  EXPECT_LT(std::fabs(s.xy), 0.1 * st);
}

namespace {
Config type_config(const std::string& type) {
  Config c = pcc_test::small_config(1);
  c.test.type = type;
  c.test.confining_stress = 0;
  if (type == "brazilian") {
    c.sample.shape = "disc";
    c.sample.diameter = 0.03;
  }
  return c;
}
nlohmann::ordered_json run_type(const Config& c) { return pcc_test::run_job(c); }
}  // namespace

TEST(Specimen, ArcFactorIsHondros) {
  EXPECT_EQ(brazilian_arc_factor(0), 1.0);
  EXPECT_NEAR(brazilian_arc_factor(20.0 * kPi / 180), 0.9596, 1e-4);  // sin(20 deg)/(10 deg in rad) - 1
  EXPECT_LT(brazilian_arc_factor(0.6), brazilian_arc_factor(0.3));
}

TEST(Specimen, TestTypeGoldens) {
  const YAML::Node g = YAML::LoadFile(std::string(PCC_SOURCE_DIR) + "/test/golden/test_types_small_seed1.yaml");
  for (const auto& [name, type] : std::vector<std::pair<std::string, std::string>>{
           {"ucs", "ucs"}, {"brazilian", "brazilian"}, {"tension", "direct_tension"}}) {
    const auto j = run_type(type_config(type));
    EXPECT_EQ(j["test_type"], type);
    EXPECT_EQ(j["stop_reason"], "post_peak") << name;
    EXPECT_EQ(j["warnings"].size(), 0u) << name;
    for (const auto& kv : g["tests"][name]) {
      const std::string key = kv.first.as<std::string>();
      const double value = kv.second["value"].as<double>(), rel = kv.second["rel_tol"].as<double>();
      ASSERT_TRUE(j.contains(key) && j[key].is_number()) << name << " " << key;
      EXPECT_NEAR(j[key].get<double>(), value, rel * std::fabs(value)) << name << " " << key;
    }
  }
}

TEST(Specimen, UcsIsTheUnconfinedBiaxialTestBitForBit) {
  Config b = pcc_test::small_config(1);
  b.test.confining_stress = 0;
  const auto jb = run_type(b);
  const auto ju = run_type(type_config("ucs"));
  EXPECT_EQ(ju["ucs_mpa"].get<double>(), jb["peak_axial_stress_mpa"].get<double>());
  EXPECT_EQ(ju["youngs_modulus_gpa"].get<double>(), jb["youngs_modulus_gpa"].get<double>());
  EXPECT_FALSE(jb.contains("ucs_mpa"));
}

TEST(Specimen, TensileTestsAreThreadCountIndependent) {
  for (const std::string type : {"brazilian", "direct_tension"}) {
    Config c = type_config(type);
    const auto j1 = run_type(c);
    c.simulation.threads = 2;
    auto j2 = run_type(c);
    j2["threads"] = j1["threads"];
    EXPECT_EQ(j1.dump(), j2.dump()) << type;
  }
}

TEST(Specimen, GripsAreRigidAndCarryTheSampleForce) {
  Config c = pcc_test::small_config(1);
  Simulation sim(engine_params(c));
  run_genesis(sim, c);
  const double v = 0.01;
  const std::size_t n = make_grips(sim, 0.1, v);
  EXPECT_GT(n, 40u);
  for (const auto& w : sim.walls) EXPECT_FALSE(w.active);
  std::vector<double> vy0(sim.particles.vy);
  run_cycles(sim, 2000);
  std::size_t rigid = 0;
  for (std::size_t k = 0; k < sim.particles.size(); ++k) {
    if (!rigid_particle(sim, k)) continue;
    ++rigid;
    EXPECT_EQ(sim.particles.vy[k], vy0[k]);  // prescribed, whatever the forces
    EXPECT_EQ(sim.particles.w[k], 0.0);
    EXPECT_EQ(std::fabs(sim.particles.vy[k]), v);
  }
  EXPECT_EQ(rigid, n);
  // the grips pull the sample: a tensile force, the same on both grips (equilibrium of the slow sample)
  EXPECT_GT(grip_force(sim), 0.0);
  EXPECT_TRUE(std::isfinite(sim.kinetic_energy()));
}

TEST(Specimen, WrongSpecimenOrTypeIsRefusedNamingTheKey) {
  Config c = pcc_test::small_config(1);
  c.test.type = "shear_box";
  try {
    c.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.type"), std::string::npos);
  }
  c = pcc_test::small_config(1);
  c.sample.shape = "ellipse";
  EXPECT_THROW(c.validate(), InputError);
  c = pcc_test::small_config(1);
  c.sample.shape = "disc";
  c.sample.diameter = 0.004;  // under 8 largest radii
  EXPECT_THROW(c.validate(), InputError);
  // a disc is for the Brazilian test; the Brazilian test needs a disc
  Config d = type_config("brazilian");
  d.test.type = "ucs";
  EXPECT_THROW(run_type(d), InputError);
  Config r = type_config("ucs");
  r.test.type = "brazilian";
  EXPECT_THROW(run_type(r), InputError);
}

// ---------------------------------------------------------------- envelopes (lab/envelope.hpp)
TEST(Envelope, MohrCoulombAndHoekBrownRecoverTheirOwnCriteria) {
  const double phi = 35.0 * kPi / 180, c = 30e6;
  const double q = (1 + std::sin(phi)) / (1 - std::sin(phi)), sc = 2 * c * std::cos(phi) / (1 - std::sin(phi));
  std::vector<FailurePoint> mc, hb;
  const double sci = 150e6, mi = 10;
  for (double s3 : {0.0, 5e6, 10e6, 20e6, 30e6}) {
    mc.push_back({s3, sc + q * s3, 1});
    hb.push_back({s3, s3 + sci * std::sqrt(mi * s3 / sci + 1), 1});
  }
  const auto m = fit_mohr_coulomb(mc);
  EXPECT_NEAR(m.cohesion, c, 1e-6 * c);
  EXPECT_NEAR(m.friction_angle, phi, 1e-9);
  EXPECT_NEAR(m.sigma_c, sc, 1e-6 * sc);
  EXPECT_LT(m.rms_residual, 1.0);
  const auto h = fit_hoek_brown(hb);
  EXPECT_NEAR(h.sigma_ci, sci, 1e-6 * sci);
  EXPECT_NEAR(h.m_i, mi, 1e-6 * mi);
  EXPECT_LT(h.rms_residual, 1.0);
  // one confinement only: refused
  EXPECT_THROW(fit_mohr_coulomb({{10e6, 200e6, 1}, {10e6, 210e6, 2}}), InputError);
}

TEST(Envelope, SeedScatterGivesTheStudentInterval) {
  // three seeds, each an exact Mohr-Coulomb line with cohesion 20, 30, 40 MPa and phi 35 deg
  const double phi = 35.0 * kPi / 180, q = (1 + std::sin(phi)) / (1 - std::sin(phi));
  std::vector<FailurePoint> pts;
  for (int s = 1; s <= 3; ++s) {
    const double c = 10e6 * (s + 1), sc = 2 * c * std::cos(phi) / (1 - std::sin(phi));
    for (double s3 : {0.0, 10e6, 30e6}) pts.push_back({s3, sc + q * s3, s});
  }
  const auto e = fit_envelope(pts);
  EXPECT_EQ(e.seeds, 3);
  EXPECT_NEAR(e.mc.cohesion, 30e6, 1e-3);
  EXPECT_NEAR(e.friction_angle_ci95, 0.0, 1e-9);
  // sd of 20, 30, 40 is 10; t(0.975, 2) = 4.303: half-width 4.303 x 10 / sqrt(3)
  EXPECT_NEAR(e.cohesion_ci95, 4.303 * 10e6 / std::sqrt(3.0), 1e3);
  EXPECT_DOUBLE_EQ(student_t95(2), 12.706);
  EXPECT_TRUE(std::isnan(student_t95(1)));
}

TEST(Specimen, ASavedSampleContinuesAsTheFreshOne) {
  // the wall servo's gain uses the walls' contact stiffness of the last cycle: the sample file keeps it, so
  // an unconfined test (its release ramp starts from the genesis stress) from a saved sample is the fresh run
  Config c = type_config("ucs");
  const std::string path = testing::TempDir() + "/saved_for_ucs.h5";
  run_genesis_job(c, path);
  BiaxialJob job;
  job.config = c;
  job.sample_file = path;
  auto from_file = run_biaxial_job(job);
  const auto fresh = run_type(c);
  EXPECT_EQ(from_file["ucs_mpa"].get<double>(), fresh["ucs_mpa"].get<double>());
  EXPECT_EQ(from_file["youngs_modulus_gpa"].get<double>(), fresh["youngs_modulus_gpa"].get<double>());
  EXPECT_EQ(from_file["loading_steps"].get<std::int64_t>(), fresh["loading_steps"].get<std::int64_t>());
}
