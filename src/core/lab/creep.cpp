// pcc_lab core: stress-corrosion creep and corrosion under load (creep.hpp).
#include "pcc_lab/lab/creep.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pcc_lab/engine/servo.hpp"
#include "pcc_lab/pcc/front.hpp"

namespace pcc {

namespace {
constexpr double kDay = 86400.0;  // [s]
constexpr double kMaxDamage = 0.99;
// a bond within this relative radius of its frozen-force failure radius is taken over it (the geometric
// approach of the step rule would otherwise never reach it)
constexpr double kAboutToFail = 1e-3;
}  // namespace

double bond_tensile_stress(double fn, double mom, double rbar, double t) {
  // P&C 2004 Eq. 6 for the 2D section 2 Rbar x t: A = 2 Rbar t, I = (2/3) Rbar^3 t, so |M| R / I = 3|M|/(2 R^2 t)
  return -fn / (2 * rbar * t) + 3 * std::abs(mom) / (2 * rbar * rbar * t);
}

double PscLaw::rate(double sigma, double sigma_c) const {
  // Potyondy 2007: d(2 Rbar)/dt = -beta1 exp(beta2 sigma / sigma_c) for sigma >= sigma_a
  if (!(beta1 > 0) || !(sigma_c > 0) || sigma < activation_ratio * sigma_c || sigma <= 0) return 0.0;
  return beta1 * rate_factor * std::exp(beta2 * std::min(sigma / sigma_c, 1.0));
}

double psc_rate_factor(const Config& cfg) {
  const CorrosionKinetics k = kinetics_from_config(cfg);
  if (k.solution == "air") return cfg.creep.air_rate_factor;
  return std::max(k.b2, 0.0) / kinetics_for("distilled_water").b2;
}

PscLaw psc_law(const Config& cfg) {
  PscLaw l;
  l.beta1 = cfg.creep.beta1;
  l.beta2 = cfg.creep.beta2;
  l.activation_ratio = cfg.creep.activation_ratio;
  l.rate_factor = psc_rate_factor(cfg);
  return l;
}

double psc_failure_ratio(double fn, double mom, double rbar, double t, double sigma_c) {
  // sigma(beta) = -Fn/(2 beta R t) + 3|M|/(2 beta^2 R^2 t) = sigma_c, times beta^2
  const double p = fn / (2 * rbar * t), q = 3 * std::abs(mom) / (2 * rbar * rbar * t);
  const double disc = p * p + 4 * sigma_c * q;
  double b = disc > 0 ? (-p + std::sqrt(disc)) / (2 * sigma_c) : 0.0;
  if (q == 0 && p < 0) b = -p / sigma_c;  // pure tension
  return std::min(1.0, std::max(0.01, b));
}

double psc_time_to_failure(const PscLaw& law, double F, double R0, double t, double sigma_c) {
  const double Rf = F / (2 * t * sigma_c);  // the radius at which sigma = F/(2 R t) reaches sigma_c
  if (R0 <= Rf) return 0.0;
  if (F / (2 * R0 * t) < law.activation_ratio * sigma_c || !(law.beta1 > 0)) return std::numeric_limits<double>::infinity();
  const double a = law.beta2 * Rf;  // beta2 sigma / sigma_c = a / R
  // integral of exp(-a/R) dR = R exp(-a/R) - a E1(a/R); E1(x) = -Ei(-x)
  auto G = [a](double R) { return R * std::exp(-a / R) + a * std::expint(-a / R); };
  return 2.0 / (law.beta1 * law.rate_factor) * (G(R0) - G(Rf));
}

double psc_step_length(const Bonds& B, double t, const PscLaw& law, double step_fraction, double max_damage_step) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < B.size(); ++k) {
    if (!B.intact[k]) continue;
    const double R = B.rbar[k];
    const double g = law.rate(bond_tensile_stress(B.fn[k], B.mom[k], R, t), B.sigma_c[k]);
    if (!(g > 0)) continue;
    // psc.fis's estimate: at frozen force the bond fails when its radius is beta R; it takes 2R(1-beta)/gamma
    const double beta = psc_failure_ratio(B.fn[k], B.mom[k], R, t, B.sigma_c[k]);
    if (1 - beta < kAboutToFail) continue;  // psc_advance takes it over its strength in this step
    best = std::min(best, step_fraction * 2 * R * (1 - beta) / g);
    best = std::min(best, max_damage_step * 2 * B.rbar0[k] / g);  // at most max_damage_step of damage
  }
  return std::isfinite(best) ? best : 0.0;
}

