// pcc_lab core: the state of a 2D bonded-particle model (structure of arrays).
// Units: m, kg, s, N (forces per thickness t are not used: t is explicit, PFC2D convention t = 1 m).
#pragma once
#include "pcc_lab/base/record.hpp"
#include <cstdint>
#include <tuple>
#include <vector>

namespace pcc {

/// Disks. Mass m = rho*pi*R^2*t, rotational inertia I = 0.5*m*R^2.
struct Particles {
  std::vector<double> x, y;      ///< centre [m]
  std::vector<double> vx, vy;    ///< velocity [m/s] (at the half step, leapfrog)
  std::vector<double> w;         ///< angular velocity [rad/s]
  std::vector<double> theta;     ///< rotation [rad]
  std::vector<double> r;         ///< radius [m]
  std::vector<double> m, I;      ///< mass [kg], inertia [kg m^2] (possibly density-scaled)
  std::vector<double> fx, fy, mz;  ///< resultant force [N] and moment [N m] of the current step
  std::vector<std::int64_t> id;  ///< stable id (survives removals)

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  void add(double px, double py, double radius, double mass, double inertia, std::int64_t pid);
  /// Keep only particles with keep[i] != 0; returns old->new index map (-1 for removed).
  std::vector<int> compact(const std::vector<char>& keep);
  /// f(array) for every per-particle array (the one list of them: reorders, memory accounting).
  template <class F>
  void for_each_array(F&& f) {
    f(x); f(y); f(vx); f(vy); f(w); f(theta); f(r); f(m); f(I); f(fx); f(fy); f(mz); f(id);
  }
  template <class F>
  void for_each_array(F&& f) const {
    f(x); f(y); f(vx); f(vy); f(w); f(theta); f(r); f(m); f(I); f(fx); f(fy); f(mz); f(id);
  }
  /// The arrays a sample file stores (/particles), in file order (record.hpp; fx, fy, mz are not stored: they
  /// are rebuilt by the next cycle).
  static auto stored() {
    using P = Particles;
    return std::make_tuple(column("id", &P::id, "-", "stable particle id"), column("x", &P::x, "m", "centre x"),
                           column("y", &P::y, "m", "centre y"), column("radius", &P::r, "m", "radius"),
                           column("vx", &P::vx, "m/s", "velocity x (half step)"),
                           column("vy", &P::vy, "m/s", "velocity y (half step)"),
                           column("omega", &P::w, "rad/s", "angular velocity"), column("theta", &P::theta, "rad", "rotation"),
                           column("mass", &P::m, "kg", "mass (density-scaled if enabled)"),
                           column("inertia", &P::I, "kg m^2", "rotational inertia"));
  }
};

enum class CrackMode : std::int32_t { none = 0, tensile = 1, shear = 2 };
enum class CrackCause : std::int32_t { load = 0, corrosion = 1 };

/// Parallel bonds (Potyondy & Cundall 2004), one entry per bonded pair, i < j.
/// Geometry (2D, thickness t): Rbar = (1 - D)*lambda*min(Ri,Rj), A = 2*Rbar*t, I = (2/3)*Rbar^3*t.
struct Bonds {
  std::vector<std::int32_t> i, j;
  std::vector<double> rbar0;     ///< intact bond radius lambda*min(Ri,Rj) [m]
  std::vector<double> damage;    ///< corrosion damage ratio D_p (paper Eq. 7-8) [-]
  std::vector<double> rbar;      ///< current radius (1 - D_p)*rbar0 [m]
  std::vector<double> area;      ///< A = 2*Rbar*t [m^2]
  std::vector<double> inertia;   ///< I = (2/3)*Rbar^3*t [m^4]
  std::vector<double> kn, ks;    ///< stiffness per area kbar_n = Ebar/(Ri+Rj), kbar_s = kbar_n/kappa [Pa/m]
  std::vector<double> fn, fs, mom;  ///< normal force (compression +) [N], shear force [N], moment [N m]
  std::vector<double> sigma_c, tau_c;  ///< tensile / shear strength [Pa]
  std::vector<std::uint8_t> intact;    ///< 1 while the bond holds
  std::vector<std::int32_t> mode;      ///< CrackMode once broken

