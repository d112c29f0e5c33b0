// pcc_lab core: biaxial test protocol and curve analysis.
#include <Eigen/Dense>

#include "pcc_lab/lab/biaxial.hpp"
#include "pcc_lab/engine/servo.hpp"
#include "pcc_lab/lab/crack_analysis.hpp"

#include <sstream>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcc {

BiaxialTest::BiaxialTest(Simulation& sim, const TestConfig& tc) : sim_(sim), tc_(tc), type_(test_type(tc.type)) {
  if (type_ != TestType::biaxial) tc_.confining_stress = 0;  // ucs, brazilian, direct_tension: unconfined
  const bool disc = !sim_.walls[kLeft].active && !sim_.walls[kRight].active;  // carve_disc retired the sides
  if ((type_ == TestType::brazilian) != disc)
    throw InputError(type_ == TestType::brazilian ? "test.type brazilian needs a disc specimen (sample.shape: disc)"
                                                  : "test.type " + tc.type + " needs a rectangular specimen (sample.shape: rectangle; a disc is for the brazilian test)");
  // the particles stay in spatial order through the test (re-sorted at a list rebuild once out of order;
  // the test holds no per-particle or per-bond arrays; outputs name particles by id, and bonds by their
  // index in the saved state: the re-sorts put them in order again and rename them in the crack log)
  sim_.keep_spatial_order = true;
  s_.spatial_sorts0 = sim_.spatial_sorts();
  s_.start_step = sim_.step_count;
  s_.release_from = 0.5 * (sim_.axial_stress() + sim_.lateral_stress());
  sim_.context_cause = CrackCause::load;
  sim_.context_axial_strain = 0;
  s_.first_crack = static_cast<std::int64_t>(sim_.cracks.size());
}

double BiaxialTest::lateral_vmax() const {
  // The lateral walls must follow the sample's dilation, which after the peak (a macro-crack opening,
  // blocks sliding) is several times the platen speed: their speed limit follows the loading rate and the
  // sample size (servo_speed_factor x rate x H), unless servo_max_velocity fixes it.
  if (tc_.servo_max_velocity > 0) return tc_.servo_max_velocity;
  return std::max(0.05, tc_.servo_speed_factor * tc_.axial_strain_rate * std::max(s_.H0, sim_.height()));
}

void BiaxialTest::servo_lateral() {
  // PI servo (velocity form): v = G*(F_target - F) + I, I += servo_integral*G*(F_target - F), both limited to
  // lateral_vmax. A proportional servo alone lags a dilating sample by v/G (the lateral stress creeps above
  // the target after the peak); the integral term carries the dilation speed so the error returns to zero.
  const double t = sim_.params.thickness, s = tc_.confining_stress, vmax = lateral_vmax();
  const auto& P = sim_.particles;
  for (int w : {kLeft, kRight}) {
    const double p = servo_velocity(sim_, w, s * sim_.height() * t, 1e300);  // proportional term, unlimited
    double& I = s_.servo_integral[w == kLeft ? 0 : 1];
    I = std::max(-vmax, std::min(vmax, I + tc_.servo_integral * p));
    // feed-forward: the overlap-weighted mean x-velocity of the particles touching the wall
    const Wall& wl = sim_.walls[w];
    double so = 0, sv = 0;
    for (auto k : wl.cand) {
      const double ov = P.r[k] - wl.normal * (P.x[k] - wl.pos);
      if (ov > 0) { so += ov; sv += ov * P.vx[k]; }
    }
    const double ff = so > 0 ? tc_.servo_feed_forward * sv / so : 0.0;
    // the limit applies to the correction, not to the feed-forward: a sample that fails dynamically after
    // the peak bulges at a speed set by its released elastic energy, not by the platens
    sim_.walls[w].vel = ff + std::max(-vmax, std::min(vmax, p + I));
  }
}