double psc_advance(const Bonds& B, double t, const PscLaw& law, double dt, std::vector<double>& dsc) {
  dsc.resize(B.size(), 0.0);
  double largest = 0;
  for (std::size_t k = 0; k < B.size(); ++k) {
    if (!B.intact[k]) continue;
    const double R = B.rbar[k], sc = B.sigma_c[k];
    const double g0 = law.rate(bond_tensile_stress(B.fn[k], B.mom[k], R, t), sc);
    if (!(g0 > 0)) continue;
    const double beta = psc_failure_ratio(B.fn[k], B.mom[k], R, t, sc);
    if (1 - beta < kAboutToFail) {  // over its strength: the next cycle's check breaks it
      const double dD = std::min((R - (1 - kAboutToFail) * beta * R) / B.rbar0[k], kMaxDamage - (1 - R / B.rbar0[k]));
      dsc[k] += std::max(dD, 0.0);
      largest = std::max(largest, dD);
      continue;
    }
    // Heun at frozen force and moment: the rate at the predicted radius (the load the section carries stays)
    const double R1 = std::max(R - 0.5 * g0 * dt, 0.01 * B.rbar0[k]);
    const double g1 = law.rate(bond_tensile_stress(B.fn[k], B.mom[k], R1, t), sc);
    const double dR = 0.25 * (g0 + std::max(g1, g0)) * dt;  // d(2R) = gamma dt
    const double dD = dR / B.rbar0[k];
    dsc[k] += dD;
    largest = std::max(largest, dD);
  }
  return largest;
}

// ------------------------------------------------------------------------------------------ the held load

HeldLoadTest::HeldLoadTest(Simulation& sim, const Config& cfg, const HeldLoad& load)
    : sim_(sim), cfg_(cfg), load_(load), law_(psc_law(cfg)), kin_(kinetics_from_config(cfg)),
      rule_(bond_force_rule(cfg.corrosion.bond_force)) {
  if (!load.stress_corrosion) law_.beta1 = 0;
  if (!(load.axial_stress >= load.confining_stress))
    throw InputError("held load: the axial stress must be at least the confining stress");
  dsc_.assign(sim.bonds.size(), 0.0);
  chem_ = sim.bonds.damage;  // the damage the sample came with
  vmax_ = cfg.test.axial_strain_rate * sim.height() / 2;  // the test's platen speed
  cracks0_ = static_cast<std::int64_t>(sim.cracks.size());
  sim_.bond_holders.push_back(this);
}

HeldLoadTest::~HeldLoadTest() {
  auto& h = sim_.bond_holders;
  h.erase(std::remove(h.begin(), h.end(), static_cast<BondHolder*>(this)), h.end());
}

void HeldLoadTest::bonds_reordered(const std::vector<std::size_t>& order) {
  for (std::vector<double>* v : {&dsc_, &chem_}) {
    if (v->size() != order.size())
      throw std::logic_error("HeldLoadTest: per-bond arrays of " + std::to_string(v->size()) + " bonds, the sample has " +
                             std::to_string(order.size()));
    std::vector<double> g(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) g[k] = (*v)[order[k]];
    v->swap(g);
  }
}

std::string HeldLoadTest::name() const {
  switch (phase_) {
    case Phase::confining: return "confining";
    case Phase::ramping: return "ramping";
    case Phase::holding: return "creeping";
    default: return "done";
  }
}

double HeldLoadTest::ratio() const {
  // PFC's solve ratio: the largest unbalanced force over the largest contact force
  const auto& P = sim_.particles;
  double fu = 0, fc = 0;
  for (std::size_t p = 0; p < P.size(); ++p)
    if (std::isfinite(P.m[p])) fu = std::max(fu, P.fx[p] * P.fx[p] + P.fy[p] * P.fy[p]);
  for (std::size_t k = 0; k < sim_.bonds.size(); ++k)
    if (sim_.bonds.intact[k]) fc = std::max(fc, std::abs(sim_.bonds.fn[k]));
  for (double f : sim_.pairs.fn) fc = std::max(fc, std::abs(f));
  return fc > 0 ? std::sqrt(fu) / fc : 0.0;
}

void HeldLoadTest::pre_cycle(Simulation& sim) {
  const double lateral = load_.confining_stress;
  const double axial = phase_ == Phase::confining ? lateral : load_.axial_stress;
  servo_walls(sim, axial, lateral);
  if (phase_ == Phase::ramping)  // the platens approach the held stress at most at the test's speed
    for (int w : {kBottom, kTop}) sim.walls[w].vel = std::max(-vmax_, std::min(vmax_, sim.walls[w].vel));
}