  std::size_t size() const { return i.size(); }
  std::size_t count_intact() const;
  void add(int a, int b, double rbar_intact, double kn_area, double ks_area, double sc, double tc, double t);
  /// Recompute rbar, area, inertia from rbar0 and damage (paper Eq. 8, consistent Eq. 10).
  void update_geometry(std::size_t k, double t);
  /// f(array) for every per-bond array (the one list of them: reorders, removals, memory accounting).
  template <class F>
  void for_each_array(F&& f) {
    f(i); f(j); f(rbar0); f(damage); f(rbar); f(area); f(inertia); f(kn); f(ks); f(fn); f(fs); f(mom);
    f(sigma_c); f(tau_c); f(intact); f(mode);
  }
  template <class F>
  void for_each_array(F&& f) const {
    f(i); f(j); f(rbar0); f(damage); f(rbar); f(area); f(inertia); f(kn); f(ks); f(fn); f(fs); f(mom);
    f(sigma_c); f(tau_c); f(intact); f(mode);
  }
  /// The arrays a sample file stores (/bonds), in file order (record.hpp; area and inertia are derived from
  /// radius and the thickness, update_geometry).
  static auto stored() {
    using B = Bonds;
    return std::make_tuple(
        column("i", &B::i, "-", "first particle index (row in /particles)"), column("j", &B::j, "-", "second particle index"),
        column("radius0", &B::rbar0, "m", "intact parallel-bond radius lambda*min(Ri,Rj)"),
        column("damage", &B::damage, "-", "corrosion damage ratio D_p (paper Eq. 7)"),
        column("radius", &B::rbar, "m", "current bond radius (1-D_p)*radius0"),
        column("kn", &B::kn, "Pa/m", "normal stiffness per area kbar_n"), column("ks", &B::ks, "Pa/m", "shear stiffness per area kbar_s"),
        column("fn", &B::fn, "N", "normal force (compression +)"), column("fs", &B::fs, "N", "shear force"),
        column("moment", &B::mom, "N m", "bending moment"), column("sigma_c", &B::sigma_c, "Pa", "tensile strength"),
        column("tau_c", &B::tau_c, "Pa", "shear strength"), column("intact", &B::intact, "-", "1 intact, 0 broken"),
        column("mode", &B::mode, "-", "crack mode of a broken bond: 1 tensile, 2 shear"));
  }
};

/// One broken bond = one micro-crack.
struct CrackEvent {
  std::int64_t step = 0;
  double time = 0;            ///< [s]
  double axial_strain = 0;    ///< [-] at the break (0 outside axial loading)
  double axial_stress = 0;    ///< [Pa]
  double x = 0, y = 0;        ///< crack centre = bond contact point [m]
  double orientation = 0;     ///< crack line direction, radians from +x, in [0, pi)
  double size = 0;            ///< crack length = 2*Rbar [m]
  CrackMode mode = CrackMode::none;
  std::int64_t bond = -1;     ///< bond index
  CrackCause cause = CrackCause::load;

  /// The stored fields, in file order (record.hpp; the columns of config/schema.yaml's `cracks` table).
  static constexpr auto fields() {
    return std::make_tuple(field("step", &CrackEvent::step), field("time", &CrackEvent::time),
                           field("axial_strain", &CrackEvent::axial_strain), field("axial_stress", &CrackEvent::axial_stress),
                           field("x", &CrackEvent::x), field("y", &CrackEvent::y),
                           field("orientation", &CrackEvent::orientation), field("size", &CrackEvent::size),
                           field("mode", &CrackEvent::mode), field("bond_id", &CrackEvent::bond),
                           field("cause", &CrackEvent::cause));
  }
};

/// Rigid straight wall, axis-aligned. Particles live on the side the normal points to.
struct Wall {
  int axis = 1;              ///< 0: wall is a line x = pos; 1: a line y = pos
  double normal = 1;         ///< +1 or -1 along the axis
  double pos = 0;            ///< [m]
  double vel = 0;            ///< [m/s] along the axis
  bool active = true;
  double force = 0;          ///< normal force the particles exert on it this step [N] (compression +)
  double shear_force = 0;    ///< tangential force on it [N]
  double stiffness = 0;      ///< summed normal stiffness of its contacts this step [N/m]
  int contacts = 0;
  // candidate contacts (rebuilt with the neighbour list)
  std::vector<std::int32_t> cand;
  std::vector<double> cand_fs;  ///< shear history [N]
};

enum WallId { kBottom = 0, kTop = 1, kLeft = 2, kRight = 3 };

}  // namespace pcc