StressStrainSample BiaxialTest::current() const {
  StressStrainSample s;
  s.step = sim_.step_count;
  s.time = sim_.time;
  const double H = sim_.height(), W = sim_.width();
  const bool grips = type_ == TestType::direct_tension && phase() != Phase::confining;
  if (grips) {  // the walls are retired: the grips' travel, the grips' force over the section W0 x t
    s.axial_strain = loading_strain();
    s.axial_stress = grip_force(sim_) / (s_.W0 * sim_.params.thickness);
  } else {
    if (phase() != Phase::confining) {
      s.axial_strain = (s_.H0 - H) / s_.H0;
      s.lateral_strain = (s_.W0 - W) / s_.W0;
      s.volumetric_strain = 1.0 - (H * W) / (s_.H0 * s_.W0);
    }
    s.axial_stress = sim_.axial_stress();
    s.lateral_stress = sim_.lateral_stress();
  }
  s.deviatoric_stress = s.axial_stress - s.lateral_stress;
  for (std::size_t k = first_crack(); k < sim_.cracks.size(); ++k) {
    if (sim_.cracks[k].cause != CrackCause::load) continue;
    if (sim_.cracks[k].mode == CrackMode::tensile) ++s.tensile_cracks;
    else if (sim_.cracks[k].mode == CrackMode::shear) ++s.shear_cracks;
  }
  return s;
}

void BiaxialTest::take_sample() {
  s_.record.push_back(current());
  if (on_sample) on_sample(s_.record.back());
}

void BiaxialTest::start_loading() {
  set_phase(Phase::loading);
  s_.H0 = sim_.height();
  s_.W0 = sim_.width();
  s_.loading_start_step = sim_.step_count;
  s_.first_crack = static_cast<std::int64_t>(sim_.cracks.size());
  const double v = 0.5 * tc_.axial_strain_rate * s_.H0;  // each platen (grip) moves at rate*H0/2
  if (type_ == TestType::direct_tension) {
    make_grips(sim_, tc_.grip_fraction, v);
  } else {
    sim_.walls[kBottom].vel = +v;
    sim_.walls[kTop].vel = -v;
  }
  s_.next_record = tc_.record_strain_interval;
  if (on_phase) on_phase(phase());
  take_sample();
}

void check_loading_arguments(const std::string& what, double strain_rate, double stop_peak_fraction, double max_axial_strain) {
  if (!(strain_rate >= 0) || !(stop_peak_fraction >= 0 && stop_peak_fraction < 1) || !(max_axial_strain >= 0) ||
      max_axial_strain >= 0.5)
    throw InputError(what + ": strain_rate must be >= 0, stop_peak_fraction in [0, 1), max_axial_strain in [0, 0.5) (0 keeps "
                            "the config's)");
  // the config's own floor (test.max_axial_strain >= 1e-4: the peak of rock lies near 1e-3): a test stopped
  // before it is not a test (issue 30: max_axial_strain 1e-9 was done after 1 step with a 5 MPa "peak")
  if (max_axial_strain > 0 && max_axial_strain < 1e-4)
    throw InputError(what + ": max_axial_strain must be 0 (the config's) or >= 1e-4 (the peak of rock lies near 1e-3), got " +
                     std::to_string(max_axial_strain));
  if (strain_rate > 0 && !std::isfinite(strain_rate)) throw InputError(what + ": strain_rate must be finite");
}

void BiaxialTest::set_loading(double strain_rate, double stop_peak_fraction, double max_axial_strain) {
  if (phase() != Phase::confining) throw InputError("loading parameters can only change before loading starts");
  check_loading_arguments("loading", strain_rate, stop_peak_fraction, max_axial_strain);
  if (strain_rate > 0) tc_.axial_strain_rate = strain_rate;
  if (stop_peak_fraction > 0) tc_.stop_at_fraction_of_peak = stop_peak_fraction;
  if (max_axial_strain > 0) tc_.max_axial_strain = max_axial_strain;
}

void BiaxialTest::finish_test() {
  set_phase(Phase::done);
  for (auto& w : sim_.walls) w.vel = 0;
  if (on_phase) on_phase(phase());
}

bool BiaxialTest::proceed(Simulation&) {
  if (phase() == Phase::done) return false;
  if (!stop_request_.empty()) {  // an operator stop: no further cycle
    s_.stop_reason = stop_request_;
    finish_test();
    return false;
  }
  if (phase() == Phase::confining && s_.confined) {
    if (s_.hold) return false;  // held at the confinement (the load frame's operator): frozen, no cycle
    start_loading();          // a released hold: loading starts now, exactly where the CLI's would have
  }
  return true;
}

