// pcc_lab core: AVX-512 helpers of the force loops (simulation.cpp). Private to the engine.
//
// The loop works on 8 links (a contact, with its parallel bond where bonded) at a time. Particle
// state is a packed record of 8 doubles {x, y, vx, vy, w, r, 0, 0} (one cache line, 64-byte aligned);
// resultants are a packed record of 4 doubles {fx, fy, mz, scratch} (32-byte aligned). The helpers
// turn 8 pairs of records into rows (one value per link and lane) and 8 links' results back into
// per-particle records, which the caller adds lane by lane, in link order (deterministic sums).
#pragma once

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && \
    defined(__BMI2__)
#define PCC_SIMD_AVX512 1
#include <immintrin.h>

#include <cstdint>

namespace pcc {
namespace simd {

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

}  // namespace simd
}  // namespace pcc
#endif
