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

#include "pcc_lab/engine/model.hpp"

// The engine compiles these kernels into one translation unit per instruction set (src/core/engine/backend_*.cpp).
// An inline namespace named after the instruction set keeps each copy apart (no copy compiled for AVX-512
// can stand in for the baseline one at link time); callers write pcc::linear_contact as usual.
#if defined(__AVX512F__)
#define PCC_ISA_NAMESPACE isa_avx512
#elif defined(__AVX2__)
#define PCC_ISA_NAMESPACE isa_avx2
#else
#define PCC_ISA_NAMESPACE isa_base
#endif

namespace pcc {
inline namespace PCC_ISA_NAMESPACE {

// Every law below is written once, as a template over the value type V: `double` (one pair: the scalar
// engine backend, the tests, the walls) or a SIMD pack of pairs (the V4 and V8 packs of src/core/engine/backend_avx2.cpp and backend_avx512.cpp: the AVX2 and
// AVX-512 backends). V needs + - * / and unary -, and the free functions vabs, vsqrt, vmax, vcopysign,
// vgt, vge, vle and vselect (below for double; beside each pack type for the packs). The templates use
// no fused multiply-add and fix the order of every operation, so each backend does the same IEEE
// arithmetic lane by lane: the backends agree bit for bit (test Backends.* in test_engine.cpp).

inline double vabs(double a) { return std::fabs(a); }
inline double vsqrt(double a) { return std::sqrt(a); }
inline double vmax(double a, double b) { return a > b ? a : b; }  // the semantics of maxpd: a > b ? a : b
inline double vcopysign(double mag, double sgn) { return std::copysign(mag, sgn); }
inline bool vgt(double a, double b) { return a > b; }
inline bool vge(double a, double b) { return a >= b; }
inline bool vle(double a, double b) { return a <= b; }
inline double vselect(bool m, double a, double b) { return m ? a : b; }

/// Kinematics of a pair at its contact point (the middle of the overlap or of the gap).
template <class V>
struct PairKinematicsT {
  V nx, ny;   ///< unit normal i -> j
  V d;        ///< centre distance [m]
  V overlap;  ///< Ri + Rj - d [m] (negative: gap)
  V ri, rj;   ///< lever arms R - overlap/2 [m]
  V vn, vs;   ///< relative normal / tangential velocity of j w.r.t. i [m/s]
  V dw;       ///< w_j - w_i [rad/s]
};
using PairKinematics = PairKinematicsT<double>;

/// Squared centre distance of a pair with centre offset (dx, dy) = x_j - x_i [m^2].
template <class V>
inline V pair_distance2(V dx, V dy) {
  return dx * dx + dy * dy;
}
/// Centre distance from its square, kept away from 0 (coincident centres) [m].
template <class V>
inline V pair_distance(V d2) {
  return vsqrt(vmax(d2, V(1e-300)));
}

template <class V>
inline PairKinematicsT<V> pair_kinematics(V dx, V dy, V d, V Ri, V Rj, V dvx, V dvy, V wi, V wj) {
  PairKinematicsT<V> k;
  const V inv = V(1.0) / d;
  k.nx = dx * inv;
  k.ny = dy * inv;
  k.d = d;
  k.overlap = Ri + Rj - d;
  k.ri = Ri - V(0.5) * k.overlap;
  k.rj = Rj - V(0.5) * k.overlap;
  k.vn = dvx * k.nx + dvy * k.ny;
  // tangential velocity of j's contact point minus i's: (v_j - v_i).t - w_j*R'_j - w_i*R'_i
  k.vs = -dvx * k.ny + dvy * k.nx - wj * k.rj - wi * k.ri;
  k.dw = wj - wi;
  return k;
}
inline PairKinematics pair_kinematics(double dx, double dy, double d, double Ri, double Rj, double dvx,
                                      double dvy, double wi, double wj) {
  return pair_kinematics<double>(dx, dy, d, Ri, Rj, dvx, dvy, wi, wj);
}

/// Linear contact stiffnesses by the deformability method (PFC2D):
/// kn = A*E*/L, A = 2*min(Ri,Rj)*t, L = Ri + Rj; ks = kn/kappa.  [N/m]
inline double contact_kn(double Ri, double Rj, double t, double Estar) {
  return 2.0 * std::fmin(Ri, Rj) * t * Estar / (Ri + Rj);
}
/// Ball-wall: L = R, A = 2*R*t  ->  kn = 2*t*E_w.  [N/m]
inline double wall_kn(double t, double Ewall) { return 2.0 * t * Ewall; }

/// A contact is active while the overlap is positive (no tension): !(overlap <= 0).
template <class V>
inline auto in_contact(V overlap) {
  return !vle(overlap, V(0.0));
}

/// Linear contact with Coulomb friction and no tension (PFC2D linear model), for the lanes in contact
/// (`on`, from in_contact). Normal force is total: Fn = kn*overlap [N]. Shear force is incremental:
/// Fs <- Fs - ks*vs*dt, then |Fs| <= mu*Fn (slip) [N]. Lanes out of contact get Fn = Fs = 0.
template <class V, class M>
inline void linear_contact_law(M on, V overlap, V vs, V dt, V kn, V ks, V mu, V& fn, V& fs) {
  fn = vselect(on, kn * overlap, V(0.0));
  V s = fs - ks * vs * dt;
  const V fmax = mu * fn;
  s = vselect(vgt(vabs(s), fmax), vcopysign(fmax, s), s);
  fs = vselect(on, s, V(0.0));
}
/// One pair: returns true while in contact.
inline bool linear_contact(double overlap, double vs, double dt, double kn, double ks, double mu, double& fn,
                           double& fs) {
  const bool on = in_contact(overlap);
  linear_contact_law(on, overlap, vs, dt, kn, ks, mu, fn, fs);
  return on;
}

/// Parallel bond, Potyondy & Cundall (2004) Eq. 3-5 in 2D (incremental update in the local frame):
///   dFn = -kbar_n*A*dUn, dFs = -kbar_s*A*dUs, dM = -kbar_n*I*dtheta,
///   dUn = vn*dt, dUs = vs*dt, dtheta = (w_j - w_i)*dt,
/// with the per-bond products knA = kbar_n*A [N/m], ksA = kbar_s*A [N/m], knI = kbar_n*I [N m/rad].
template <class V>
inline void parallel_bond_increment(V vn, V vs, V dw, V dt, V knA, V ksA, V knI, V& fn, V& fs, V& mom) {
  fn = fn - knA * vn * dt;
  fs = fs - ksA * vs * dt;
  mom = mom - knI * dw * dt;
}
/// Bond stresses of P&C 2004 Eq. 6: sigma_max = -Fn/A + |M|*Rbar/I (tension +), tau_max = |Fs|/A [Pa],
/// with the per-bond constants inv_area = 1/A [1/m^2] and r_over_I = Rbar/I [1/m^3].
template <class V>
inline void bond_stresses_law(V fn, V fs, V mom, V inv_area, V r_over_I, V& sigma_max, V& tau_max) {
  sigma_max = -fn * inv_area + vabs(mom) * r_over_I;
  tau_max = vabs(fs) * inv_area;
}
/// Breakage (P&C 2004 Eq. 6): sigma_max >= sigma_c -> tensile crack; otherwise tau_max >= tau_c -> shear.
template <class V>
inline auto bond_breaks_tensile(V sigma_max, V sigma_c) {
  return vge(sigma_max, sigma_c);
}
template <class V>
inline auto bond_breaks_shear(V tau_max, V tau_c) {
  return vge(tau_max, tau_c);
}

/// Bond stresses from A, I and Rbar (the whole-bond form, for reports and genesis) [Pa].
inline void bond_stresses(double fn, double fs, double mom, double area, double inertia, double rbar,
                          double& sigma_max, double& tau_max) {
  bond_stresses_law(fn, fs, mom, 1.0 / area, rbar / inertia, sigma_max, tau_max);
}

/// One parallel bond: increment (Eq. 3-5), stresses and breakage (Eq. 6). Units: Pa/m, m^2, m^4, m, Pa.
/// Returns the crack mode (none while the bond holds). The caller zeroes a broken bond's forces.
inline CrackMode parallel_bond(double vn, double vs, double dw, double dt, double kn, double ks, double area,
                               double inertia, double rbar, double sigma_c, double tau_c, double& fn,
                               double& fs, double& mom) {
  parallel_bond_increment(vn, vs, dw, dt, kn * area, ks * area, kn * inertia, fn, fs, mom);
  double sigma_max, tau_max;
  bond_stresses_law(fn, fs, mom, 1.0 / area, rbar / inertia, sigma_max, tau_max);
  if (bond_breaks_tensile(sigma_max, sigma_c)) return CrackMode::tensile;
  if (bond_breaks_shear(tau_max, tau_c)) return CrackMode::shear;
  return CrackMode::none;
}

/// Resultant of one link (a contact, with its parallel bond where bonded): total normal force fn, shear
/// force fs [N] and bond moment mom [N m] act on j as F = fn*n + fs*t (fx, fy) with the moment
/// mb = M - R'_j*Fs; on i as -F with the moment -ma, ma = R'_i*Fs + M.
template <class V>
inline void link_resultant(V fn, V fs, V mom, const PairKinematicsT<V>& k, V& fx, V& fy, V& ma, V& mb) {
  fx = fn * k.nx - fs * k.ny;
  fy = fn * k.ny + fs * k.nx;
  ma = k.ri * fs + mom;
  mb = mom - k.rj * fs;
}

/// Cundall local (non-viscous) damping: F_d = -alpha*|F|*sign(v), per component.
inline double local_damping(double f, double v, double alpha) {
  const double sgn = static_cast<double>((v > 0) - (v < 0));  // branch-free sign(v)
  return f - alpha * std::fabs(f) * sgn;
}

}  // namespace PCC_ISA_NAMESPACE
}  // namespace pcc
