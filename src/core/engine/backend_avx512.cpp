// pcc_lab core: the AVX-512 engine backend (compiled with -mavx512f -mavx512vl -mavx512bw -mavx512dq
// -mbmi2; chosen at run time when the CPU has them). Private to the engine.
//
// The link kernel works on the 8 lanes of a chunk at once. Particle state is a packed record of 8 doubles
// {x, y, vx, vy, w, r, 0, 0} (one cache line); resultants a record of 4 doubles {fx, fy, mz, scratch}.
// The helpers turn 8 pairs of records into rows (one value per lane) and 8 lanes' results back into
// per-particle records, added lane by lane in link order. The laws are the templates of contact_law.hpp
// on V8 (no FMA: the arithmetic equals the scalar backend's bit for bit), applied by the one link driver
// (link_driver.hpp); only the data movement (Move512, the pipelined loads and the scatter) and a
// conservative skip of the exact breakage check are this file's own.
#include <immintrin.h>

#include <cstdint>

#include "engine_lists.hpp"
#include "integrate_kernel.hpp"
#include "link_driver.hpp"

// GCC 12's AVX-512 intrinsics start from _mm512_undefined_pd(): false -Wmaybe-uninitialized alarms
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace pcc {
namespace detail {
namespace {

// ---------------------------------------------------------------- the pack type of the laws
struct V8 {
  __m512d v;
  V8() = default;
  V8(double a) : v(_mm512_set1_pd(a)) {}  // NOLINT: broadcast, as double converts
  explicit V8(__m512d x) : v(x) {}
};
struct M8 {
  __mmask8 m;
};
inline V8 operator+(V8 a, V8 b) { return V8(_mm512_add_pd(a.v, b.v)); }
inline V8 operator-(V8 a, V8 b) { return V8(_mm512_sub_pd(a.v, b.v)); }
inline V8 operator*(V8 a, V8 b) { return V8(_mm512_mul_pd(a.v, b.v)); }
inline V8 operator/(V8 a, V8 b) { return V8(_mm512_div_pd(a.v, b.v)); }
inline V8 operator-(V8 a) { return V8(_mm512_xor_pd(a.v, _mm512_set1_pd(-0.0))); }
inline V8 vabs(V8 a) { return V8(_mm512_abs_pd(a.v)); }
inline V8 vsqrt(V8 a) { return V8(_mm512_sqrt_pd(a.v)); }
inline V8 vmax(V8 a, V8 b) { return V8(_mm512_max_pd(a.v, b.v)); }  // a > b ? a : b, like the scalar vmax
inline V8 vcopysign(V8 mag, V8 sgn) {
  const __m512d s = _mm512_set1_pd(-0.0);
  return V8(_mm512_or_pd(_mm512_andnot_pd(s, mag.v), _mm512_and_pd(s, sgn.v)));
}
inline M8 vgt(V8 a, V8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)}; }
inline M8 vge(V8 a, V8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ)}; }
inline M8 vle(V8 a, V8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ)}; }
inline M8 operator!(M8 a) { return {static_cast<__mmask8>(~a.m)}; }
inline V8 vselect(M8 m, V8 a, V8 b) { return V8(_mm512_mask_blend_pd(m.m, b.v, a.v)); }
inline unsigned mbits(M8 m) { return m.m; }
inline M8 mk(unsigned b) { return {static_cast<__mmask8>(b)}; }
inline unsigned vbits(M8 m) { return m.m; }  // the link driver's mask names (link_driver.hpp)
inline M8 vmask(V8, unsigned b) { return mk(b); }

// ---------------------------------------------------------------- data movement
/// Rows of 8 item pairs (a, b): differences b - a of x, y, vx, vy, and the two ends' w and r.
struct PairRows {
  __m512d dx, dy, dvx, dvy;
  __m512d wa, wb, ra, rb;
};

