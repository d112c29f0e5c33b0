// Tests of the NMR porosity damage (paper Section 2: Eq. 1, Table 2, Eq. 2).
#include <filesystem>
#include <gtest/gtest.h>

#include "helpers.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "pcc_lab/pcc/nmr.hpp"

using namespace pcc;

namespace {

std::string table2_path() { return std::string(PCC_SOURCE_DIR) + "/data/table2_nmr_porosity.csv"; }

const std::vector<std::string> kSolutions{"pH3", "pH5", "pH7", "distilled_water"};

// Table 2 as printed in the paper: solution, days, n0 %, n %, "Porosity Change/%".
struct PaperRow {
  const char* solution;
  double days, n0_pct, n_pct, change_pct;
};
const PaperRow kTable2[12] = {
    {"pH3", 20, 5.43, 6.68, 23.2}, {"pH3", 40, 5.35, 7.02, 31.2},
    {"pH3", 60, 5.46, 7.62, 39.6}, {"pH5", 20, 5.37, 5.85, 9.2},
    {"pH5", 40, 5.31, 6.03, 13.6}, {"pH5", 60, 5.36, 6.71, 25.2},
    {"pH7", 20, 5.38, 5.62, 4.4},  {"pH7", 40, 5.36, 5.72, 6.8},
    {"pH7", 60, 5.32, 5.85, 9.1},  {"distilled_water", 20, 5.39, 5.44, 1.1},
    {"distilled_water", 40, 5.34, 5.49, 2.8}, {"distilled_water", 60, 5.33, 5.54, 4.1},
};

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

using pcc_test::expect_input_error;

}  // namespace

TEST(NmrDamage, Eq1AnalyticValues) {
  EXPECT_DOUBLE_EQ(porosity_damage(0.0543, 0.0668), (0.0668 - 0.0543) / (1.0 - 0.0543));
  EXPECT_NEAR(porosity_damage(0.0543, 0.0668), 0.0125 / 0.9457, 1e-15);
  EXPECT_DOUBLE_EQ(porosity_damage(0.1, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(porosity_damage(0.0, 0.5), 0.5);    // D = n when n0 = 0
  EXPECT_DOUBLE_EQ(porosity_damage(0.2, 0.6), 0.5);    // 0.4 / 0.8
  EXPECT_LT(porosity_damage(0.06, 0.05), 0.0);          // closing pores: negative, not clamped
}

TEST(NmrDamage, ChangeRateIsTable2LastColumn) {
  EXPECT_NEAR(porosity_change_rate(0.0543, 0.0668), (6.68 - 5.43) / 5.43, 1e-14);
  EXPECT_DOUBLE_EQ(porosity_change_rate(0.05, 0.075), 0.5);
  // The computed column against the printed one, in percentage points. All agree to < 0.3 pp
  // (largest: pH5 20 d, 8.94 computed vs 9.2 printed) except pH7 60 d: (5.85 - 5.32)/5.32 = 9.96 % but 9.1 is printed
  // (documented in docs/nmr.md; the porosities, not the printed column, are the data).
  for (const auto& r : kTable2) {
    const double pct = 100.0 * porosity_change_rate(r.n0_pct / 100.0, r.n_pct / 100.0);
    const bool misprint = std::string(r.solution) == "pH7" && r.days == 60;
    std::printf("  change %-16s %2.0f d: computed %6.2f %%  printed %5.1f %%\n", r.solution, r.days, pct,
                r.change_pct);
    if (misprint)
      EXPECT_NEAR(pct, 9.96, 0.005);
    else
      EXPECT_NEAR(pct, r.change_pct, 0.3) << r.solution << " " << r.days;
  }
}

TEST(NmrDamage, PorosityOutOfRangeThrows) {
  expect_input_error([] { porosity_damage(1.0, 0.05); }, {"n0", "[0, 1)"});
  expect_input_error([] { porosity_damage(0.05, 1.2); }, {"porosity n ", "[0, 1)"});
  expect_input_error([] { porosity_damage(-0.01, 0.05); }, {"n0"});
  expect_input_error([] { porosity_damage(0.05, std::nan("")); }, {"porosity n "});
  expect_input_error([] { porosity_change_rate(0.05, 1.0); }, {"porosity n "});
  expect_input_error([] { porosity_change_rate(0.0, 0.05); }, {"n0", "n0 > 0"});
}

TEST(NmrTable2, ShippedCsvHasTheExactNumbers) {
  const auto rows = load_table2(table2_path());
  ASSERT_EQ(rows.size(), 12u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].solution, kTable2[i].solution);
    EXPECT_EQ(rows[i].days, kTable2[i].days);
    EXPECT_DOUBLE_EQ(rows[i].n0, kTable2[i].n0_pct / 100.0);  // stored as fractions
    EXPECT_DOUBLE_EQ(rows[i].n, kTable2[i].n_pct / 100.0);
  }
  EXPECT_EQ(table2_solutions(rows), kSolutions);
  for (const auto& r : rows) EXPECT_NE(r.days, 0.0);  // the t = 0 state is not a row
}

