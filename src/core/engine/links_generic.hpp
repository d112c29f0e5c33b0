// pcc_lab core: the link kernel written once over a pack type V of W lanes (W = 1: V = double, the scalar
// backend; W = 4: simd::V4, the AVX2 backend). Private to the engine. The laws are the templates of
// contact_law.hpp; this file only moves data: it reads each group of W lanes of a chunk into packs,
// applies the laws and adds the resultants to the particles lane by lane, in link order.
//
// V needs, beside the arithmetic of contact_law.hpp: static V::load(const double*) (aligned, W lanes) and
// V::lanes(const double*) (W values just stored),
// vstore(double*, V), and for its mask type M: vbits(M) -> lane bits, vmask(V, unsigned bits) -> M.
#pragma once
#include <vector>

#include "engine_lists.hpp"
#include "pcc_lab/engine/contact_law.hpp"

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
inline void vstore(double* p, double v) { *p = v; }
inline unsigned vbits(bool m) { return m ? 1u : 0u; }
inline bool vmask(double, unsigned bits) { return (bits & 1u) != 0; }

template <class V, int W>
void links_generic(const LinkArgs& a, std::size_t c0, std::size_t c1, std::vector<BondBreak>& broken) {
  static_assert(8 % W == 0, "lanes per group");
  constexpr unsigned kAll = (1u << W) - 1;
  const double* P = a.P;
  double* F = a.F;
  const V h(a.dt), mu(a.mu), zero(0.0);
  for (std::size_t c = c0; c < c1; ++c) {
    const LinkChunk& C = a.chunks[c];
    const LinkCold& K = a.cold[c];
    for (int g = 0; g < static_cast<int>(C.n); g += W) {
      const unsigned pm = (C.pmask >> g) & kAll, bm = (C.bmask >> g) & kAll;
      if (!(pm | bm)) continue;
      std::int32_t kp[W], kb[W];
      unsigned lb = 0;  // bonds still intact
      alignas(64) double xa[W], ya[W], vxa[W], vya[W], wa[W], ra[W];
      alignas(64) double xb[W], yb[W], vxb[W], vyb[W], wb[W], rb[W];
      for (int q = 0; q < W; ++q) {
        const int l = g + q;
        kp[q] = ((pm >> q) & 1u) ? lane_pair(C, K, l) : 0;
        kb[q] = ((bm >> q) & 1u) ? lane_bond(C, K, l) : 0;
        if (((bm >> q) & 1u) && a.intact[kb[q]]) lb |= 1u << q;
        const double* A = P + C.a8[l];
        const double* B = P + C.b8[l];
        xa[q] = A[0]; ya[q] = A[1]; vxa[q] = A[2]; vya[q] = A[3]; wa[q] = A[4]; ra[q] = A[5];
        xb[q] = B[0]; yb[q] = B[1]; vxb[q] = B[2]; vyb[q] = B[3]; wb[q] = B[4]; rb[q] = B[5];
      }
      const V dx = vlanes_as<V>(xb) - vlanes_as<V>(xa), dy = vlanes_as<V>(yb) - vlanes_as<V>(ya);
      const V Ra = vlanes_as<V>(ra), Rb = vlanes_as<V>(rb);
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
      const PairKinematicsT<V> kin = pair_kinematics(dx, dy, d, Ra, Rb, vlanes_as<V>(vxb) - vlanes_as<V>(vxa),
                                                     vlanes_as<V>(vyb) - vlanes_as<V>(vya), vlanes_as<V>(wa), vlanes_as<V>(wb));
      V fnt = zero, fst = zero, mom = zero;  // link totals: normal force, shear force, bond moment
      unsigned on = 0;
      alignas(64) double s0[W], s1[W], s2[W];
      if (pm) {
        on = touch & vbits(in_contact(kin.overlap));
        for (int q = 0; q < W; ++q) s0[q] = ((pm >> q) & 1u) ? a.pair_fs[kp[q]] : 0.0;
        V fn, fs = vlanes_as<V>(s0);
        linear_contact_law(vmask(zero, on), kin.overlap, kin.vs, h, vload_as<V>(C.kn + g), vload_as<V>(C.ks + g), mu, fn, fs);
        vstore(s0, fs);
        vstore(s1, fn);
        for (int q = 0; q < W; ++q)
          if ((pm >> q) & 1u) { a.pair_fs[kp[q]] = s0[q]; a.pair_fn[kp[q]] = s1[q]; }
        fnt = fn;
        fst = fs;
      }
      unsigned keep = 0;
      if (lb) {
        for (int q = 0; q < W; ++q) {
          const bool in = (bm >> q) & 1u;
          s0[q] = in ? a.bond_fn[kb[q]] : 0.0;
          s1[q] = in ? a.bond_fs[kb[q]] : 0.0;
          s2[q] = in ? a.bond_mom[kb[q]] : 0.0;
        }
        V fn = vlanes_as<V>(s0), fs = vlanes_as<V>(s1), mo = vlanes_as<V>(s2);
        parallel_bond_increment(kin.vn, kin.vs, kin.dw, h, vload_as<V>(C.knA + g), vload_as<V>(C.ksA + g), vload_as<V>(C.knI + g),
                                fn, fs, mo);
        V sig, tau;
        bond_stresses_law(fn, fs, mo, vload_as<V>(K.ia + g), vload_as<V>(K.roi + g), sig, tau);
        const unsigned ten = lb & vbits(bond_breaks_tensile(sig, vload_as<V>(K.sc + g)));
        const unsigned brk = ten | (lb & vbits(bond_breaks_shear(tau, vload_as<V>(K.tc + g))));
        keep = lb & ~brk;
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
        const auto kk = vmask(zero, keep);
        fnt = vselect(kk, fnt + fn, fnt);
        fst = vselect(kk, fst + fs, fst);
        mom = vselect(kk, mo, zero);
      }
      const unsigned act = on | keep;
      if (!act) continue;
      V fx, fy, ma, mb;
      link_resultant(fnt, fst, mom, kin, fx, fy, ma, mb);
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
