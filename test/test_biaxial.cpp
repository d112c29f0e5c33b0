// Biaxial test on a small sample: servo accuracy, curve shape, stored regression figures,
// determinism of the JSON result, elastic fit. The quasi-static check is labelled slow in CTest.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "pcc_lab/app.hpp"
#include "small_sample.hpp"

using namespace pcc;

namespace {
nlohmann::ordered_json run_small(const Config& c) {
  BiaxialJob job;
  job.config = c;
  auto j = run_biaxial_job(job);
  j.erase("wall_seconds");
  return j;
}
}  // namespace

TEST(Biaxial, ServoHoldsConfinementWithinOnePercent) {
  Config c = pcc_test::small_config();
  Simulation sim(c);
  run_genesis(sim);
  sim.update_timestep();
  BiaxialTest test(sim, c.test);
  while (test.phase() == BiaxialTest::Phase::confining) test.advance();
  EXPECT_NEAR(sim.axial_stress(), 10e6, 0.01 * 10e6);
  EXPECT_NEAR(sim.lateral_stress(), 10e6, 0.01 * 10e6);
  // during loading, up to the peak, the lateral walls keep 10 MPa within 1 %
  test.run();
  const auto& rec = test.record();
  ASSERT_GT(rec.size(), 20u);
  std::size_t ip = 0;
  for (std::size_t k = 0; k < rec.size(); ++k)
    if (rec[k].deviatoric_stress > rec[ip].deviatoric_stress) ip = k;
  double mean = 0;
  for (std::size_t k = 0; k <= ip; ++k) mean += rec[k].lateral_stress;
  mean /= (ip + 1);
  EXPECT_NEAR(mean, 10e6, 0.01 * 10e6);
}

TEST(Biaxial, CurveHasPeakSofteningAndTensileCracking) {
  Config c = pcc_test::small_config();
  auto j = run_small(c);
  const double peak = j["peak_axial_stress_mpa"], E = j["youngs_modulus_gpa"], nu = j["poisson_ratio"];
  EXPECT_EQ(j["stop_reason"], "post_peak");
  EXPECT_GT(peak, 100);
  EXPECT_LT(peak, 500);
  EXPECT_GT(E, 20);
  EXPECT_LT(E, 120);
  EXPECT_GT(nu, 0.0);
  EXPECT_LT(nu, 0.5);
  EXPECT_GT(j["tensile_cracks"].get<int>(), j["shear_cracks"].get<int>() / 2);
  EXPECT_GT(j["crack_initiation_stress_mpa"].get<double>(), 10.0);
  EXPECT_LT(j["crack_initiation_stress_mpa"].get<double>(), peak);
}

// Stored figures for seed 1 on the small sample (this engine, default config), recorded 2026-12-12 with
// PCC_PRINT_REGRESSION=1 and kept in CMakeLists.txt (REG_*). Tolerances allow for compiler/CPU rounding
// differences; a physics change moves them by more.
TEST(Biaxial, RegressionFiguresSeed1) {
  auto j = run_small(pcc_test::small_config(1));
  const char* update = std::getenv("PCC_PRINT_REGRESSION");
  if (update) std::printf("REGRESSION %s\n", j.dump().c_str());
  EXPECT_NEAR(j["peak_axial_stress_mpa"].get<double>(), REG_PEAK, 0.05 * REG_PEAK);
  EXPECT_NEAR(j["youngs_modulus_gpa"].get<double>(), REG_E, 0.05 * REG_E);
  EXPECT_NEAR(j["poisson_ratio"].get<double>(), REG_NU, 0.03);
  EXPECT_NEAR(j["particles"].get<double>(), REG_N, 0.02 * REG_N);
}

TEST(Biaxial, SameSeedSameJsonDifferentSeedDifferentResult) {
  auto a = run_small(pcc_test::small_config(4));
  auto b = run_small(pcc_test::small_config(4));
  EXPECT_EQ(a.dump(), b.dump());
  auto c = run_small(pcc_test::small_config(9));
  EXPECT_NE(a["peak_axial_stress_mpa"], c["peak_axial_stress_mpa"]);
}

TEST(Biaxial, ElasticFitOnALinearRecord) {
  std::vector<StressStrainSample> rec;
  for (int k = 0; k <= 100; ++k) {
    StressStrainSample s;
    s.axial_strain = 1e-4 * k;
    s.lateral_strain = -0.25 * s.axial_strain;
    s.deviatoric_stress = k <= 80 ? 50e9 * s.axial_strain : 50e9 * 80e-4 - 1e12 * (s.axial_strain - 80e-4);
    rec.push_back(s);
  }
  double E, nu;
  fit_elastic(rec, 0.5, 0.1, E, nu);
  EXPECT_NEAR(E, 50e9, 1e-3 * 50e9);
  EXPECT_NEAR(nu, 0.25, 1e-9);
}

TEST(BiaxialSlow, QuasiStaticHalvingTheRateChangesPeakLessThan3Percent) {
  Config c = pcc_test::small_config(1);
  auto fast = run_small(c);
  c.test.axial_strain_rate *= 0.5;
  auto slow = run_small(c);
  const double pf = fast["peak_axial_stress_mpa"], ps = slow["peak_axial_stress_mpa"];
  std::printf("peak at rate %g: %.2f MPa, at half rate: %.2f MPa (%.2f %%)\n", c.test.axial_strain_rate * 2, pf, ps,
              100 * (pf - ps) / ps);
  EXPECT_LT(std::fabs(pf - ps) / ps, 0.03);
}