/// P: particle records (8 doubles each). a, b: the 8 items' particle indices times 8 (record offsets).
inline PairRows load_pairs(const double* __restrict P, const std::uint32_t* a, const std::uint32_t* b) {
  // x, y, vx, vy of lanes l and l+4 in one register, difference b - a, then a 4x4 transpose inside
  // each 256-bit half
  __m512d X[4];
  for (int q = 0; q < 4; ++q) {
    const __m512d A = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(P + a[q])),
                                         _mm256_load_pd(P + a[q + 4]), 1);
    const __m512d B = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(P + b[q])),
                                         _mm256_load_pd(P + b[q + 4]), 1);
    X[q] = _mm512_sub_pd(B, A);
  }
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  const __m512d t0 = _mm512_unpacklo_pd(X[0], X[1]);  // dx0 dx1 dvx0 dvx1 | dx4 dx5 dvx4 dvx5
  const __m512d t1 = _mm512_unpackhi_pd(X[0], X[1]);  // dy ..., dvy ...
  const __m512d t2 = _mm512_unpacklo_pd(X[2], X[3]);
  const __m512d t3 = _mm512_unpackhi_pd(X[2], X[3]);
  PairRows r;
  r.dx = _mm512_permutex2var_pd(t0, lo, t2);
  r.dvx = _mm512_permutex2var_pd(t0, hi, t2);
  r.dy = _mm512_permutex2var_pd(t1, lo, t3);
  r.dvy = _mm512_permutex2var_pd(t1, hi, t3);
  // w and r of both ends: gathers (the loads run beside the shuffles above)
  const __m256i ia = _mm256_load_si256(reinterpret_cast<const __m256i*>(a));
  const __m256i ib = _mm256_load_si256(reinterpret_cast<const __m256i*>(b));
  r.wa = _mm512_i32gather_pd(ia, P + 4, 8);
  r.ra = _mm512_i32gather_pd(ia, P + 5, 8);
  r.wb = _mm512_i32gather_pd(ib, P + 4, 8);
  r.rb = _mm512_i32gather_pd(ib, P + 5, 8);
  return r;
}

/// Per-lane resultant records: ua[l] = (fx, fy, ma, mb), ub[l] = (fx, fy, mb, ma) of lane l.
struct LaneRecords {
  __m256d ua[8], ub[8];
};

inline void lane_records(__m512d fx, __m512d fy, __m512d ma, __m512d mb, LaneRecords& o) {
  const __m512d u0 = _mm512_unpacklo_pd(fx, fy);  // fx0 fy0 | fx2 fy2 | fx4 fy4 | fx6 fy6
  const __m512d u1 = _mm512_unpackhi_pd(fx, fy);  // lanes 1 3 5 7
  const __m512d u2 = _mm512_unpacklo_pd(ma, mb);
  const __m512d u3 = _mm512_unpackhi_pd(ma, mb);
  const __m512i ia = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i ja = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  const __m512i ib = _mm512_setr_epi64(0, 1, 9, 8, 4, 5, 13, 12);
  const __m512i jb = _mm512_setr_epi64(2, 3, 11, 10, 6, 7, 15, 14);
  const __m512d a04 = _mm512_permutex2var_pd(u0, ia, u2), a26 = _mm512_permutex2var_pd(u0, ja, u2);
  const __m512d a15 = _mm512_permutex2var_pd(u1, ia, u3), a37 = _mm512_permutex2var_pd(u1, ja, u3);
  const __m512d b04 = _mm512_permutex2var_pd(u0, ib, u2), b26 = _mm512_permutex2var_pd(u0, jb, u2);
  const __m512d b15 = _mm512_permutex2var_pd(u1, ib, u3), b37 = _mm512_permutex2var_pd(u1, jb, u3);
  o.ua[0] = _mm512_castpd512_pd256(a04); o.ua[4] = _mm512_extractf64x4_pd(a04, 1);
  o.ua[1] = _mm512_castpd512_pd256(a15); o.ua[5] = _mm512_extractf64x4_pd(a15, 1);
  o.ua[2] = _mm512_castpd512_pd256(a26); o.ua[6] = _mm512_extractf64x4_pd(a26, 1);
  o.ua[3] = _mm512_castpd512_pd256(a37); o.ua[7] = _mm512_extractf64x4_pd(a37, 1);
  o.ub[0] = _mm512_castpd512_pd256(b04); o.ub[4] = _mm512_extractf64x4_pd(b04, 1);
  o.ub[1] = _mm512_castpd512_pd256(b15); o.ub[5] = _mm512_extractf64x4_pd(b15, 1);
  o.ub[2] = _mm512_castpd512_pd256(b26); o.ub[6] = _mm512_extractf64x4_pd(b26, 1);
  o.ub[3] = _mm512_castpd512_pd256(b37); o.ub[7] = _mm512_extractf64x4_pd(b37, 1);
}

