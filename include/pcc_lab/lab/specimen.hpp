// pcc_lab core: the specimens and boundary conditions of the rock lab's test types (docs/model.md "Test
// types"): the Brazilian disc carved from a square genesis, the rigid grips of the direct tension test, and
// the measurement-circle stress average that checks them against elasticity. SI units.
#pragma once
#include <cstddef>
#include <string>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/engine/simulation.hpp"

namespace pcc {

/// The test types (test.type).
enum class TestType { biaxial, ucs, brazilian, direct_tension };
TestType test_type(const std::string& name);  ///< throws InputError naming test.type
std::string test_type_name(TestType t);
/// The specimen a test type needs (sample.shape): disc for brazilian, rectangle otherwise.
std::string specimen_shape(TestType t);

/// Carve the Brazilian disc of diameter D [m] out of the square sample it was generated as: the particles
/// whose disk is not wholly inside the circle of diameter D about the box centre, or beyond the two flats
/// |y - y_c| = R cos(alpha) where the platens load it (loading_angle = 2 alpha [rad], sample.loading_angle;
/// the flattened Brazilian disc of Wang et al. 2004), are removed with their bonds (PFC's carving of a
/// specimen from a packed block), then the grains left with fewer than two intact bonds (loose on the rim);
/// the lateral walls are retired, and the platens are brought to touch the disc. Returns the particles
/// removed.
std::size_t carve_disc(Simulation& sim, double diameter, double loading_angle = 0);
/// The Brazilian disc's centre stress for a load spread over the arcs 2 alpha (Hondros 1959, radial
/// pressure): sigma_t = k 2P/(pi D t) with k = sin(2 alpha)/alpha - 1 (1 for a point load; 0.959 at 20 deg).
double brazilian_arc_factor(double loading_angle);

/// Make the direct tension grips: every particle whose centre lies within fraction x H of a platen becomes
/// rigid (infinite mass and inertia: the engine then moves it at its prescribed velocity, unchanged by
/// forces) and moves away from the sample's middle at `speed` [m/s] (the top grip up, the bottom grip
/// down); all walls are retired. Returns the number of grip particles.
std::size_t make_grips(Simulation& sim, double fraction, double speed);
/// The tensile force the sample carries between its grips [N] (tension +): the mean of the two grips'
/// resultants, which the sample's bonds and contacts exert on them (grip-grip links cancel in each sum).
double grip_force(const Simulation& sim);
/// True for a rigid (grip) particle.
inline bool rigid_particle(const Simulation& sim, std::size_t k) { return !(sim.particles.m[k] < 1e300); }

/// Mean stress over a measurement circle (Potyondy & Cundall 2004, measurement circles; the particle stress
/// of Christoffersen et al. 1981): sigma = -(1 - n)/sum(V_p) x sum over the particles p whose centre lies
/// in the circle of sum over their links c of (x_c - x_p) (x) F_c, with F_c the force of link c on p; with
/// 1 - n = sum(V_p)/(pi rho^2 t) this is the sum over the circle's volume pi rho^2 t. Compression positive,
/// [Pa]. Links: contacts in force and intact parallel bonds (their force; the bond moment adds none).
struct AveragedStress {
  double xx = 0, yy = 0, xy = 0;  ///< [Pa], compression +
  std::size_t particles = 0;      ///< particles whose centre lies in the circle
};
AveragedStress average_stress(const Simulation& sim, double cx, double cy, double radius);

}  // namespace pcc