void BiaxialTest::pre_cycle(Simulation&) {
  if (phase() == Phase::confining) {
    // A confining stress below the stress the sample starts at (an unconfined test: 0) is reached along a
    // linear ramp over release_steps cycles, then held: the stress locked in by genesis is released
    // quasi-statically instead of by the walls jumping away. A higher one is servoed to directly.
    const double s = tc_.confining_stress;
    const std::int64_t k = sim_.step_count - s_.start_step;
    double target = s;
    if (s < s_.release_from && tc_.release_steps > 0 && k < tc_.release_steps)
      target = s_.release_from + (s - s_.release_from) * static_cast<double>(k + 1) / tc_.release_steps;
    servo_walls(sim_, target, target);
  } else if (phase() == Phase::loading) {
    if (type_ == TestType::biaxial || type_ == TestType::ucs) servo_lateral();  // brazilian, tension: no side walls
    sim_.context_axial_strain = loading_strain();
  }
}

void BiaxialTest::end_of_cycle(Simulation&) {
  if (phase() == Phase::confining) end_confining_cycle();
  else if (phase() == Phase::loading) end_loading_cycle();
}

void BiaxialTest::end_confining_cycle() {
  const double s = tc_.confining_stress;
  const std::int64_t k = sim_.step_count - s_.start_step;  // cycles of the confinement so far, this one included
  const bool release = s < s_.release_from && tc_.release_steps > 0;
  const double ea = std::fabs(sim_.axial_stress() - s), el = std::fabs(sim_.lateral_stress() - s);
  const double tol = tc_.confine_tolerance * std::max(s, 1e5);
  s_.held = (ea < tol && el < tol && (!release || k >= tc_.release_steps)) ? s_.held + 1 : 0;
  if (s_.held >= 200) {
    s_.confined = true;
  } else if (k >= tc_.confine_max_steps) {
    // out of its step limit: within the tolerance at that cycle counts as confined; otherwise the test
    // fails with the reason (never a loading from a confinement that was not reached)
    if (s_.held > 0) {
      s_.confined = true;
    } else {
      std::ostringstream os;
      os << "confinement not reached within test.confine_max_steps = " << tc_.confine_max_steps << " cycles: axial "
         << sim_.axial_stress() / 1e6 << " MPa, lateral " << sim_.lateral_stress() / 1e6 << " MPa, target " << s / 1e6
         << " MPa (test.confine_tolerance " << tc_.confine_tolerance << ")";
      throw NumericalError(os.str());
    }
  }
  if (s_.confined && !s_.hold) start_loading();
}

void BiaxialTest::end_loading_cycle() {
  s_.confinement_error_step_max = std::max(s_.confinement_error_step_max, std::fabs(sim_.lateral_stress() - tc_.confining_stress));
  const double ea = loading_strain();
  if (ea >= s_.next_record) {
    take_sample();
    s_.confinement_error_max = std::max(s_.confinement_error_max, std::fabs(s_.record.back().lateral_stress - tc_.confining_stress));
    while (s_.next_record <= ea) s_.next_record += tc_.record_strain_interval;
    const auto& last = s_.record.back();
    s_.peak_axial = std::max(s_.peak_axial, last.axial_stress);
    // the post-peak stop is armed once the sample has cracked measurably (test.peak_min_cracks load cracks):
    // a stress drop before that is the platens' start-up transient or a soft sample's settling, not a failure
    const bool cracked = sim_.cracks.size() >= first_crack() + static_cast<std::size_t>(tc_.peak_min_cracks);
    if (cracked && last.axial_stress < tc_.stop_at_fraction_of_peak * s_.peak_axial && s_.peak_axial > tc_.confining_stress) {
      s_.stop_reason = "post_peak";
      finish_test();
      return;
    }
  }
  if (ea >= tc_.max_axial_strain) {
    s_.stop_reason = "strain_limit";
    finish_test();
  }
}