/// Resultant record of the particle whose state record sits at offset a8 (= index*8) of P.
inline double* acc_record(double* F, std::uint32_t a8) {
  return reinterpret_cast<double*>(reinterpret_cast<char*>(F) + std::size_t(a8) * 4);
}

/// Add the lanes of `m` in lane order: F[a] -= ua (fx, fy, mz), F[b] += ub. F: records of 4 doubles;
/// a, b: particle indices times 8.
inline void scatter_add(double* __restrict F, const std::uint32_t* a, const std::uint32_t* b,
                        const LaneRecords& r, unsigned m) {
  if (m == 0xFFu) {
    for (int l = 0; l < 8; ++l) {
      double* fa = acc_record(F, a[l]);
      _mm256_store_pd(fa, _mm256_sub_pd(_mm256_load_pd(fa), r.ua[l]));
      double* fb = acc_record(F, b[l]);
      _mm256_store_pd(fb, _mm256_add_pd(_mm256_load_pd(fb), r.ub[l]));
    }
    return;
  }
  for (int l = 0; l < 8; ++l) {
    if (!((m >> l) & 1u)) continue;
    double* fa = acc_record(F, a[l]);
    _mm256_store_pd(fa, _mm256_sub_pd(_mm256_load_pd(fa), r.ua[l]));
    double* fb = acc_record(F, b[l]);
    _mm256_store_pd(fb, _mm256_add_pd(_mm256_load_pd(fb), r.ub[l]));
  }
}

/// Per-item state (contact shear force, bond forces) of the lanes in `mask`: their item indices are
/// first, first+1, ... in lane order (compact) or idx[l] (else).
inline __m512d load_state(const double* base, unsigned mask, std::int32_t first, bool compact, const std::int32_t* idx) {
  if (compact) {
    if (mask == 0xFFu) return _mm512_loadu_pd(base + first);
    const unsigned m = static_cast<unsigned>(__builtin_popcount(mask));
    const __m512d v = _mm512_maskz_loadu_pd(static_cast<__mmask8>((1u << m) - 1), base + first);
    return _mm512_maskz_expand_pd(static_cast<__mmask8>(mask), v);
  }
  const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx));
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), static_cast<__mmask8>(mask), k, base, 8);
}
inline void store_state(double* base, unsigned mask, std::int32_t first, bool compact, const std::int32_t* idx,
                        __m512d v) {
  if (compact) {
    if (mask == 0xFFu) { _mm512_storeu_pd(base + first, v); return; }
    const unsigned m = static_cast<unsigned>(__builtin_popcount(mask));
    _mm512_mask_storeu_pd(base + first, static_cast<__mmask8>((1u << m) - 1),
                          _mm512_maskz_compress_pd(static_cast<__mmask8>(mask), v));
    return;
  }
  const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx));
  _mm512_mask_i32scatter_pd(base, static_cast<__mmask8>(mask), k, v, 8);
}

/// Lanes l with bytes[k0 + l] != 0 (8 consecutive bytes).
inline unsigned nonzero_bytes8(const std::uint8_t* p) {
  const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
  return static_cast<unsigned>(_mm_test_epi8_mask(v, v)) & 0xFFu;
}