TEST(NmrTable2, DefaultPath) {
  const std::string p = table2_default_path();
  // found at run time beside libpcc_core.so (pcc::share_dir; the devel space links data/ to the source tree):
  // the shipped file, wherever the test runs
  EXPECT_TRUE(std::filesystem::equivalent(p, std::string(PCC_SOURCE_DIR) + "/data/table2_nmr_porosity.csv")) << p;
  EXPECT_EQ(load_table2(p).size(), 12u);
}

TEST(NmrTable2, MalformedCsvThrowsNamingFileAndLine) {
  const std::string hdr = "# comment\nsolution,days,initial_porosity_pct,corroded_porosity_pct\n";
  std::string p = write_temp("nmr_fields.csv", hdr + "pH3,20,5.43,6.68\npH3,40,5.35\n");
  expect_input_error([&] { load_table2(p); }, {p, "line 4", "4 comma-separated fields"});
  p = write_temp("nmr_number.csv", hdr + "pH3,twenty,5.43,6.68\n");
  expect_input_error([&] { load_table2(p); }, {p, "line 3", "'days'", "twenty"});
  p = write_temp("nmr_trailing.csv", hdr + "pH3,20,5.43x,6.68\n");
  expect_input_error([&] { load_table2(p); }, {"line 3", "initial_porosity_pct", "5.43x"});
  p = write_temp("nmr_range.csv", hdr + "pH3,20,5.43,100\n");
  expect_input_error([&] { load_table2(p); }, {"line 3", "corroded_porosity_pct", "[0, 100)"});
  p = write_temp("nmr_negdays.csv", hdr + "pH3,-20,5.43,6.68\n");
  expect_input_error([&] { load_table2(p); }, {"line 3", "'days'", ">= 0"});
  p = write_temp("nmr_header.csv", "pH3,20,5.43,6.68\n");
  expect_input_error([&] { load_table2(p); }, {"line 1", "expected header"});
  p = write_temp("nmr_empty.csv", hdr);
  expect_input_error([&] { load_table2(p); }, {p, "no data rows"});
  expect_input_error([] { load_table2("/nonexistent/nmr.csv"); }, {"/nonexistent/nmr.csv", "cannot open"});
  // CRLF line endings and spaces around fields are accepted.
  p = write_temp("nmr_crlf.csv", "solution,days,initial_porosity_pct,corroded_porosity_pct\r\n pH3 , 20 ,5.43,6.68\r\n");
  const auto rows = load_table2(p);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].solution, "pH3");
  EXPECT_DOUBLE_EQ(rows[0].n, 0.0668);
}

TEST(NmrFit, QuadraticRecoversExactCoefficients) {
  const double a1 = -3.5e-5, a2 = 2.25e-3, c = 0.0125;
  const std::vector<double> t{0, 15, 30, 45, 60};
  std::vector<double> y;
  for (double ti : t) y.push_back(a1 * ti * ti + a2 * ti + c);
  const QuadFit f = fit_quadratic(t, y);
  EXPECT_NEAR(f.a1, a1, 1e-10);
  EXPECT_NEAR(f.a2, a2, 1e-10);
  EXPECT_NEAR(f.c, c, 1e-10);
  EXPECT_LT(f.rms_residual, 1e-12);
  EXPECT_EQ(f.n, 5);
  ASSERT_EQ(f.fitted.size(), 5u);
  ASSERT_EQ(f.residuals.size(), 5u);
  EXPECT_NEAR(eval(f, 100.0), a1 * 1e4 + a2 * 100.0 + c, 1e-10);

  // Unordered, repeated and far-from-origin abscissae (conditioning of the normal equations).
  const std::vector<double> t2{140, 100, 120, 100, 130, 110};
  std::vector<double> y2;
  for (double ti : t2) y2.push_back(2.0 * ti * ti - 3.0 * ti + 5.0);
  const QuadFit g = fit_quadratic(t2, y2);
  EXPECT_NEAR(g.a1, 2.0, 1e-10);
  EXPECT_NEAR(g.a2, -3.0, 1e-8);
  EXPECT_NEAR(g.c, 5.0, 1e-6);
  EXPECT_LT(g.rms_residual, 1e-8);
}

TEST(NmrFit, QuadraticBadInputThrows) {
  expect_input_error([] { fit_quadratic({0, 20, 20, 0}, {0, 1, 2, 3}); }, {"3 distinct", "got 2"});
  expect_input_error([] { fit_quadratic({0, 20, 40}, {0, 1}); }, {"t has 3", "y has 2"});
  expect_input_error([] { fit_quadratic({0, 20, 40}, {0, std::nan(""), 1}); }, {"not finite"});
}

