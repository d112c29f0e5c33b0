// pcc_lab core: time under load (issue 28; docs/model.md "Stress corrosion" and "Corrosion under load").
//
// PSC, the parallel-bonded stress-corrosion model (Potyondy 2007, IJRMMS 44:677-691; its solution scheme
// read from a public PFC implementation, psc.fis): a bond whose peripheral tensile stress sigma (P&C 2004
// Eq. 6: sigma = -Fn/A + |M| R/I, tension +) is at least the activation stress sigma_a corrodes, its diameter
// shrinking at
//     d(2 Rbar)/dt = -beta1 f_s exp(beta2 sigma / sigma_c)          [m/s]
// (below sigma_a it does not corrode). It breaks by the engine's strength check once the load the
// shrinking section carries raises sigma to sigma_c. f_s couples the chemistry (this lab's assumption,
// documented in docs/model.md): f = creep.air_rate_factor in air, b2_s / b2_water in a bath (the bath's
// initial Eq. 9 rate over distilled water's: pH3 5.0, pH5 3.7, pH7 1.3, water 1.0). The bath's own Eq. 9
// damage (uniform or front) grows alongside; a bond's damage is the sum, its radius (1 - D) Rbar0 (Eq. 8).
//
// The held-load process: the sample is confined (test.confining_stress), the platens servo-loaded to the
// held axial stress, then time advances in chemical steps, each followed by mechanical equilibrium
// (max unbalanced force / max contact force <= creep.equilibrium_ratio, PFC's solve ratio). A chemical step
// is creep.step_fraction of the smallest frozen-force time to failure of a corroding bond (psc.fis's
// estimate), capped by creep.max_damage_step. Equilibrium not regained within creep.max_equilibrium_cycles,
// or a creep strain beyond creep.failure_strain, is failure: time_to_failure. With beta1 = 0 it is the
// corrosion under load of a bath alone (corrosion.axial_stress).
#pragma once
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "pcc_lab/base/record.hpp"
#include "pcc_lab/engine/fix.hpp"
#include "pcc_lab/engine/simulation.hpp"
#include "pcc_lab/pcc/corrosion.hpp"

