// pcc_lab core: the wall servo (Potyondy & Cundall 2004 Sec. 3.1, PFC's numerical servo). Not a stage of
// the cycle: the fixes that hold a stress (genesis, confinement, corrosion under load, the tests' lateral
// walls) call it from their pre_cycle hook (fix.hpp) to set the wall velocities of the coming cycle.
#pragma once
#include "pcc_lab/engine/simulation.hpp"

namespace pcc {

/// Velocity [m/s] that drives wall w toward the target normal force [N]: v = G*(F_target - F),
/// G = alpha_s/(K_wall*dt) (alpha_s: test.servo_gain; K_wall: the wall's summed contact stiffness), limited
/// to vmax (> 0), else test.servo_max_velocity (0: 0.5 m/s).
double servo_velocity(const Simulation& sim, int w, double target_force, double vmax = -1);
/// Set the velocities of all four walls so they hold the given axial (platens) and lateral stresses [Pa].
void servo_walls(Simulation& sim, double axial_stress, double lateral_stress, double vmax = -1);

}  // namespace pcc
