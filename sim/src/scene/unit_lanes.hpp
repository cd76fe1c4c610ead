#pragma once
// Private: the unit vectors of a packet's 16 lanes (Scene::intersect, scene.cpp), four lanes at a
// time. Every ray's direction and every hit's geometric normal is normalised: a square root and
// three divisions each, which four lanes share one packed instruction for. The packed instructions
// (sqrtps, divps, mulps, addps) round each lane exactly
// as their scalar forms do, and the sums are taken in Eigen's order for a 3-vector's squaredNorm
// (x^2 + (y^2 + z^2)), so every lane gets the bits the scalar code gives
// (tests/sim/test_simd_paths.cpp compares them).
#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace mfcalib::sim::detail {

constexpr std::size_t kLanes16 = 16;

/// For each of the 16 lanes: n2 = x^2 + (y^2 + z^2) and, scaled by 1 / sqrt(n2) (divisions),
/// the unit vector in place. Lanes whose n2 is not positive and finite hold what the division
/// gives (the caller ignores them).
inline void normaliseLanes(float* x, float* y, float* z, float* n2) {
#if defined(__SSE2__)
  for (std::size_t k = 0; k < kLanes16; k += 4) {
    const __m128 X = _mm_loadu_ps(x + k), Y = _mm_loadu_ps(y + k), Z = _mm_loadu_ps(z + k);
    const __m128 s = _mm_add_ps(_mm_mul_ps(X, X), _mm_add_ps(_mm_mul_ps(Y, Y), _mm_mul_ps(Z, Z)));
    _mm_storeu_ps(n2 + k, s);
    const __m128 len = _mm_sqrt_ps(s);
    _mm_storeu_ps(x + k, _mm_div_ps(X, len));
    _mm_storeu_ps(y + k, _mm_div_ps(Y, len));
    _mm_storeu_ps(z + k, _mm_div_ps(Z, len));
  }
#else
  for (std::size_t k = 0; k < kLanes16; ++k) {
    n2[k] = x[k] * x[k] + (y[k] * y[k] + z[k] * z[k]);
    const float len = __builtin_sqrtf(n2[k]);
    x[k] /= len;
    y[k] /= len;
    z[k] /= len;
  }
#endif
}

}  // namespace mfcalib::sim::detail