void HeldLoadTest::take_sample() {
  CreepSample s;
  s.step = sim_.step_count;
  s.days = days_;
  s.axial_strain = (H0_ - sim_.height()) / H0_;
  s.creep_strain = s.axial_strain - hold_strain_;
  s.lateral_strain = (W0_ - sim_.width()) / W0_;
  s.axial_stress = sim_.axial_stress();
  s.lateral_stress = sim_.lateral_stress();
  double sum = 0;
  for (double d : sim_.bonds.damage) sum += d;
  s.mean_damage = sim_.bonds.size() ? sum / sim_.bonds.size() : 0.0;
  s.broken_bonds = static_cast<std::int64_t>(sim_.cracks.size()) - cracks0_;
  s.chemical_step = steps_;
  s.equilibrium_cycles = eq_cycles_;
  record_.push_back(s);
}

void HeldLoadTest::finish(const std::string& why, bool failed) {
  stop_reason_ = why;
  failed_ = failed;
  if (failed) ttf_ = days_;
  phase_ = Phase::done;
  milestone_ = true;
  for (auto& w : sim_.walls) w.vel = 0;
}

void HeldLoadTest::chemical_step() {
  auto& B = sim_.bonds;
  const double t = sim_.params.thickness;
  const double left = (load_.max_days - days_) * kDay;
  // the step: PSC's (a fraction of the smallest time to failure) and the bath's (max_damage_step of Eq. 9)
  double dt = law_.beta1 > 0 ? psc_step_length(B, t, law_, cfg_.creep.step_fraction, cfg_.creep.max_damage_step) : 0.0;
  const bool bath = kin_.solution != "air" && days_ < kin_.vertex();
  if (bath) {
    const double lam = front_ ? front_->fit().rate_factor : 1.0;
    const double rate = lam * std::max(2 * kin_.b1 * days_ + kin_.b2, 1e-12) / kDay;  // dD_p/dt of Eq. 9 [1/s]
    const double dc = cfg_.creep.max_damage_step / rate;
    dt = dt > 0 ? std::min(dt, dc) : dc;
  }
  if (!(dt > 0)) return finish("nothing corrodes: no bond at or above the activation stress, and no bath", false);
  dt = std::min(dt, left);
  const std::vector<double> dsc_before = dsc_;
  psc_advance(B, t, law_, dt, dsc_);
  days_ += dt / kDay;
  ++steps_;
  if (bath || kin_.solution != "air") {
    if (cfg_.corrosion.model == "front") {
      if (!front_)
        front_ = std::make_unique<FrontModel>(cfg_, sim_.walls[kLeft].pos, sim_.walls[kBottom].pos, sim_.width(), sim_.height());
      front_->advance_to(days_);
    }
    const auto& P = sim_.particles;
    for (std::size_t k = 0; k < B.size(); ++k) {
      const double d = front_ ? front_->damage_at(0.5 * (P.x[B.i[k]] + P.x[B.j[k]]), 0.5 * (P.y[B.i[k]] + P.y[B.j[k]]))
                              : kin_.damage(days_);
      chem_[k] = std::max(chem_[k], d);
    }
    // the bath's damage with the corrosion's force rule (corrosion.bond_force), as in the immersion
    apply_bond_damage(sim_, [&](std::size_t k) { return std::min(kMaxDamage, chem_[k] + dsc_before[k]); }, rule_);
  }
  // PSC's radius loss under the load the bond carries: its force and moment stay (creep.bond_force keep, the
  // frozen force of the closed form) or follow the section (scale)
  if (law_.beta1 > 0)
    apply_bond_damage(sim_, [&](std::size_t k) { return std::min(kMaxDamage, chem_[k] + dsc_[k]); },
                      bond_force_rule(cfg_.creep.bond_force));
}

