// pcc_lab core: the link kernel written once over a pack type V of W lanes (W = 1: V = double, the scalar
// backend; W = 4: simd::V4, the AVX2 backend). Private to the engine. The laws are the templates of
// contact_law.hpp, applied by the one link driver (link_driver.hpp); this file only moves data: it reads
// each group of W lanes of a chunk into packs and adds the resultants to the particles lane by lane, in
// link order.
//
// V needs, beside the arithmetic of contact_law.hpp: static V::load(const double*) (aligned, W lanes) and
// V::lanes(const double*) (W values just stored),
// vstore(double*, V), and for its mask type M: vbits(M) -> lane bits, vmask(V, unsigned bits) -> M.
#pragma once
#include <vector>

#include "engine_lists.hpp"
#include "link_driver.hpp"

namespace pcc {
namespace detail {
inline namespace PCC_ISA_NAMESPACE {  // compiled per instruction set: one copy each

template <class V>
inline V vload_as(const double* p) {
  return V::load(p);
}
template <>
inline double vload_as<double>(const double* p) {
  return *p;
}
/// W contiguous values (unaligned) into a pack, and back.
template <class V>
inline V vloadu_as(const double* p) {
  return V::loadu(p);
}
template <>
inline double vloadu_as<double>(const double* p) {
  return *p;
}
template <class V>
inline void vstoreu_as(double* p, const V& v) {
  V::storeu(p, v);
}
template <>
inline void vstoreu_as<double>(double* p, const double& v) {
  *p = v;
}
/// A pack from W values just written lane by lane (V::lanes builds it from registers: a wide load of
/// narrow stores would stall on store forwarding).
template <class V>
inline V vlanes_as(const double* p) {
  return V::lanes(p);
}
template <>
inline double vlanes_as<double>(const double* p) {
  return *p;
}

/// The kinematic rows of one group of W lanes: the end-to-end differences of x, y, vx, vy and the two ends'
/// w and r, gathered lane by lane from the particle records (P + a8 / b8: {x, y, vx, vy, w, r, 0, 0}). A
/// backend may specialise it (the AVX2 backend transposes packed records); the values are the same.
template <class V, int W>
struct LaneRows {
  V dx, dy, dvx, dvy, wa, wb, ra, rb;
  static LaneRows load(const double* P, const LinkChunk& C, int g) {
    alignas(64) double xa[W], ya[W], vxa[W], vya[W], wa_[W], ra_[W];
    alignas(64) double xb[W], yb[W], vxb[W], vyb[W], wb_[W], rb_[W];
    for (int q = 0; q < W; ++q) {
      const double* A = P + C.a8[g + q];
      const double* B = P + C.b8[g + q];
      xa[q] = A[0]; ya[q] = A[1]; vxa[q] = A[2]; vya[q] = A[3]; wa_[q] = A[4]; ra_[q] = A[5];
      xb[q] = B[0]; yb[q] = B[1]; vxb[q] = B[2]; vyb[q] = B[3]; wb_[q] = B[4]; rb_[q] = B[5];
    }
    LaneRows r;
    r.dx = vlanes_as<V>(xb) - vlanes_as<V>(xa);
    r.dy = vlanes_as<V>(yb) - vlanes_as<V>(ya);
    r.dvx = vlanes_as<V>(vxb) - vlanes_as<V>(vxa);
    r.dvy = vlanes_as<V>(vyb) - vlanes_as<V>(vya);
    r.wa = vlanes_as<V>(wa_);
    r.wb = vlanes_as<V>(wb_);
    r.ra = vlanes_as<V>(ra_);
    r.rb = vlanes_as<V>(rb_);
    return r;
  }
};

/// The data movement of one group of W lanes for the link driver (link_driver.hpp): lane by lane gathers
/// and scatters through the chunk's item indices.
template <class V, int W>
struct GenericMove {
  const LinkArgs& a;
  const LinkChunk& C;
  const LinkCold& K;
  int g;
  unsigned pm, bm;
  const std::int32_t* kp;
  const std::int32_t* kb;
  std::vector<BondBreak>& broken;
  alignas(64) double s0[W], s1[W], s2[W];
  V kn() const { return vload_as<V>(C.kn + g); }
  V ks() const { return vload_as<V>(C.ks + g); }
  V knA() const { return vload_as<V>(C.knA + g); }
  V ksA() const { return vload_as<V>(C.ksA + g); }
  V knI() const { return vload_as<V>(C.knI + g); }
  // the exact check's bond values, lane by lane from the bond arrays (0 in lanes without a bond)
  V ia() const { return bond_lanes([this](std::int32_t k) { return 1.0 / a.bond_area[k]; }); }
  V roi() const { return bond_lanes([this](std::int32_t k) { return a.bond_rbar[k] / a.bond_inertia[k]; }); }
  V sc() const { return bond_lanes([this](std::int32_t k) { return a.bond_sc[k]; }); }
  V tc() const { return bond_lanes([this](std::int32_t k) { return a.bond_tc[k]; }); }
  template <class Fn>
  V bond_lanes(Fn f) const {
    alignas(64) double v[W];
    for (int q = 0; q < W; ++q) v[q] = ((bm >> q) & 1u) ? f(kb[q]) : 0.0;
    return vlanes_as<V>(v);
  }
  static constexpr unsigned kAll = (1u << W) - 1;
  /// Every lane of the group is an item and the chunk's items are contiguous (compact): the group's first
  /// item, else -1. Then the state moves in one W-wide load or store (the same values as lane by lane).
  std::int32_t pair_run() const {
    if (W == 1) return -1;  // one lane: the plain load is the fastest (measured: the check cost the scalar 50 %)
    return (C.pcompact && pm == kAll) ? C.kp0 + __builtin_popcount(C.pmask & ((1u << g) - 1)) : -1;
  }
  std::int32_t bond_run() const {
    if (W == 1) return -1;
    return (C.bcompact && bm == kAll) ? C.kb0 + __builtin_popcount(C.bmask & ((1u << g) - 1)) : -1;
  }
  V pair_fs() {
    const std::int32_t r = pair_run();
    if (r >= 0) return vloadu_as<V>(a.pair_fs + r);
    for (int q = 0; q < W; ++q) s0[q] = ((pm >> q) & 1u) ? a.pair_fs[kp[q]] : 0.0;
    return vlanes_as<V>(s0);
  }
  void store_pair(const V& fs, const V& fn) {
    const std::int32_t r = pair_run();
    if (r >= 0) {
      vstoreu_as<V>(a.pair_fs + r, fs);
      vstoreu_as<V>(a.pair_fn + r, fn);
      return;
    }
    vstore(s0, fs);
    vstore(s1, fn);
    for (int q = 0; q < W; ++q)
      if ((pm >> q) & 1u) { a.pair_fs[kp[q]] = s0[q]; a.pair_fn[kp[q]] = s1[q]; }
  }
  void bond_state(V& fn, V& fs, V& mo) {
    const std::int32_t r = bond_run();
    if (r >= 0) {
      fn = vloadu_as<V>(a.bond_fn + r);
      fs = vloadu_as<V>(a.bond_fs + r);
      mo = vloadu_as<V>(a.bond_mom + r);
      return;
    }
    for (int q = 0; q < W; ++q) {
      const bool in = (bm >> q) & 1u;
      s0[q] = in ? a.bond_fn[kb[q]] : 0.0;
      s1[q] = in ? a.bond_fs[kb[q]] : 0.0;
      s2[q] = in ? a.bond_mom[kb[q]] : 0.0;
    }
    fn = vlanes_as<V>(s0);
    fs = vlanes_as<V>(s1);
    mo = vlanes_as<V>(s2);
  }
  /// The intact lanes that may break: all but those inside the chunk's conservative limits (engine_lists.hpp:
  /// |M| <= mom_lim, Fn >= fn_lim, |Fs| <= fs_lim keep every stress below its strength), as Move512 does; also
  /// with one lane, since the exact check fetches the bond's area, radius, inertia and strengths (LinkArgs).
  unsigned break_candidates(unsigned lb, const V& fn, const V& fs, const V& mo) const {
    const unsigned safe = vbits(vle(vabs(mo), V(C.mom_lim))) & vbits(vge(fn, V(C.fn_lim))) & vbits(vle(vabs(fs), V(C.fs_lim)));
    return lb & ~safe;
  }
  void store_bond(unsigned keep, unsigned brk, unsigned ten, const V& fn, const V& fs, const V& mo, const V&, const V&,
                  const V&) {
    const std::int32_t r = bond_run();
    if (r >= 0 && keep == kAll) {  // every lane kept: one store each
      vstoreu_as<V>(a.bond_fn + r, fn);
      vstoreu_as<V>(a.bond_fs + r, fs);
      vstoreu_as<V>(a.bond_mom + r, mo);
      return;
    }
    vstore(s0, fn);
    vstore(s1, fs);
    vstore(s2, mo);
    for (int q = 0; q < W; ++q) {
      if ((keep >> q) & 1u) {
        a.bond_fn[kb[q]] = s0[q]; a.bond_fs[kb[q]] = s1[q]; a.bond_mom[kb[q]] = s2[q];
      } else if ((brk >> q) & 1u) {
        add_break(broken, kb[q], ((ten >> q) & 1u) ? CrackMode::tensile : CrackMode::shear);
      }
    }
  }
};

template <class V, int W>
void links_generic(const LinkArgs& a, std::size_t c0, std::size_t c1, std::vector<BondBreak>& broken) {
  static_assert(8 % W == 0, "lanes per group");
  constexpr unsigned kAll = (1u << W) - 1;
  const double* P = a.P;
  double* F = a.F;
  const V h(a.dt), mu(a.mu);
  for (std::size_t c = c0; c < c1; ++c) {
    const LinkChunk& C = a.chunks[c];
    const LinkCold& K = a.cold[c];
    for (int g = 0; g < static_cast<int>(C.n); g += W) {
      const unsigned pm = (C.pmask >> g) & kAll, bm = (C.bmask >> g) & kAll;
      if (!(pm | bm)) continue;
      std::int32_t kp[W], kb[W];
      unsigned lb = 0;  // bonds still intact
      for (int q = 0; q < W; ++q) {
        const int l = g + q;
        kp[q] = ((pm >> q) & 1u) ? lane_pair(C, K, l) : 0;
        kb[q] = ((bm >> q) & 1u) ? lane_bond(C, K, l) : 0;
        if (((bm >> q) & 1u) && a.intact[kb[q]]) lb |= 1u << q;
      }
      const LaneRows<V, W> rows = LaneRows<V, W>::load(P, C, g);
      const V dx = rows.dx, dy = rows.dy;
      const V Ra = rows.ra, Rb = rows.rb;
      const V d2 = pair_distance2(dx, dy);
      const V rs = Ra + Rb;
      // a pair is out of contact when d2 >= (Ri+Rj)^2 (no square root needed)
      const unsigned touch = pm & ~vbits(vge(d2, rs * rs));
      if (!(touch | lb)) {
        for (int q = 0; q < W; ++q)
          if ((pm >> q) & 1u) { a.pair_fs[kp[q]] = 0; a.pair_fn[kp[q]] = 0; }
        continue;
      }
      const V d = pair_distance(d2);
      const PairKinematicsT<V> kin = pair_kinematics(dx, dy, d, Ra, Rb, rows.dvx, rows.dvy, rows.wa, rows.wb);
      GenericMove<V, W> mv{a, C, K, g, pm, bm, kp, kb, broken, {}, {}, {}};
      V fx, fy, ma, mb;
      const unsigned act = link_group(mv, kin, pm, touch, lb, h, mu, fx, fy, ma, mb);
      if (!act) continue;
      alignas(64) double ofx[W], ofy[W], oma[W], omb[W];
      vstore(ofx, fx); vstore(ofy, fy); vstore(oma, ma); vstore(omb, mb);
      for (int q = 0; q < W; ++q) {
        if (!((act >> q) & 1u)) continue;
        double* Fa = F + C.a8[g + q] / 2;  // Acc records: 4 doubles, slot*8/2
        double* Fb = F + C.b8[g + q] / 2;
        Fa[0] -= ofx[q]; Fa[1] -= ofy[q]; Fa[2] -= oma[q];
        Fb[0] += ofx[q]; Fb[1] += ofy[q]; Fb[2] += omb[q];
      }
    }
  }
}

}  // namespace PCC_ISA_NAMESPACE
}  // namespace detail
}  // namespace pcc