namespace pcc {

class FrontModel;

/// Peripheral tensile stress of a 2D parallel bond, section 2 Rbar x t (P&C 2004 Eq. 6; Fn compression +) [Pa].
double bond_tensile_stress(double fn, double mom, double rbar, double t);

struct PscLaw {
  double beta1 = 0;             ///< [m/s]
  double beta2 = 0;             ///< [-]
  double activation_ratio = 0;  ///< sigma_a / sigma_c [-]
  double rate_factor = 1;       ///< f_s [-]
  /// Diameter loss rate [m/s] at tensile stress sigma of a bond of strength sigma_c (0 below sigma_a).
  double rate(double sigma, double sigma_c) const;
};
/// From creep.* and the solution (f_s above).
PscLaw psc_law(const Config& cfg);
/// f_s of a solution: air_rate_factor for air, b2_s / b2_water otherwise.
double psc_rate_factor(const Config& cfg);

/// Radius ratio beta (new/current) at which a bond with frozen force and moment reaches sigma_c:
/// sigma_c beta^2 + Fn/(2Rt) beta - 3|M|/(2R^2 t) = 0, in [0.01, 1].
double psc_failure_ratio(double fn, double mom, double rbar, double t, double sigma_c);
/// Closed form: time for a bond of radius R0 under a constant tensile force F (no moment) to reach
/// sigma_c (Rf = F/(2 t sigma_c)): t_f = (2/(beta1 f)) [R e^{-a/R} - a E1(a/R)] from Rf to R0, a = beta2 Rf
/// (from the start only while sigma >= sigma_a) [s].
double psc_time_to_failure(const PscLaw& law, double F, double R0, double t, double sigma_c);

/// One chemical step of PSC over the intact bonds: the step length (creep.step_fraction of the smallest
/// frozen-force time to failure, at most max_damage_step of any bond's damage; 0: no bond corrodes) [s].
double psc_step_length(const Bonds& B, double t, const PscLaw& law, double step_fraction, double max_damage_step);
/// Advance every intact bond's PSC damage dsc[k] by dt with frozen forces (Heun: the mean of the rates at
/// the start and at the predicted radius) [-]; returns the largest increment.
double psc_advance(const Bonds& B, double t, const PscLaw& law, double dt, std::vector<double>& dsc);

/// One row of the strain-time record (config/schema.yaml's `creep` table).
struct CreepSample {
  std::int64_t step = 0;
  double days = 0;               ///< simulated time since the hold began [d]
  double axial_strain = 0;       ///< since the start of the axial loading [-]
  double creep_strain = 0;       ///< axial strain since the hold began [-]
  double lateral_strain = 0;     ///< [-] (negative: bulging)
  double axial_stress = 0;       ///< [Pa]
  double lateral_stress = 0;     ///< [Pa]
  double mean_damage = 0;        ///< mean bond damage (chemistry + stress corrosion) [-]
  std::int64_t broken_bonds = 0; ///< bonds broken since the hold began
  std::int64_t chemical_step = 0;
  std::int64_t equilibrium_cycles = 0;  ///< cycles the last equilibrium took
  static constexpr auto fields() {
    using S = CreepSample;
    return std::make_tuple(field("step", &S::step), field("days", &S::days), field("axial_strain", &S::axial_strain),
                           field("creep_strain", &S::creep_strain), field("lateral_strain", &S::lateral_strain),
                           field("axial_stress", &S::axial_stress), field("lateral_stress", &S::lateral_stress),
                           field("mean_damage", &S::mean_damage), field("broken_bonds", &S::broken_bonds),
                           field("chemical_step", &S::chemical_step), field("equilibrium_cycles", &S::equilibrium_cycles));
  }
};

struct HeldLoad {
  double confining_stress = 0;  ///< [Pa]
  double axial_stress = 0;      ///< held platen stress [Pa]
  double max_days = 365;        ///< [d]
  bool stress_corrosion = true; ///< PSC on (creep) or off (corrosion under load of the bath alone)
};

struct CreepSummary {
  double confining_stress = 0, axial_stress = 0;  ///< [Pa]
  bool failed = false;
  double time_to_failure_days = std::numeric_limits<double>::quiet_NaN();
  double days = 0;  ///< simulated time reached [d]
  std::string stop_reason;
  std::int64_t chemical_steps = 0, cycles = 0, broken_bonds = 0;
  double creep_strain = 0;  ///< at the end [-]
  /// The creep stages from the strain rate of the record: the minimum rate (secondary creep) [1/d], the end
  /// of the primary stage (the rate first within 2x of the minimum) and the start of the tertiary stage (the
  /// rate last within 2x of the minimum) [d]; NaN where the record is too short.
  double min_creep_rate = std::numeric_limits<double>::quiet_NaN();
  double primary_end_days = std::numeric_limits<double>::quiet_NaN();
  double tertiary_start_days = std::numeric_limits<double>::quiet_NaN();
};

/// The held load as a fix (fix.hpp): confining, ramping (platens servo-loaded at most at the test's platen
/// speed), holding (chemical steps and equilibria), done.
class HeldLoadTest : public Fix, public BondHolder {
 public:
  enum class Phase { confining, ramping, holding, done };
  HeldLoadTest(Simulation& sim, const Config& cfg, const HeldLoad& load);
  ~HeldLoadTest() override;
  HeldLoadTest(const HeldLoadTest&) = delete;  // registered in sim.bond_holders by address
  HeldLoadTest& operator=(const HeldLoadTest&) = delete;
  std::string name() const override;
  bool proceed(Simulation&) override { return phase_ != Phase::done; }
  void pre_cycle(Simulation&) override;
  void end_of_cycle(Simulation&) override;
  double fraction() const override;
  std::string detail() const override;
  bool milestone() const override { return milestone_; }
  Phase phase() const { return phase_; }
  const std::vector<CreepSample>& record() const { return record_; }
  CreepSummary summarize() const;
  void bonds_reordered(const std::vector<std::size_t>& order) override;

 private:
  double ratio() const;  ///< max unbalanced force / max contact force
  void take_sample();
  void chemical_step();
  void finish(const std::string& why, bool failed);
  Simulation& sim_;
  Config cfg_;
  HeldLoad load_;
  PscLaw law_;
  CorrosionKinetics kin_;
  BondForceRule rule_;
  std::unique_ptr<FrontModel> front_;
  Phase phase_ = Phase::confining;
  std::vector<CreepSample> record_;
  std::vector<double> dsc_, chem_;  ///< per bond: stress-corrosion and chemical damage [-]
  double H0_ = 0, W0_ = 0, hold_strain_ = 0, days_ = 0, vmax_ = 0;
  std::int64_t cycles_ = 0, eq_cycles_ = 0, steps_ = 0, cracks0_ = 0;
  bool milestone_ = false, failed_ = false, arrived_ = false;
  double ramp_max_ = 0;
  double ttf_ = std::numeric_limits<double>::quiet_NaN();
  std::string stop_reason_;
};

/// Run a held load to its end (failure, max_days, creep.max_steps, or nothing left to corrode).
CreepSummary run_held_load(Simulation& sim, const Config& cfg, const HeldLoad& load, std::vector<CreepSample>* record = nullptr,
                           const RunControl& ctl = {});

}  // namespace pcc