/// The lanes of chunk C whose bond is still intact.
inline __attribute__((always_inline)) unsigned intact_lanes(const LinkChunk& C, const LinkCold& K,
                                                            const std::uint8_t* __restrict intact, std::int64_t nbd) {
  const unsigned bm = C.bmask;
  unsigned lb = 0;
  if (!bm) return 0;
  if (C.bcompact) {
    const unsigned m = static_cast<unsigned>(__builtin_popcount(bm));
    unsigned bits = 0;
    if (C.kb0 + 8 <= nbd) bits = nonzero_bytes8(intact + C.kb0) & ((1u << m) - 1);
    else
      for (unsigned q = 0; q < m; ++q) bits |= static_cast<unsigned>(intact[C.kb0 + q] != 0) << q;
    return _pdep_u32(bits, bm);
  }
  for (int l = 0; l < 8; ++l)
    if ((bm >> l) & 1u) lb |= static_cast<unsigned>(intact[K.kb[l]] != 0) << l;
  return lb;
}

/// The data movement of one chunk for the link driver (link_driver.hpp): packed loads and stores of the
/// pair and bond state (contiguous or gathered), and a conservative skip of the exact breakage check.
struct Move512 {
  const LinkChunk& C;
  const LinkCold& K;
  double* __restrict pfs;
  double* __restrict pfn;
  double* __restrict bfn;
  double* __restrict bfs;
  double* __restrict bmom;
  std::vector<BondBreak>& broken;
  V8 kn() const { return V8(_mm512_load_pd(C.kn)); }
  V8 ks() const { return V8(_mm512_load_pd(C.ks)); }
  V8 knA() const { return V8(_mm512_load_pd(C.knA)); }
  V8 ksA() const { return V8(_mm512_load_pd(C.ksA)); }
  V8 knI() const { return V8(_mm512_load_pd(C.knI)); }
  // the exact check's bond values, gathered from the bond arrays (0 in lanes without a bond)
  const LinkArgs& A;
  __m512d bond_gather(const double* base) const { return load_state(base, C.bmask, C.kb0, false, K.kb); }
  V8 ia() const {
    return V8(_mm512_maskz_div_pd(static_cast<__mmask8>(C.bmask), _mm512_set1_pd(1.0), bond_gather(A.bond_area)));
  }
  V8 roi() const {
    return V8(_mm512_maskz_div_pd(static_cast<__mmask8>(C.bmask), bond_gather(A.bond_rbar), bond_gather(A.bond_inertia)));
  }
  V8 sc() const { return V8(bond_gather(A.bond_sc)); }
  V8 tc() const { return V8(bond_gather(A.bond_tc)); }
  V8 pair_fs() const { return V8(load_state(pfs, C.pmask, C.kp0, C.pcompact, K.kp)); }
  void store_pair(const V8& fs, const V8& fn) const {
    store_state(pfs, C.pmask, C.kp0, C.pcompact, K.kp, fs.v);
    store_state(pfn, C.pmask, C.kp0, C.pcompact, K.kp, fn.v);
  }
  void bond_state(V8& fn, V8& fs, V8& mo) const {
    fn = V8(load_state(bfn, C.bmask, C.kb0, C.bcompact, K.kb));
    fs = V8(load_state(bfs, C.bmask, C.kb0, C.bcompact, K.kb));
    mo = V8(load_state(bmom, C.bmask, C.kb0, C.bcompact, K.kb));
  }
  /// Eq. 6: lanes within the chunk's limits cannot break; the exact check runs only where one is reached.
  unsigned break_candidates(unsigned lb, const V8& fn, const V8& fs, const V8& mo) const {
    __mmask8 safe = _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(lb), _mm512_abs_pd(mo.v),
                                            _mm512_set1_pd(C.mom_lim), _CMP_LE_OQ);
    safe = _mm512_mask_cmp_pd_mask(safe, fn.v, _mm512_set1_pd(C.fn_lim), _CMP_GE_OQ);
    safe = _mm512_mask_cmp_pd_mask(safe, _mm512_abs_pd(fs.v), _mm512_set1_pd(C.fs_lim), _CMP_LE_OQ);
    return lb & ~static_cast<unsigned>(safe);
  }
  void store_bond(unsigned keep, unsigned brk, unsigned ten, const V8& fn, const V8& fs, const V8& mo, const V8& fn0,
                  const V8& fs0, const V8& m0) {
    const M8 kk = mk(keep);
    store_state(bfn, C.bmask, C.kb0, C.bcompact, K.kb, vselect(kk, fn, fn0).v);
    store_state(bfs, C.bmask, C.kb0, C.bcompact, K.kb, vselect(kk, fs, fs0).v);
    store_state(bmom, C.bmask, C.kb0, C.bcompact, K.kb, vselect(kk, mo, m0).v);
    if (__builtin_expect(brk != 0, 0)) {
      for (int l = 0; l < 8; ++l)
        if ((brk >> l) & 1u) add_break(broken, lane_bond(C, K, l), ((ten >> l) & 1u) ? CrackMode::tensile : CrackMode::shear);
    }
  }
};

}  // namespace

