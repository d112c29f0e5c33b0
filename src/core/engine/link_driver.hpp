// pcc_lab core: the one link driver. For one group of lanes (W links: a pair contact, a parallel bond or
// both) whose kinematics are known, it applies the laws of contact_law.hpp in their order: the linear
// contact law (P&C 2004 Eq. 1-2), the parallel-bond increments (Eq. 3-4), the breakage check (Eq. 5-6), the
// stored state, the breaks, and the link resultant. Private to the engine; every backend calls it (the
// scalar and AVX2 kernels through links_generic.hpp, the AVX-512 kernel directly) and supplies only its data
// movement, a Move object with:
//   V kn(), ks(), knA(), ksA(), knI(), ia(), roi(), sc(), tc()   the group's law parameters (SI)
//   V pair_fs()                                  stored shear forces of the pair lanes [N]
//   void store_pair(const V& fs, const V& fn)    the pair lanes' new shear and normal forces [N]
//   void bond_state(V& fn, V& fs, V& mo)         stored bond forces [N] and moments [N m]
//   unsigned break_candidates(unsigned lb, const V& fn, const V& fs, const V& mo)
//                                                the intact lanes that may break (a conservative skip)
//   void store_bond(unsigned keep, unsigned brk, unsigned ten, new fn fs mo, old fn0 fs0 m0)
//                                                kept lanes store the new state; broken lanes are reported
//                                                as breaks in lane order (ten: tensile)
// and, for the pack type V: vbits(mask) -> lane bits, vmask(V, bits) -> mask.
#pragma once
#include "pcc_lab/engine/contact_law.hpp"

namespace pcc {
namespace detail {
inline namespace PCC_ISA_NAMESPACE {

// the scalar pack (V = double, one lane): its masks are bools
inline void vstore(double* p, double v) { *p = v; }
inline unsigned vbits(bool m) { return m ? 1u : 0u; }
inline bool vmask(double, unsigned bits) { return (bits & 1u) != 0; }

/// The laws of one lane group. pm: pair lanes, touch: those whose disks overlap, lb: intact bond lanes.
/// Writes the resultant (fx, fy on b, minus on a; moments ma, mb) and returns the lanes that carry force.
template <class V, class Move>
inline __attribute__((always_inline)) unsigned link_group(Move& mv, const PairKinematicsT<V>& k, unsigned pm,
                                                          unsigned touch, unsigned lb, const V& h, const V& mu, V& fx,
                                                          V& fy, V& ma, V& mb) {
  const V zero(0.0);
  V fnt = zero, fst = zero, mom = zero;  // link totals: normal force, shear force, bond moment
  unsigned on = 0;
  if (pm) {
    on = touch & vbits(in_contact(k.overlap));
    V fn, fs = mv.pair_fs();
    linear_contact_law(vmask(zero, on), k.overlap, k.vs, h, mv.kn(), mv.ks(), mu, fn, fs);
    mv.store_pair(fs, fn);
    fnt = fn;
    fst = fs;
  }
  unsigned keep = 0;
  if (lb) {
    V fn0, fs0, m0;
    mv.bond_state(fn0, fs0, m0);
    V fn = fn0, fs = fs0, mo = m0;
    parallel_bond_increment(k.vn, k.vs, k.dw, h, mv.knA(), mv.ksA(), mv.knI(), fn, fs, mo);
    unsigned ten = 0, brk = 0;
    if (__builtin_expect(mv.break_candidates(lb, fn, fs, mo) != 0, 0)) {
      V sig, tau;
      bond_stresses_law(fn, fs, mo, mv.ia(), mv.roi(), sig, tau);
      ten = lb & vbits(bond_breaks_tensile(sig, mv.sc()));
      brk = ten | (lb & vbits(bond_breaks_shear(tau, mv.tc())));
    }
    keep = lb & ~brk;
    mv.store_bond(keep, brk, ten, fn, fs, mo, fn0, fs0, m0);
    const auto kk = vmask(zero, keep);
    fnt = vselect(kk, fnt + fn, fnt);
    fst = vselect(kk, fst + fs, fst);
    mom = vselect(kk, mo, zero);
  }
  const unsigned act = on | keep;
  if (act) link_resultant(fnt, fst, mom, k, fx, fy, ma, mb);
  return act;
}

}  // namespace PCC_ISA_NAMESPACE
}  // namespace detail
}  // namespace pcc