double BiaxialTest::fraction() const {
  if (phase() == Phase::done) return 1.0;
  if (phase() == Phase::confining) return 0.0;
  return std::min(1.0, loading_strain() / tc_.max_axial_strain);
}

double BiaxialTest::loading_strain() const {
  // the grips move at the constant rate*H0/2 each (make_grips): their separation grows by rate*H0 per second
  if (type_ == TestType::direct_tension)
    return tc_.axial_strain_rate * static_cast<double>(sim_.step_count - s_.loading_start_step) * sim_.dt;
  return (s_.H0 - sim_.height()) / s_.H0;
}

std::string BiaxialTest::detail() const {
  const auto cur = current();
  std::ostringstream os;
  if (phase() == Phase::confining) {
    os << "axial " << cur.axial_stress / 1e6 << " MPa, lateral " << cur.lateral_stress / 1e6 << " MPa";
  } else {
    os.setf(std::ios::fixed);
    os.precision(3);
    os << "strain " << 100 * cur.axial_strain << " %, axial " << cur.axial_stress / 1e6 << " MPa, cracks "
       << cur.tensile_cracks << " T / " << cur.shear_cracks << " S";
  }
  return os.str();
}

std::string BiaxialTest::name() const {
  return phase() == Phase::confining ? "confining" : phase() == Phase::loading ? "loading" : "done";
}

BiaxialTestState BiaxialTest::state() const {
  BiaxialTestState st = s_;
  st.axial_strain_rate = tc_.axial_strain_rate;  // the loading parameters (set_loading may have changed them)
  st.stop_at_fraction_of_peak = tc_.stop_at_fraction_of_peak;
  st.max_axial_strain = tc_.max_axial_strain;
  return st;
}

void BiaxialTest::restore(const BiaxialTestState& st) {
  if (st.phase < 0 || st.phase > 2 || st.first_crack < 0 || static_cast<std::size_t>(st.first_crack) > sim_.cracks.size())
    throw InputError("checkpoint: test state out of range (phase or first crack)");
  s_ = st;
  tc_.axial_strain_rate = st.axial_strain_rate;
  tc_.stop_at_fraction_of_peak = st.stop_at_fraction_of_peak;
  tc_.max_axial_strain = st.max_axial_strain;
}

bool BiaxialTest::run(const RunControl& ctl) {
  run_fix(sim_, *this, ctl);
  return phase() == Phase::done;
}

void fit_elastic(const std::vector<StressStrainSample>& rec, double fraction, double window, double& E, double& nu) {
  E = std::numeric_limits<double>::quiet_NaN();
  nu = E;
  if (rec.size() < 2) return;
  std::size_t ip = 0;
  for (std::size_t k = 0; k < rec.size(); ++k)
    if (rec[k].deviatoric_stress > rec[ip].deviatoric_stress) ip = k;
  const double q0 = rec.front().deviatoric_stress;
  const double peak = rec[ip].deviatoric_stress - q0;  // deviatoric increment from the start of loading
  const double lo = q0 + (fraction - window) * peak, hi = q0 + (fraction + window) * peak;
  // least squares q = E*eps_a + q0 and eps_l = -nu*eps_a + l0 over the window: one design matrix [eps_a 1],
  // two right-hand sides (Eigen's column-pivoting QR)
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k <= ip; ++k)
    if (rec[k].deviatoric_stress >= lo && rec[k].deviatoric_stress <= hi) idx.push_back(k);
  if (idx.size() >= 3) {
    const auto n = static_cast<Eigen::Index>(idx.size());
    Eigen::MatrixXd A(n, 2), rhs(n, 2);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& s = rec[idx[static_cast<std::size_t>(i)]];
      A(i, 0) = s.axial_strain;
      A(i, 1) = 1.0;
      rhs(i, 0) = s.deviatoric_stress;
      rhs(i, 1) = s.lateral_strain;
    }
    const auto qr = A.colPivHouseholderQr();
    if (qr.rank() == 2) {
      const Eigen::MatrixXd x = qr.solve(rhs);
      E = x(0, 0);
      nu = -x(0, 1);
      return;
    }
  }
  // too few points in the window: secant from the start of loading to the first point above f*peak
  for (std::size_t k = 1; k <= ip; ++k)
    if (rec[k].deviatoric_stress >= q0 + fraction * peak && rec[k].axial_strain > rec[0].axial_strain) {
      const double dx = rec[k].axial_strain - rec[0].axial_strain;
      E = (rec[k].deviatoric_stress - q0) / dx;
      nu = -(rec[k].lateral_strain - rec[0].lateral_strain) / dx;
      return;
    }
}