void links_avx512(const LinkArgs& A, std::size_t c0, std::size_t c1, std::vector<BondBreak>& broken) {
  static_assert(sizeof(Hot) == 64 && sizeof(Acc) == 32, "packed records");
  const LinkChunk* __restrict H = A.chunks;
  const LinkCold* __restrict cold = A.cold;
  const double* __restrict P = A.P;
  double* __restrict F = A.F;
  double* __restrict pfs = A.pair_fs;
  double* __restrict pfn = A.pair_fn;
  const std::uint8_t* __restrict intact = A.intact;
  double* __restrict bfn = A.bond_fn;
  double* __restrict bfs = A.bond_fs;
  double* __restrict bmom = A.bond_mom;
  const std::int64_t nbd = A.bonds;
  const V8 h(A.dt), mu(A.mu), zero(0.0);
  LaneRecords rec;
  // Two stages, software-pipelined: the kinematics of chunk c+1 (loads, square root, division: long
  // latencies) are issued before the laws and the scatter of chunk c. front() only reads (packed
  // state, intact flags of its own bonds), so the order of every write is unchanged.
  struct Front {
    PairKinematicsT<V8> k;
    unsigned lb, touch;
  };
  auto front = [&](std::size_t c, Front& f) __attribute__((always_inline)) {
    const LinkChunk& C = H[c];
    const unsigned pm = C.pmask;
    const unsigned lb = intact_lanes(C, cold[c], intact, nbd);  // bonds still intact
    const PairRows r = load_pairs(P, C.a8, C.b8);
    const V8 dx(r.dx), dy(r.dy), Ra(r.ra), Rb(r.rb);
    const V8 d2 = pair_distance2(dx, dy);
    const V8 rs = Ra + Rb;
    // a pair is out of contact when d2 >= (Ri+Rj)^2 (no square root needed)
    f.touch = pm & ~mbits(vge(d2, rs * rs));
    f.lb = lb;
    if (!(f.touch | lb)) return;
    f.k = pair_kinematics(dx, dy, pair_distance(d2), Ra, Rb, V8(r.dvx), V8(r.dvy), V8(r.wa), V8(r.wb));
  };
  auto back = [&](std::size_t c, const Front& f) __attribute__((always_inline)) {
    const LinkChunk& C = H[c];
    const unsigned pm = C.pmask, touch = f.touch, lb = f.lb;
    if (!(touch | lb)) {
      if (pm) {
        store_state(pfs, pm, C.kp0, C.pcompact, cold[c].kp, zero.v);
        store_state(pfn, pm, C.kp0, C.pcompact, cold[c].kp, zero.v);
      }
      return;
    }
    Move512 mv{C, cold[c], pfs, pfn, bfn, bfs, bmom, broken, A};
    V8 fx, fy, ma, mb;
    const unsigned act = link_group(mv, f.k, pm, touch, lb, h, mu, fx, fy, ma, mb);
    if (!act) return;
    // idle lanes add exact zeros (no branch per lane)
    const M8 ka = mk(act);
    lane_records(vselect(ka, fx, zero).v, vselect(ka, fy, zero).v, vselect(ka, ma, zero).v, vselect(ka, mb, zero).v,
                 rec);
    scatter_add(F, C.a8, C.b8, rec, 0xFFu);
  };
  if (c0 >= c1) return;
  Front cur{}, nxt{};
  front(c0, cur);
  for (std::size_t c = c0; c < c1; ++c) {
    if (c + 1 < c1) front(c + 1, nxt);
    back(c, cur);
    cur = nxt;
  }
}

