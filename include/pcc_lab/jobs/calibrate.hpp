// pcc_lab core: automatic calibration of micro parameters against lab macro properties (Table 4), and the
// paper's inverse analysis of corrosion damage (Sec. 3.3.2: find D_p from the corroded peak strengths,
// then fit Eq. 9 over time).
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pcc_lab/base/config.hpp"

namespace pcc {

struct MacroProps {
  double peak = 0;  ///< peak axial stress [Pa]
  double E = 0;     ///< Young's modulus [Pa]
  double nu = 0;    ///< Poisson's ratio [-]
  double peak_std = 0, E_std = 0, nu_std = 0;  ///< spread over the seeds
  int runs = 0;
};

/// Mean macro properties of the biaxial test over `seeds` seeds (seed, seed+1, ...), `workers` seeds at a
/// time (each on cfg.simulation.threads threads; the result does not depend on `workers`).
MacroProps measure_macro(const Config& cfg, int seeds, int workers = 1);

struct CalibrationTargets {
  double peak = 230.32e6, E = 55.45e9, nu = 0.23;  ///< Table 4 (lab)
  double tol_peak = 0.03, tol_E = 0.03, tol_nu = 0.03;  ///< relative, relative, absolute
};

struct CalibrationIteration {
  int iteration = 0;
  double contact_modulus = 0, bond_modulus = 0, stiffness_ratio = 0, strength_mean = 0, strength_std = 0;
  MacroProps result;
  Config config;  ///< the full configuration this iteration measured
};

struct CalibrationResult {
  Config calibrated;
  std::vector<CalibrationIteration> iterations;
  bool converged = false;
};

/// Quasi-Newton (Broyden) search in log space over three groups of micro parameters: the moduli E* and
/// Ebar (together), the stiffness ratios kn/ks (contacts and bonds together) and the bond strengths (means
/// and stds together); other parameters stay fixed. Each iteration averages `seeds` runs. Stops when
/// peak, E (relative) and nu (absolute) are within tolerance or after max_iter iterations. `workers` seeds
/// run at a time. `base_measured`, if given, is taken as iteration 1's measurement of `base` (e.g. from a
/// study that already ran those seeds), so the search starts with its first step.
CalibrationResult calibrate(const Config& base, const CalibrationTargets& targets, int seeds, int max_iter,
                            const std::function<void(const CalibrationIteration&)>& on_iteration = {},
                            int workers = 1, const MacroProps* base_measured = nullptr);

struct InverseTarget {
  std::string solution;
  double days = 0;
  double peak = 0;  ///< target (lab) peak axial stress [Pa]
};
struct InverseResult {
  std::vector<InverseTarget> targets;
  std::vector<double> damage;       ///< D_p found for each target
  std::vector<double> peak_found;   ///< peak at that D_p [Pa]
  std::vector<int> evaluations;     ///< forward runs per target
  std::vector<bool> converged;      ///< D_p found within the tolerance (false: the target is out of reach)
  std::vector<std::string> reasons; ///< why not, per target ('' when converged)
  bool all_converged() const {
    for (bool c : converged)
      if (!c) return false;
    return true;
  }
  struct Fit { std::string solution; double b1 = 0, b2 = 0, c = 0, rms = 0; int points = 0; };
  std::vector<Fit> fits;            ///< Eq. 9 per solution over time
};

/// Forward model: peak axial stress of the sample corroded to a uniform D_p (mean over the seeds'
/// samples; genesis runs once per seed and is reused).
class ForwardModel {
 public:
  ForwardModel(const Config& base, int seeds);
  ~ForwardModel();
  double peak(double damage);
  int evaluations() const { return evals_; }

 private:
  struct Impl;
  Impl* impl_;
  int evals_ = 0;
};

/// The paper's three steps: for each target find D_p with peak(D_p) = target by a bracketing root finder
/// (regula falsi with bisection safeguard on [0, 0.95], tolerance `tol_damage`), then fit
/// D_p(t) = b1*t^2 + b2*t + c per solution (least squares; exact through 3 points).
InverseResult inverse_analysis(const Config& base, const std::vector<InverseTarget>& targets, int seeds,
                               double tol_damage = 0.005,
                               const std::function<void(const std::string&)>& log = {});

/// Targets for a round-trip check: the forward model's peaks at the Table 6 D_p of each (solution, days).
std::vector<InverseTarget> forward_targets(const Config& base, const std::vector<std::string>& solutions,
                                           const std::vector<double>& days, int seeds);

/// Read targets from CSV: solution,days,peak_mpa (header line, # comments).
std::vector<InverseTarget> load_inverse_targets(const std::string& path);

/// The `pcc_lab calibrate` JSON: the iterations (parameters in GPa/MPa, the measured means and spreads),
/// seeds, workers, targets.
nlohmann::ordered_json calibration_json(const CalibrationResult& r, const CalibrationTargets& tg, int seeds, int workers);
/// Write a calibrated config as commented YAML with a header naming the run and its state (`state`: "in
/// progress ...", "converged: yes|no"). Throws InputError when the file cannot be written.
void write_calibrated_config(const std::string& path, const Config& cfg, int seeds, int iterations, const std::string& state);
/// The `pcc_lab inverse` JSON: D_p per target, the Eq. 9 fits, convergence.
nlohmann::ordered_json inverse_json(const InverseResult& r, int seeds);

}  // namespace pcc
