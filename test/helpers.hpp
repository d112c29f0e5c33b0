// Shared helpers for the core tests: small hand-built systems with analytic answers.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/engine/simulation.hpp"

namespace pcc_test {

constexpr double kPi = 3.14159265358979323846;

/// Config with no damping and walls far away; one thread unless asked.
/// Analytic unit tests use Table 3's round micro parameters (E* = Ebar = 35 GPa, kn/ks = 1, strengths
/// 185 +- 45 MPa, as config/table3_pfc2d.yaml), not the calibrated defaults: their expected values are
/// written from these numbers.
inline pcc::Config quiet_config(int threads = 1) {
  pcc::Config c;
  c.material.contact_modulus = c.material.bond_modulus = 35e9;
  c.material.stiffness_ratio = c.material.bond_stiffness_ratio = 1.0;
  c.material.bond_normal_strength_mean = c.material.bond_shear_strength_mean = 185e6;
  c.material.bond_normal_strength_std = c.material.bond_shear_strength_std = 45e6;
  c.simulation.damping = 0.0;
  c.simulation.threads = threads;
  c.output.progress = false;
  return c;
}

/// Two disks of radius R on the x axis, touching (gap g), walls inactive.
/// mass_factor > 1 makes them heavy so imposed velocities stay constant over a step.
inline void two_disks(pcc::Simulation& s, double R1, double R2, double gap, double mass_factor = 1.0) {
  const double rho = s.params.density, t = s.params.thickness;
  s.particles = pcc::Particles{};
  auto add = [&](double x, double R, int id) {
    const double m = rho * kPi * R * R * t * mass_factor;
    s.particles.add(x, 0.05, R, m, 0.5 * m * R * R, id);
  };
  add(0.02, R1, 0);
  add(0.02 + R1 + R2 + gap, R2, 1);
  for (auto& w : s.walls) w.active = false;
  s.invalidate();
}

/// Parallel bond between particles 0 and 1 with material `m` (strengths given).
inline void bond_them(pcc::Simulation& s, double sigma_c, double tau_c, const pcc::MaterialConfig& m = quiet_config().material) {
  const double R1 = s.particles.r[0], R2 = s.particles.r[1];
  const double rbar = m.bond_radius_multiplier * std::fmin(R1, R2);
  const double kn = m.bond_modulus / (R1 + R2);
  s.bonds.add(0, 1, rbar, kn, kn / m.bond_stiffness_ratio, sigma_c, tau_c, s.params.thickness);
  s.invalidate();
}

/// The one error-expecting helper: `f` must throw pcc::InputError whose message contains every needle.
template <class F>
void expect_input_error(F&& f, const std::vector<std::string>& needles) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown (expected one naming: " << (needles.empty() ? "" : needles[0]) << ")";
  } catch (const pcc::InputError& e) {
    const std::string msg = e.what();
    for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
  }
}

}  // namespace pcc_test