// Eq. 2 fitted to Table 2 + (t = 0, D = 0) for both measures; prints the coefficient table that
// docs/nmr.md reproduces.
TEST(NmrFit, Table2FitsReproduceTheData) {
  const auto rows = load_table2(table2_path());
  for (auto m : {DamageMeasure::damage_eq1, DamageMeasure::change_rate}) {
    std::printf("\n  Eq. 2 fit of %s (Table 2 + t = 0 point), t in days\n",
                m == DamageMeasure::damage_eq1 ? "D, Eq. 1" : "change rate (n-n0)/n0, Fig. 2");
    std::printf("  | solution        | a1 [1/d^2]   | a2 [1/d]     | c            | rms residual | max |res|    | rms/max|y| | value at 60 d |\n");
    for (const auto& s : kSolutions) {
      const QuadFit f = fit_damage_law(rows, s, m);
      ASSERT_EQ(f.n, 4);  // 3 samples + the untouched state
      EXPECT_EQ(f.t[0], 0.0);
      EXPECT_EQ(f.y[0], 0.0);
      double max_res = 0.0;
      for (double r : f.residuals) max_res = std::max(max_res, std::fabs(r));
      double ymax = 0.0;
      for (std::size_t i = 0; i < f.t.size(); ++i) {
        EXPECT_LE(std::fabs(f.y[i] - eval(f, f.t[i])), 1.0001 * max_res + 1e-15) << s << " point " << i;
        EXPECT_NEAR(f.fitted[i] + f.residuals[i], f.y[i], 1e-15);
        ymax = std::max(ymax, std::fabs(f.y[i]));
      }
      // 4 points, 3 parameters: one degree of freedom, so the residuals are small but not zero.
      EXPECT_LT(f.rms_residual, 0.06 * ymax) << s;
      EXPECT_GT(f.rms_residual, 0.0) << s;
      std::printf("  | %-15s | %12.4e | %12.4e | %12.4e | %12.4e | %12.4e | %10.3f | %13.5f |\n", s.c_str(),
                  f.a1, f.a2, f.c, f.rms_residual, max_res, f.rms_residual / ymax, eval(f, 60.0));
    }
  }
}

// Sign of a1 found in the data (see docs/nmr.md): with the t = 0 point, the pH3 and pH7 curves are
// concave (a1 < 0); pH5 and distilled water are convex (a1 > 0) because their 60 d damage
// jumps (pH5) or their 20 d damage is small (water). The paper's "concave for pH3 and pH5" holds
// only for pH3.
TEST(NmrFit, CurvatureOfTable2Fits) {
  const auto rows = load_table2(table2_path());
  for (auto m : {DamageMeasure::damage_eq1, DamageMeasure::change_rate}) {
    EXPECT_LT(fit_damage_law(rows, "pH3", m).a1, 0.0);
    EXPECT_GT(fit_damage_law(rows, "pH5", m).a1, 0.0);
    EXPECT_LT(fit_damage_law(rows, "pH7", m).a1, 0.0);
    EXPECT_GT(fit_damage_law(rows, "distilled_water", m).a1, 0.0);
    // The concave pH3 fit peaks just past the last sample (D: 66.4 d, change rate: 64.6 d), so
    // Eq. 2 fitted to Table 2 must not be extrapolated far beyond 60 days.
    const QuadFit f3 = fit_damage_law(rows, "pH3", m);
    const double vertex = -f3.a2 / (2.0 * f3.a1);
    std::printf("  pH3 %s fit: vertex at %.1f d\n", m == DamageMeasure::damage_eq1 ? "D" : "change-rate", vertex);
    EXPECT_GT(vertex, 60.0);
    EXPECT_LT(vertex, 70.0);
  }
}

TEST(NmrFit, OrderingAt60Days) {
  const auto rows = load_table2(table2_path());
  for (auto m : {DamageMeasure::damage_eq1, DamageMeasure::change_rate}) {
    const double d3 = eval(fit_damage_law(rows, "pH3", m), 60.0);
    const double d5 = eval(fit_damage_law(rows, "pH5", m), 60.0);
    const double d7 = eval(fit_damage_law(rows, "pH7", m), 60.0);
    const double dw = eval(fit_damage_law(rows, "distilled_water", m), 60.0);
    EXPECT_GT(d3, d5);
    EXPECT_GT(d5, d7);
    EXPECT_GT(d7, dw);
    EXPECT_GT(dw, 0.0);
  }
}

TEST(NmrFit, UnknownSolutionThrowsListingKnownOnes) {
  const auto rows = load_table2(table2_path());
  expect_input_error([&] { fit_damage_law(rows, "pH9", DamageMeasure::damage_eq1); },
                     {"'pH9'", "pH3", "pH5", "pH7", "distilled_water"});
  expect_input_error([&] { fit_damage_law({}, "pH3", DamageMeasure::change_rate); }, {"'pH3'", "(none)"});
}
