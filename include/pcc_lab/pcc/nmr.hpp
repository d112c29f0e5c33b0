// pcc_lab core: NMR porosity damage of the corroded limestone (paper Section 2, ROS-free).
// Porosities are fractions (0.0543, not 5.43 %) everywhere in this API; the shipped Table 2 CSV
// stores percent and load_table2 converts. Corrosion time is in days, the paper's unit for the
// fits of Eq. 2, and every such argument is named `days`.
#pragma once
#include <string>
#include <vector>

#include "pcc_lab/base/config.hpp"  // pcc::InputError

namespace pcc {

/// Paper Eq. 1: porosity damage D = (n - n0) / (1 - n0), n0 the initial and n the corroded
/// porosity (fractions). Throws InputError naming "n0" or "n" if either is outside [0, 1).
double porosity_damage(double n0, double n);

/// Relative porosity change (n - n0) / n0 (fraction): the last column of Table 2 ("Porosity
/// Change/%", in percent there) and the "damage rate" plotted against time in Fig. 2.
/// Throws InputError if n0 is outside (0, 1) or n outside [0, 1).
double porosity_change_rate(double n0, double n);

/// One row of Table 2: one sample, its solution, immersion time and both porosities.
struct NmrRecord {
  std::string solution;  ///< "pH3", "pH5", "pH7" or "distilled_water" in the shipped table
  double days = 0.0;     ///< immersion (corrosion) time [d]
  double n0 = 0.0;       ///< initial porosity (fraction)
  double n = 0.0;        ///< porosity after corrosion (fraction)
};

/// Reads a Table 2 CSV: lines starting with '#' and blank lines are skipped, the first other line
/// must be the header "solution,days,initial_porosity_pct,corroded_porosity_pct", each further line
/// one sample with porosities in percent (converted to fractions). Throws InputError naming the
/// file and line for an unreadable file, a wrong header, a malformed row or an out-of-range value.
std::vector<NmrRecord> load_table2(const std::string& csv_path);

/// Path of the shipped Table 2: PCC_LAB_DATA_DIR "/table2_nmr_porosity.csv" when the macro is
/// defined at compile time, else the repository-relative "data/table2_nmr_porosity.csv".
std::string table2_default_path();

/// Solutions in `rows`, in order of first appearance, each once.
std::vector<std::string> table2_solutions(const std::vector<NmrRecord>& rows);

/// Least-squares fit of the Eq. 2 form y = a1*t^2 + a2*t + c.
struct QuadFit {
  double a1 = 0.0, a2 = 0.0, c = 0.0;  ///< coefficients (units of y per day^2, per day, y)
  double rms_residual = 0.0;           ///< sqrt(mean(residual^2))
  std::vector<double> t, y;            ///< the fitted points
  std::vector<double> fitted;          ///< a1*t^2 + a2*t + c at each t
  std::vector<double> residuals;       ///< y - fitted
  int n = 0;                           ///< number of points
};

/// Ordinary least squares for y = a1*t^2 + a2*t + c (paper Eq. 2 form). Throws InputError if
/// t and y differ in length, hold a non-finite value, or t has fewer than 3 distinct values.
QuadFit fit_quadratic(const std::vector<double>& t, const std::vector<double>& y);

/// Which damage measure fit_damage_law fits against time.
enum class DamageMeasure {
  damage_eq1,   ///< D = (n - n0)/(1 - n0), paper Eq. 1
  change_rate,  ///< (n - n0)/n0, Table 2's last column / Fig. 2's "damage rate" (fraction)
};

/// Paper Eq. 2 fitted for one solution: the points (days, measure) of every row of `solution`
/// plus the untouched state (t = 0, D = 0) as one more data point (docs/model.md section 0), then
/// fit_quadratic. Throws InputError for a solution absent from `rows`, listing the known ones.
QuadFit fit_damage_law(const std::vector<NmrRecord>& rows, const std::string& solution,
                       DamageMeasure m);

/// Eq. 2 evaluated: a1*days^2 + a2*days + c.
double eval(const QuadFit& fit, double days);

}  // namespace pcc