void HeldLoadTest::end_of_cycle(Simulation&) {
  milestone_ = false;
  ++cycles_;
  ++eq_cycles_;
  if (eq_cycles_ < 10 || eq_cycles_ % 10 != 0) {
    if (phase_ == Phase::holding && eq_cycles_ > cfg_.creep.max_equilibrium_cycles) {
      take_sample();
      finish("equilibrium not regained within creep.max_equilibrium_cycles: the sample fails (tertiary creep)", true);
    }
    return;
  }
  const double tol = cfg_.creep.equilibrium_ratio;
  const double s3 = load_.confining_stress, sa = sim_.axial_stress();
  const double scale = std::max(s3, 1e6);
  const bool lateral_ok = std::abs(sim_.lateral_stress() - s3) <= cfg_.test.confine_tolerance * scale;
  if (phase_ == Phase::confining) {
    if (lateral_ok && std::abs(sa - s3) <= cfg_.test.confine_tolerance * scale && ratio() <= 10 * tol) {
      phase_ = Phase::ramping;
      H0_ = sim_.height();
      W0_ = sim_.width();
      eq_cycles_ = 0;
      milestone_ = true;
    } else if (eq_cycles_ > cfg_.test.confine_max_steps) {
      throw InputError("held load: the confinement was not reached within test.confine_max_steps");
    }
    return;
  }
  const bool axial_ok = std::abs(sa - load_.axial_stress) <= 0.005 * std::max(load_.axial_stress, 1e6);
  if (phase_ == Phase::ramping) {
    // the platens approach at the test's speed: the equilibrium limit counts from the first arrival; a
    // stress that falls well below its maximum on the way is a failure under the rising load
    ramp_max_ = std::max(ramp_max_, sa);
    if (axial_ok && !arrived_) {
      arrived_ = true;
      eq_cycles_ = 10;
    }
    if ((!arrived_ && sa < 0.8 * ramp_max_ && ramp_max_ > 0.5 * load_.axial_stress) || (arrived_ && eq_cycles_ > cfg_.creep.max_equilibrium_cycles) ||
        (!arrived_ && (H0_ - sim_.height()) / H0_ > cfg_.test.max_axial_strain))
      return finish("failed while the load was applied (the held stress exceeds the strength)", true);
  }
  if (!(axial_ok && lateral_ok && ratio() <= tol)) {
    if (phase_ == Phase::holding && eq_cycles_ > cfg_.creep.max_equilibrium_cycles) {
      take_sample();
      finish("equilibrium not regained within creep.max_equilibrium_cycles: the sample fails (tertiary creep)", true);
    }
    return;
  }
  // equilibrium
  if (phase_ == Phase::ramping) {
    phase_ = Phase::holding;
    hold_strain_ = (H0_ - sim_.height()) / H0_;
    cracks0_ = static_cast<std::int64_t>(sim_.cracks.size());
  }
  take_sample();
  milestone_ = true;
  eq_cycles_ = 0;
  if (record_.back().creep_strain > cfg_.creep.failure_strain) return finish("creep strain beyond creep.failure_strain", true);
  if (days_ >= load_.max_days * (1 - 1e-12)) return finish("held for the whole time (creep.max_days or corrosion.days)", false);
  if (steps_ >= cfg_.creep.max_steps) return finish("creep.max_steps chemical steps", false);
  chemical_step();
}

double HeldLoadTest::fraction() const { return phase_ == Phase::holding ? std::min(1.0, days_ / load_.max_days) : 0.0; }

std::string HeldLoadTest::detail() const {
  std::ostringstream os;
  if (record_.empty()) os << name();
  else
    os << "day " << days_ << ", creep strain " << record_.back().creep_strain << ", " << record_.back().broken_bonds
       << " bonds broken, step " << steps_;
  return os.str();
}

CreepSummary HeldLoadTest::summarize() const {
  CreepSummary s;
  s.confining_stress = load_.confining_stress;
  s.axial_stress = load_.axial_stress;
  s.failed = failed_;
  s.time_to_failure_days = ttf_;
  s.days = days_;
  s.stop_reason = stop_reason_;
  s.chemical_steps = steps_;
  s.cycles = cycles_;
  if (!record_.empty()) {
    s.broken_bonds = record_.back().broken_bonds;
    s.creep_strain = record_.back().creep_strain;
  }
  // the creep stages from the strain rate between samples three apart (smooths the step-to-step scatter)
  std::vector<double> rate, at;
  for (std::size_t i = 3; i < record_.size(); ++i) {
    const double dd = record_[i].days - record_[i - 3].days;
    if (dd <= 0) continue;
    rate.push_back((record_[i].creep_strain - record_[i - 3].creep_strain) / dd);
    at.push_back(0.5 * (record_[i].days + record_[i - 3].days));
  }
  if (rate.size() >= 3) {
    double mn = std::numeric_limits<double>::infinity();
    for (double r : rate)
      if (r > 0) mn = std::min(mn, r);
    if (std::isfinite(mn)) {
      s.min_creep_rate = mn;
      for (std::size_t i = 0; i < rate.size(); ++i)
        if (rate[i] <= 2 * mn) {
          s.primary_end_days = at[i];
          break;
        }
      for (std::size_t i = rate.size(); i-- > 0;)
        if (rate[i] <= 2 * mn) {
          s.tertiary_start_days = at[i];
          break;
        }
    }
  }
  return s;
}

CreepSummary run_held_load(Simulation& sim, const Config& cfg, const HeldLoad& load, std::vector<CreepSample>* record,
                           const RunControl& ctl) {
  HeldLoadTest fix(sim, cfg, load);
  const CrackCause saved = sim.context_cause;
  sim.context_cause = load.stress_corrosion ? CrackCause::load : CrackCause::corrosion;
  try {
    run_fix(sim, fix, ctl);
  } catch (...) {
    sim.context_cause = saved;
    throw;
  }
  sim.context_cause = saved;
  if (record) *record = fix.record();
  return fix.summarize();
}

}  // namespace pcc
