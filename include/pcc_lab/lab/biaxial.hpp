// pcc_lab core: the biaxial ("triaxial" in 2D) compression test and its analysis.
//   confining: all four walls servo-controlled to the confining stress;
//   loading:   platens at constant velocity (strain control), lateral walls servo-held at the
//              confining stress, until the axial stress falls below stop_peak_fraction of its peak or
//              the strain limit is reached.
// Strains are measured from the wall gaps at the start of loading, compression positive.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pcc_lab/engine/simulation.hpp"
#include "pcc_lab/lab/specimen.hpp"

namespace pcc {

struct StressStrainSample {
  std::int64_t step = 0;
  double time = 0;               ///< [s]
  double axial_strain = 0;       ///< (H0 - H)/H0 [-]
  double lateral_strain = 0;     ///< (W0 - W)/W0 [-] (negative when the sample bulges)
  double volumetric_strain = 0;  ///< 1 - H*W/(H0*W0) (area strain in 2D) [-]
  double axial_stress = 0;       ///< [Pa]
  double lateral_stress = 0;     ///< [Pa]
  double deviatoric_stress = 0;  ///< axial - lateral [Pa]
  std::int64_t tensile_cracks = 0, shear_cracks = 0;  ///< cumulative, load-induced

  /// The stored fields, in file order (record.hpp; the columns of config/schema.yaml's `stress_strain` table).
  static constexpr auto fields() {
    using S = StressStrainSample;
    return std::make_tuple(field("step", &S::step), field("time", &S::time), field("axial_strain", &S::axial_strain),
                           field("lateral_strain", &S::lateral_strain), field("volumetric_strain", &S::volumetric_strain),
                           field("axial_stress", &S::axial_stress), field("lateral_stress", &S::lateral_stress),
                           field("deviatoric_stress", &S::deviatoric_stress), field("tensile_cracks", &S::tensile_cracks),
                           field("shear_cracks", &S::shear_cracks));
  }
};

struct BiaxialSummary {
  double peak_axial_stress = 0;       ///< [Pa]
  double peak_deviatoric_stress = 0;  ///< [Pa]
  double strain_at_peak = 0;          ///< axial strain at peak deviatoric stress [-]
  double youngs_modulus = 0;          ///< d(sigma_dev)/d(eps_a) around modulus_fraction of peak [Pa]
  double poisson_ratio = 0;           ///< -d(eps_lat)/d(eps_a) in the same window [-]
  double crack_initiation_stress = 0; ///< crack-initiation stress sigma_ci (crack_onset_stress) [Pa] (NaN: none)
  double first_bond_break_stress = 0; ///< axial stress at the first load-induced bond break [Pa] (NaN: none)
  std::vector<std::string> warnings;  ///< e.g. a test that stopped before it cracked (no failure strength)
  std::int64_t tensile_cracks = 0, shear_cracks = 0;
  std::int64_t loading_steps = 0, confining_steps = 0;
  std::string stop_reason;
  std::int64_t cracks_before_loading = 0;  ///< bonds broken in the confinement phase (load cause, before loading)
  std::int64_t spatial_sorts = 0;  ///< re-sorts of the particle order during the test (Simulation::keep_spatial_order)
  double residual_stress = 0;         ///< mean axial stress over the last 2e-4 strain before the stop, post-peak [Pa] (NaN: none)
  double strain_at_stop = 0;          ///< axial strain of the last recorded row [-]
  double confinement_error_max = 0;   ///< max |lateral stress - confining stress| over the recorded loading rows [Pa]
  double confinement_error_step_max = 0;  ///< the same over every loading cycle (single-cycle spikes included) [Pa]
};

/// Everything a BiaxialTest carries between cycles (checkpoint/resume).
struct BiaxialTestState {
  int phase = 0;  ///< BiaxialTest::Phase
  std::vector<StressStrainSample> record;
  std::int64_t start_step = 0, loading_start_step = 0;
  std::int64_t spatial_sorts0 = 0;  ///< the engine's spatial sorts when the test began
  double H0 = 0, W0 = 0, next_record = 0;
  double peak_axial = 0, confinement_error_max = 0, confinement_error_step_max = 0;
  double servo_integral[2] = {0, 0};
  int held = 0;
  bool hold = false, confined = false;
  std::int64_t first_crack = 0;
  std::string stop_reason;
  double axial_strain_rate = 0, stop_at_fraction_of_peak = 0, max_axial_strain = 0;  ///< set_loading()
  double release_from = 0;  ///< mean wall stress at the start of the test [Pa] (release ramp)
};

/// The loading test as a fix (fix.hpp): before each cycle the walls' servo of the current phase, after it
/// the confinement check or the loading record and stop rule. Run by run_fix (the CLI to its end, the ROS
/// node in slices of cycles). One protocol for every test type (test.type, docs/model.md "Test types"):
/// the genesis stress is released (or the confinement installed) by the walls' servo, then the specimen is
/// loaded at test.axial_strain_rate: biaxial and ucs by the platens with the lateral walls servoed (ucs: to
/// 0), brazilian by the platens on the disc (lateral walls retired), direct_tension by the rigid grips. The
/// record's axial strain and stress are positive in the loading direction (direct_tension: tension +,
/// stress = grip force / (W t); brazilian: platen force / (D t)).
class BiaxialTest : public Fix {
 public:
  enum class Phase { confining, loading, done };
  BiaxialTest(Simulation& sim, const TestConfig& tc);