BiaxialSummary BiaxialTest::summarize() const {
  BiaxialSummary s;
  for (const auto& r : s_.record) {
    if (r.axial_stress > s.peak_axial_stress) s.peak_axial_stress = r.axial_stress;
    if (r.deviatoric_stress > s.peak_deviatoric_stress) {
      s.peak_deviatoric_stress = r.deviatoric_stress;
      s.strain_at_peak = r.axial_strain;
    }
  }
  fit_elastic(s_.record, tc_.modulus_fraction, tc_.modulus_window, s.youngs_modulus, s.poisson_ratio);
  s.first_bond_break_stress = std::numeric_limits<double>::quiet_NaN();
  std::vector<const CrackEvent*> load;
  for (std::size_t k = first_crack(); k < sim_.cracks.size(); ++k) {
    const auto& c = sim_.cracks[k];
    if (c.cause != CrackCause::load) continue;
    load.push_back(&c);
    if (std::isnan(s.first_bond_break_stress)) s.first_bond_break_stress = c.axial_stress;
    if (c.mode == CrackMode::tensile) ++s.tensile_cracks;
    else if (c.mode == CrackMode::shear) ++s.shear_cracks;
  }
  // the axial strain of the peak axial stress (the strain_at_peak above is the deviatoric peak's)
  double strain_peak_axial = 0, peak_axial = -1;
  for (const auto& r : s_.record)
    if (r.axial_stress > peak_axial) { peak_axial = r.axial_stress; strain_peak_axial = r.axial_strain; }
  s.crack_initiation_stress = crack_onset_stress(load, strain_peak_axial, tc_.onset_crack_fraction);
  // residual strength: the mean axial stress of the rows in the last 2e-4 of axial strain before the stop
  // (at least the last row), after the peak
  if (s_.record.size() > 1 && phase() != Phase::confining) {
    const double e_end = s_.record.back().axial_strain;
    s.strain_at_stop = e_end;
    double sum = 0;
    int n = 0;
    for (auto it = s_.record.rbegin(); it != s_.record.rend(); ++it) {
      if (it->axial_strain <= s.strain_at_peak || (n > 0 && it->axial_strain < e_end - 2e-4)) break;
      sum += it->axial_stress;
      ++n;
    }
    s.residual_stress = n ? sum / n : std::numeric_limits<double>::quiet_NaN();
  } else {
    s.residual_stress = std::numeric_limits<double>::quiet_NaN();
  }
  s.confinement_error_max = s_.confinement_error_max;
  s.confinement_error_step_max = s_.confinement_error_step_max;
  s.loading_steps = phase() == Phase::confining ? 0 : sim_.step_count - s_.loading_start_step;
  s.spatial_sorts = sim_.spatial_sorts() - s_.spatial_sorts0;
  s.confining_steps = (phase() == Phase::confining ? sim_.step_count : s_.loading_start_step) - s_.start_step;
  {
    const std::int64_t end = phase() == Phase::confining ? sim_.step_count + 1 : s_.loading_start_step;
    for (const auto& c : sim_.cracks)
      if (c.cause == CrackCause::load && c.step >= s_.start_step && c.step < end) ++s.cracks_before_loading;
  }
  s.stop_reason = s_.stop_reason;
  if (phase() == Phase::done && s.tensile_cracks + s.shear_cracks < tc_.peak_min_cracks) {
    std::ostringstream os;
    os << "only " << s.tensile_cracks + s.shear_cracks << " load-induced cracks (test.peak_min_cracks = "
       << tc_.peak_min_cracks << ") up to the stop (" << s_.stop_reason
       << "): the peak is not a failure strength (raise test.max_axial_strain, check the material)";
    s.warnings.push_back(os.str());
  }
  return s;
}

}  // namespace pcc
