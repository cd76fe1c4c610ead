#pragma once
// The exponentials of the echo's waveform (echo_peaks.cpp), one at a time and two at a time. The pair
// versions do, lane by lane, the very operations of the single ones in the same order (SSE2
// multiplies and adds round as the scalar ones; no fused multiply-add is used), so they return
// the same bits: evaluating a pulse's returns in pairs halves the instructions without changing
// any echo. Without SSE2 the pairs are two single evaluations.
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace mfcalib::sim::detail {

constexpr double kLog2e = 1.4426950408889634;
constexpr double kLn2Hi = 0.6931471803691238;      // ln 2 split in two parts, so that a - k ln 2
constexpr double kLn2Lo = 1.9082149292705877e-10;  // is exact for the k that occur here
constexpr int kMaxDegree = 20;

/// (-1)^j / j!, the Taylor coefficients of exp(-a).
struct Coefficients {
  double c[kMaxDegree + 1];
  constexpr Coefficients() : c() {
    double f = 1.0;
    for (int j = 0; j <= kMaxDegree; ++j) {
      if (j > 0) f /= j;
      c[j] = (j % 2 == 0) ? f : -f;
    }
  }
};
inline constexpr Coefficients kTaylor;

/// exp(-a) for 0 <= a <= a_max with the degree from degreeFor(a_max) (Horner).
inline double expNegPoly(double a, int degree) {
  double p = kTaylor.c[degree];
  for (int j = degree - 1; j >= 0; --j) p = p * a + kTaylor.c[j];
  return p;
}

/// exp(-a) for a >= 0 (and rounding errors below it): a = k ln 2 + r with |r| <= ln 2 / 2, exp(-r) by its degree-13 Taylor
/// polynomial (remainder 4e-18), then 2^-k put into the exponent. 0 beyond a = 700 (exp(-700) is
/// 1e-304: no echo hangs on it), NaN gives 0 too.
inline double expNeg(double a) {
  if (!(a < 700.0)) return 0.0;
  const int k = static_cast<int>(a * kLog2e + 0.5);
  const double r = (a - k * kLn2Hi) - k * kLn2Lo;
  double p = kTaylor.c[13];
  for (int j = 12; j >= 0; --j) p = p * r + kTaylor.c[j];
  const std::uint64_t bits = static_cast<std::uint64_t>(1023 - k) << 52;
  double scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

#if defined(__SSE2__)

/// kTaylor's coefficients, each twice: one aligned load gives a pair of them (no broadcast per step).
struct CoefficientPairs {
  alignas(16) double c[kMaxDegree + 1][2];
  constexpr CoefficientPairs() : c() {
    for (int j = 0; j <= kMaxDegree; ++j) c[j][0] = c[j][1] = kTaylor.c[j];
  }
};
inline constexpr CoefficientPairs kTaylorPairs;

/// expNegPoly of two arguments.
inline __m128d expNegPoly2(__m128d a, int degree) {
  __m128d p = _mm_load_pd(kTaylorPairs.c[degree]);
  for (int j = degree - 1; j >= 0; --j) p = _mm_add_pd(_mm_mul_pd(p, a), _mm_load_pd(kTaylorPairs.c[j]));
  return p;
}

/// expNeg of two arguments.
inline __m128d expNeg2(__m128d a) {
  // Lanes with a >= 700 or NaN are computed on 0 and zeroed at the end (the single version's 0).
  const __m128d live = _mm_cmplt_pd(a, _mm_set1_pd(700.0));
  const __m128d x = _mm_and_pd(a, live);
  const __m128i k = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(x, _mm_set1_pd(kLog2e)), _mm_set1_pd(0.5)));
  const __m128d kd = _mm_cvtepi32_pd(k);
  const __m128d r = _mm_sub_pd(_mm_sub_pd(x, _mm_mul_pd(kd, _mm_set1_pd(kLn2Hi))), _mm_mul_pd(kd, _mm_set1_pd(kLn2Lo)));
  __m128d p = _mm_set1_pd(kTaylor.c[13]);
  for (int j = 12; j >= 0; --j) p = _mm_add_pd(_mm_mul_pd(p, r), _mm_set1_pd(kTaylor.c[j]));
  // 1023 - k (0 < k <= 1010 here, so positive) widened to 64 bits and put into the exponent.
  const __m128i e32 = _mm_sub_epi32(_mm_set1_epi32(1023), k);
  const __m128i e64 = _mm_unpacklo_epi32(e32, _mm_setzero_si128());
  const __m128d scale = _mm_castsi128_pd(_mm_slli_epi64(e64, 52));
  return _mm_and_pd(_mm_mul_pd(p, scale), live);
}

/// Two doubles, as lanes; loads and stores of unaligned pairs.
using Pair = __m128d;
inline Pair loadPair(const double* p) { return _mm_loadu_pd(p); }
inline Pair makePair(double lo, double hi) { return _mm_set_pd(hi, lo); }
inline void storePair(double* p, Pair v) { _mm_storeu_pd(p, v); }
inline Pair mulPair(Pair a, Pair b) { return _mm_mul_pd(a, b); }
inline Pair subPair(Pair a, Pair b) { return _mm_sub_pd(a, b); }
inline Pair addPair(Pair a, Pair b) { return _mm_add_pd(a, b); }
inline Pair coefficientPair(int j) { return _mm_load_pd(kTaylorPairs.c[j]); }
inline double lowOf(Pair v) { return _mm_cvtsd_f64(v); }
inline double highOf(Pair v) { return _mm_cvtsd_f64(_mm_unpackhi_pd(v, v)); }

#else

struct Pair {
  double v[2];
};
inline Pair expNegPoly2(Pair a, int degree) { return {{expNegPoly(a.v[0], degree), expNegPoly(a.v[1], degree)}}; }
inline Pair expNeg2(Pair a) { return {{expNeg(a.v[0]), expNeg(a.v[1])}}; }
inline Pair loadPair(const double* p) { return {{p[0], p[1]}}; }
inline Pair makePair(double lo, double hi) { return {{lo, hi}}; }
inline void storePair(double* p, Pair v) {
  p[0] = v.v[0];
  p[1] = v.v[1];
}
inline Pair mulPair(Pair a, Pair b) { return {{a.v[0] * b.v[0], a.v[1] * b.v[1]}}; }
inline Pair subPair(Pair a, Pair b) { return {{a.v[0] - b.v[0], a.v[1] - b.v[1]}}; }
inline Pair addPair(Pair a, Pair b) { return {{a.v[0] + b.v[0], a.v[1] + b.v[1]}}; }
inline Pair coefficientPair(int j) { return {{kTaylor.c[j], kTaylor.c[j]}}; }
inline double lowOf(Pair v) { return v.v[0]; }
inline double highOf(Pair v) { return v.v[1]; }

#endif

/// expNegPoly2 of N pairs, their Horner chains interleaved: one chain is latency-bound (each step
/// waits for the last one's product and sum), N of them keep the multipliers busy. The same
/// operations lane by lane, so the same bits.
template <int N>
inline void expNegPolyN(const Pair (&a)[N], int degree, Pair (&out)[N]) {
  for (int l = 0; l < N; ++l) out[l] = coefficientPair(degree);
  for (int j = degree - 1; j >= 0; --j) {
    const Pair c = coefficientPair(j);
    for (int l = 0; l < N; ++l) out[l] = addPair(mulPair(out[l], a[l]), c);
  }
}

}  // namespace mfcalib::sim::detail