  /// Run the test until it is done, held at the confinement, or ctl.max_cycles; true once done.
  bool run(const RunControl& ctl = {});
  // ---- the fix: proceed (stop request, hold, loading start), the servo before the cycle, the checks after
  std::string name() const override;  ///< "confining", "loading", "done"
  bool proceed(Simulation&) override;
  void pre_cycle(Simulation&) override;
  void end_of_cycle(Simulation&) override;
  double fraction() const override;  ///< axial strain over test.max_axial_strain (0 while confining)
  std::string detail() const override;
  /// Ask the test to stop before its next cycle (operator stop).
  void request_stop(const std::string& why) { stop_request_ = why; }
  /// Operator console (ROS load frame): hold the confinement once reached instead of starting the axial
  /// loading at once; release_hold() starts it. While held the sample is frozen (run() takes no cycle),
  /// so a test held and released gives exactly the numbers of one run straight through (the CLI).
  void set_hold(bool hold) { s_.hold = hold; }
  void release_hold() { s_.hold = false; }
  bool holding() const { return phase() == Phase::confining && s_.confined && s_.hold; }
  /// Loading parameters may change until loading starts (0 keeps a value).
  void set_loading(double strain_rate, double stop_peak_fraction, double max_axial_strain);
  const TestConfig& test_config() const { return tc_; }
  double peak_axial_stress() const { return s_.peak_axial; }

  Phase phase() const { return static_cast<Phase>(s_.phase); }
  const std::vector<StressStrainSample>& record() const { return s_.record; }
  /// Current sample (not necessarily recorded).
  StressStrainSample current() const;
  BiaxialSummary summarize() const;
  /// Index of the first crack event that belongs to the loading phase.
  std::size_t first_loading_crack() const { return first_crack(); }

  /// The test's state, and a test continued from one (the simulation restored to the same cycle).
  BiaxialTestState state() const;
  void restore(const BiaxialTestState& st);

  std::function<void(const StressStrainSample&)> on_sample;  ///< every recorded sample
  std::function<void(Phase)> on_phase;                       ///< phase changes

 private:
  void start_loading();
  void set_phase(Phase p) { s_.phase = static_cast<int>(p); }
  std::size_t first_crack() const { return static_cast<std::size_t>(s_.first_crack); }
  void finish_test();
  void end_confining_cycle();
  void end_loading_cycle();
  void servo_lateral();
  double lateral_vmax() const;
  void take_sample();
  double loading_strain() const;  ///< axial strain of the loading so far, positive in the loading direction

  Simulation& sim_;
  TestConfig tc_;
  TestType type_;
  BiaxialTestState s_;  ///< everything the test carries between cycles (its checkpoint)
  std::string stop_request_;
};

/// The loading arguments' ranges (the one check: Lab::start_loading and BiaxialTest::set_loading); throws
/// InputError naming `what`.
void check_loading_arguments(const std::string& what, double strain_rate, double stop_peak_fraction, double max_axial_strain);

/// Fit E and nu from a record (exposed for tests): least squares over pre-peak samples whose
/// deviatoric stress lies in [(f - w), (f + w)] * peak.
void fit_elastic(const std::vector<StressStrainSample>& rec, double fraction, double window, double& E, double& nu);

}  // namespace pcc