void pack_avx512(const double* x, const double* y, const double* vx, const double* vy, const double* w,
                 const double* r, Hot* hb, const std::uint32_t* slot, std::int64_t p0, std::int64_t p1) {
  std::int64_t p = p0;
  // 8 particles with consecutive slots: 6 rows -> 8 records (8x8 transpose, two zero rows), one aligned
  // line store each
  for (; p + 8 <= p1; p += 8) {
    if (slot[p + 7] != slot[p] + 7) {  // ring wrap or the start of the waiting particles
      for (std::int64_t q = p; q < p + 8; ++q) {
        Hot& o = hb[slot[q]];
        o.x = x[q]; o.y = y[q]; o.vx = vx[q]; o.vy = vy[q]; o.w = w[q]; o.r = r[q]; o.pad0 = 0; o.pad1 = 0;
      }
      continue;
    }
    Hot* __restrict h = hb + slot[p] - p;
    const __m512d z = _mm512_setzero_pd();
    const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    const __m512d X = _mm512_loadu_pd(x + p), Y = _mm512_loadu_pd(y + p), VX = _mm512_loadu_pd(vx + p),
                  VY = _mm512_loadu_pd(vy + p), W = _mm512_loadu_pd(w + p), R = _mm512_loadu_pd(r + p);
    const __m512d a0 = _mm512_unpacklo_pd(X, Y), a1 = _mm512_unpackhi_pd(X, Y);  // x y of 0 2 4 6 / 1 3 5 7
    const __m512d b0 = _mm512_unpacklo_pd(VX, VY), b1 = _mm512_unpackhi_pd(VX, VY);
    const __m512d c0 = _mm512_unpacklo_pd(W, R), c1 = _mm512_unpackhi_pd(W, R);
    // (x y vx vy) of lanes 0,4 / 2,6 / 1,5 / 3,7
    const __m512d q04 = _mm512_permutex2var_pd(a0, lo, b0), q26 = _mm512_permutex2var_pd(a0, hi, b0);
    const __m512d q15 = _mm512_permutex2var_pd(a1, lo, b1), q37 = _mm512_permutex2var_pd(a1, hi, b1);
    // (w r 0 0) of lanes 0,4 / 2,6 / 1,5 / 3,7
    const __m512d s04 = _mm512_permutex2var_pd(c0, lo, z), s26 = _mm512_permutex2var_pd(c0, hi, z);
    const __m512d s15 = _mm512_permutex2var_pd(c1, lo, z), s37 = _mm512_permutex2var_pd(c1, hi, z);
    _mm512_store_pd(&h[p + 0].x, _mm512_shuffle_f64x2(q04, s04, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_store_pd(&h[p + 4].x, _mm512_shuffle_f64x2(q04, s04, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm512_store_pd(&h[p + 1].x, _mm512_shuffle_f64x2(q15, s15, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_store_pd(&h[p + 5].x, _mm512_shuffle_f64x2(q15, s15, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm512_store_pd(&h[p + 2].x, _mm512_shuffle_f64x2(q26, s26, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_store_pd(&h[p + 6].x, _mm512_shuffle_f64x2(q26, s26, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm512_store_pd(&h[p + 3].x, _mm512_shuffle_f64x2(q37, s37, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_store_pd(&h[p + 7].x, _mm512_shuffle_f64x2(q37, s37, _MM_SHUFFLE(3, 2, 3, 2)));
  }
  for (; p < p1; ++p) {
    Hot& o = hb[slot[p]];
    o.x = x[p]; o.y = y[p]; o.vx = vx[p]; o.vy = vy[p]; o.w = w[p]; o.r = r[p]; o.pad0 = 0; o.pad1 = 0;
  }
}

void integrate_avx512(const IntegrateArgs& a, std::int64_t p0, std::int64_t p1, double* F, Reduce& red) {
  integrate_kernel(a, p0, p1, F, red);
}

}  // namespace detail
}  // namespace pcc
