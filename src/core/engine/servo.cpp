// pcc_lab core: the wall servo (servo.hpp; Potyondy & Cundall 2004 Sec. 3.1).
#include "pcc_lab/engine/servo.hpp"

#include <algorithm>

#include "pcc_lab/engine/contact_law.hpp"

namespace pcc {

void servo_walls(Simulation& sim, double axial_stress, double lateral_stress, double vmax) {
  const double t = sim.params.thickness;
  const double fa = axial_stress * sim.width() * t, fl = lateral_stress * sim.height() * t;  // [N]
  sim.walls[kBottom].vel = servo_velocity(sim, kBottom, fa, vmax);
  sim.walls[kTop].vel = servo_velocity(sim, kTop, fa, vmax);
  sim.walls[kLeft].vel = servo_velocity(sim, kLeft, fl, vmax);
  sim.walls[kRight].vel = servo_velocity(sim, kRight, fl, vmax);
  for (auto& w : sim.walls)
    if (!w.active) w.vel = 0;  // a retired wall (the Brazilian disc's sides) stays where it is
}

double servo_velocity(const Simulation& sim, int w, double target_force, double vmax_in) {
  const EngineParams& p = sim.params;
  const Wall& wl = sim.walls[w];
  const double K = wl.stiffness > 0 ? wl.stiffness : wall_kn(p.thickness, p.wall_modulus);  // [N/m]
  const double G = p.servo_gain / (K * sim.dt);  // [m/(N s)]
  // positive error (too little force) moves the wall into the sample, along its normal
  double v = wl.normal * G * (target_force - wl.force);
  // default limit (confinement, corrosion, relaxation): test.servo_max_velocity, 0.5 m/s when automatic
  // (the loading's lateral servo passes its own, rate-proportional limit: BiaxialTest::lateral_vmax)
  const double vmax = vmax_in > 0 ? vmax_in : (p.servo_max_velocity > 0 ? p.servo_max_velocity : 0.5);
  return std::max(-vmax, std::min(vmax, v));
}

}  // namespace pcc
