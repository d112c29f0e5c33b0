// pcc_lab core: the force laws, as small inline kernels shared by the engine loops and the tests.
//
// Sign conventions (2D, per pair i < j): n = (x_j - x_i)/d points from i to j, t = (-n_y, n_x).
// Relative motion of j with respect to i at the contact point: vn = v_rel . n (separation +),
// vs = v_rel . t, dw = w_j - w_i. Normal forces are compression-positive; the force on j is
// F_j = Fn*n + Fs*t, the force on i is -F_j; the shear force gives the torque -R'_k*Fs on both
// particles (R'_k = distance from centre k to the contact point); a bond moment M acts as +M on j and
// -M on i.
#pragma once
#include <cmath>

#include "pcc_lab/model.hpp"

namespace pcc {

/// Kinematics of a pair at its contact point (the middle of the overlap or of the gap).
struct PairKinematics {
  double nx, ny;   ///< unit normal i -> j
  double d;        ///< centre distance [m]
  double overlap;  ///< Ri + Rj - d [m] (negative: gap)
  double ri, rj;   ///< lever arms R - overlap/2 [m]
  double vn, vs;   ///< relative normal / tangential velocity of j w.r.t. i [m/s]
  double dw;       ///< w_j - w_i [rad/s]
};

inline PairKinematics pair_kinematics(double dx, double dy, double d, double Ri, double Rj, double dvx,
                                      double dvy, double wi, double wj) {
  PairKinematics k;
  const double inv = 1.0 / d;
  k.nx = dx * inv;
  k.ny = dy * inv;
  k.d = d;
  k.overlap = Ri + Rj - d;
  k.ri = Ri - 0.5 * k.overlap;
  k.rj = Rj - 0.5 * k.overlap;
  k.vn = dvx * k.nx + dvy * k.ny;
  // tangential velocity of j's contact point minus i's: (v_j - v_i).t - w_j*R'_j - w_i*R'_i
  k.vs = -dvx * k.ny + dvy * k.nx - wj * k.rj - wi * k.ri;
  k.dw = wj - wi;
  return k;
}

/// Linear contact stiffnesses by the deformability method (PFC2D):
/// kn = A*E*/L, A = 2*min(Ri,Rj)*t, L = Ri + Rj; ks = kn/kappa.  [N/m]
inline double contact_kn(double Ri, double Rj, double t, double Estar) {
  return 2.0 * std::fmin(Ri, Rj) * t * Estar / (Ri + Rj);
}
/// Ball-wall: L = R, A = 2*R*t  ->  kn = 2*t*E_w.  [N/m]
inline double wall_kn(double t, double Ewall) { return 2.0 * t * Ewall; }

/// Linear contact with Coulomb friction and no tension.
/// Normal force is total: Fn = kn*overlap (>= 0). Shear force is incremental:
/// Fs <- Fs - ks*vs*dt, then |Fs| <= mu*Fn (slip). Out of contact, Fn = Fs = 0.
/// Returns true while in contact.
inline bool linear_contact(double overlap, double vs, double dt, double kn, double ks, double mu, double& fn,
                           double& fs) {
  if (overlap <= 0.0) {
    fn = 0.0;
    fs = 0.0;
    return false;
  }
  fn = kn * overlap;
  fs -= ks * vs * dt;
  const double fmax = mu * fn;
  if (std::fabs(fs) > fmax) fs = std::copysign(fmax, fs);
  return true;
}

/// Parallel bond, Potyondy & Cundall (2004) Eq. 3-5 in 2D (incremental update in the local frame):
///   dFn = -kbar_n*A*dUn, dFs = -kbar_s*A*dUs, dM = -kbar_n*I*dtheta,
///   dUn = vn*dt, dUs = vs*dt, dtheta = (w_j - w_i)*dt.
/// Breakage (P&C 2004 Eq. 6): sigma_max = -Fn/A + |M|*Rbar/I >= sigma_c -> tensile crack;
/// otherwise tau_max = |Fs|/A >= tau_c -> shear crack. Units: Pa/m, m^2, m^4, m, Pa.
/// Returns the crack mode (none while the bond holds). The caller zeroes a broken bond's forces.
/// Bond stresses of P&C 2004 Eq. 6: sigma_max = -Fn/A + |M|*Rbar/I (tension +), tau_max = |Fs|/A [Pa].
inline void bond_stresses(double fn, double fs, double mom, double area, double inertia, double rbar,
                          double& sigma_max, double& tau_max) {
  sigma_max = -fn / area + std::fabs(mom) * rbar / inertia;
  tau_max = std::fabs(fs) / area;
}

inline CrackMode parallel_bond(double vn, double vs, double dw, double dt, double kn, double ks, double area,
                               double inertia, double rbar, double sigma_c, double tau_c, double& fn,
                               double& fs, double& mom) {
  fn -= kn * area * vn * dt;
  fs -= ks * area * vs * dt;
  mom -= kn * inertia * dw * dt;
  double sigma_max, tau_max;
  bond_stresses(fn, fs, mom, area, inertia, rbar, sigma_max, tau_max);
  if (sigma_max >= sigma_c) return CrackMode::tensile;
  if (tau_max >= tau_c) return CrackMode::shear;
  return CrackMode::none;
}

/// Cundall local (non-viscous) damping: F_d = -alpha*|F|*sign(v), per component.
inline double local_damping(double f, double v, double alpha) {
  const double sgn = static_cast<double>((v > 0) - (v < 0));  // branch-free sign(v)
  return f - alpha * std::fabs(f) * sgn;
}

}  // namespace pcc
