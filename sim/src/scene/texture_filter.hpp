#pragma once
// The bilinear texture filter's pieces shared by sampleTexture and the batched reflectivities
// (material.cpp): texel indices under a wrap mode, the LiDAR's luminance and reflectivity of a
// textured material, and the four-lane lookups of Scene::reflectivities, which give each hit the
// bits sampleTexture's scalar code gives it.
#include <algorithm>
#include <cstddef>

#include <Eigen/Core>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "scene/internal.hpp"

namespace mfcalib::sim::detail {

/// Texel index for a continuous texel coordinate under a wrap mode.
inline int wrapIndex(int i, int n, Wrap wrap) {
  switch (wrap) {
    case Wrap::kClamp: return std::clamp(i, 0, n - 1);
    case Wrap::kMirror: {
      const int period = 2 * n;
      int m = i % period;
      if (m < 0) m += period;
      return m < n ? m : period - 1 - m;
    }
    case Wrap::kRepeat:
    default: {
      int m = i % n;
      return m < 0 ? m + n : m;
    }
  }
}

/// The texel indices of i and i + 1 under a wrap mode: inside the texture (the common case) they
/// are i and i + 1 whatever the mode; a repeating texture wraps i + 1 from i's index without a
/// second division; the others take wrapIndex.
inline void texelPair(int i, int n, Wrap wrap, int out[2]) {
  if (i >= 0 && i + 1 < n) {
    out[0] = i;
    out[1] = i + 1;
  } else if (wrap == Wrap::kRepeat) {
    out[0] = wrapIndex(i, n, wrap);
    out[1] = out[0] + 1 == n ? 0 : out[0] + 1;
  } else {
    out[0] = wrapIndex(i, n, wrap);
    out[1] = wrapIndex(i + 1, n, wrap);
  }
}

/// Rec. 709 luminance of linear RGB (the LiDAR sees brightness, not hue).
inline float luminance(const Eigen::Vector3f& rgb) { return 0.2126f * rgb.x() + 0.7152f * rgb.y() + 0.0722f * rgb.z(); }

/// The LiDAR reflectivity of a textured material (reflectivity_from_texture) whose texture t reads
/// `sample` (linear RGB) at the hit: the material's mean reflectivity modulated by the sample's
/// luminance relative to the texture's mean (a black texture has nothing to modulate by: the mean
/// as it is), or without a mean the luminance of the base colour times the sample; in [0, 1].
inline float texturedReflectivity(const Material& m, const Texture& t, const Eigen::Vector3f& sample) {
  float r;
  if (m.lidar_reflectivity >= 0.0f) {
    r = m.lidar_reflectivity;
    if (t.mean_luminance > 1e-6f) r *= luminance(sample) / t.mean_luminance;
  } else {
    r = luminance(m.base_color.head<3>().cwiseProduct(sample));
  }
  return std::clamp(r, 0.0f, 1.0f);
}

#if defined(__SSE2__)
/// The bilinear sum of the four linear texels (columns xs, rows ys) with weights w[j][i] = wx[i] *
/// wy[j], from zero, in the order j = 0, 1 and i = 0, 1 (sampleTexture's).
inline Eigen::Vector3f filterLinear(const Texture& t, const int xs[2], const int ys[2], const float w[2][2]) {
  __m128 acc = _mm_setzero_ps();
  for (int j = 0; j < 2; ++j) {
    const std::size_t row = static_cast<std::size_t>(ys[j]) * static_cast<std::size_t>(t.width);
    for (int i = 0; i < 2; ++i) {
      const __m128 texel = _mm_loadu_ps(&t.linear[(row + static_cast<std::size_t>(xs[i])) * 4]);
      acc = _mm_add_ps(acc, _mm_mul_ps(_mm_set1_ps(w[j][i]), texel));
    }
  }
  alignas(16) float c[4];
  _mm_store_ps(c, acc);
  return {c[0], c[1], c[2]};
}

/// std::floor of four floats within +-2^30: the truncation, less one where it rounded up, with the
/// sign of a zero kept (floor(-0) = -0), so that the fractions below have the scalar bits.
inline __m128 floorLanes(__m128 x) {
  const __m128 t = _mm_cvtepi32_ps(_mm_cvttps_epi32(x));
  const __m128 f = _mm_sub_ps(t, _mm_and_ps(_mm_cmpgt_ps(t, x), _mm_set1_ps(1.0f)));
  const __m128 zero_sign = _mm_and_ps(_mm_cmpeq_ps(f, _mm_setzero_ps()), _mm_and_ps(x, _mm_set1_ps(-0.0f)));
  return _mm_or_ps(f, zero_sign);
}

/// std::clamp(v, lo, hi) lane by lane: v < lo ? lo : (hi < v ? hi : v) (a NaN stays NaN).
inline __m128 clampLanes(__m128 v, __m128 lo, __m128 hi) {
  const __m128 below = _mm_cmplt_ps(v, lo), above = _mm_cmplt_ps(hi, v);
  const __m128 upper = _mm_or_ps(_mm_and_ps(above, hi), _mm_andnot_ps(above, v));
  return _mm_or_ps(_mm_and_ps(below, lo), _mm_andnot_ps(below, upper));
}

/// sampleTexture at four hits (texture tex[l] at uv[l]) into out[l], with its operations in its
/// order: the coordinates, floors and weights four lanes at a time, each lane's texels as in
/// sampleTexture (Scene::reflectivities' batched lookups). False, and nothing written, when a
/// lane's coordinate is not finite or beyond +-2^30 texels: those lanes need sampleTexture's own
/// conversions.
inline bool sampleTextures4(const Texture* const tex[4], const Eigen::Vector2f* const uv[4], Eigen::Vector3f out[4]) {
  alignas(16) float us[4], vs[4], ws[4], hs[4];
  for (int l = 0; l < 4; ++l) {
    us[l] = uv[l]->x();
    vs[l] = uv[l]->y();
    ws[l] = static_cast<float>(tex[l]->width);
    hs[l] = static_cast<float>(tex[l]->height);
  }
  const __m128 lo = _mm_set1_ps(-1e6f), hi = _mm_set1_ps(1e6f), half = _mm_set1_ps(0.5f), one = _mm_set1_ps(1.0f);
  const __m128 x = _mm_sub_ps(_mm_mul_ps(clampLanes(_mm_load_ps(us), lo, hi), _mm_load_ps(ws)), half);
  const __m128 y = _mm_sub_ps(_mm_mul_ps(clampLanes(_mm_load_ps(vs), lo, hi), _mm_load_ps(hs)), half);
  const __m128 limit = _mm_set1_ps(1073741824.0f), abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const __m128 ok =
      _mm_and_ps(_mm_cmplt_ps(_mm_and_ps(x, abs_mask), limit), _mm_cmplt_ps(_mm_and_ps(y, abs_mask), limit));
  if (_mm_movemask_ps(ok) != 0xf) return false;  // NaN or huge: cmplt is false
  const __m128 fx = floorLanes(x), fy = floorLanes(y);
  const __m128 ax = _mm_sub_ps(x, fx), ay = _mm_sub_ps(y, fy);
  const __m128 wx0 = _mm_sub_ps(one, ax), wy0 = _mm_sub_ps(one, ay);
  alignas(16) float w00[4], w10[4], w01[4], w11[4];
  alignas(16) int x0[4], y0[4];
  _mm_store_ps(w00, _mm_mul_ps(wx0, wy0));
  _mm_store_ps(w10, _mm_mul_ps(ax, wy0));
  _mm_store_ps(w01, _mm_mul_ps(wx0, ay));
  _mm_store_ps(w11, _mm_mul_ps(ax, ay));
  _mm_store_si128(reinterpret_cast<__m128i*>(x0), _mm_cvttps_epi32(fx));
  _mm_store_si128(reinterpret_cast<__m128i*>(y0), _mm_cvttps_epi32(fy));
  for (int l = 0; l < 4; ++l) {
    const Texture& t = *tex[l];
    int xs[2], ys[2];
    texelPair(x0[l], t.width, t.wrap_s, xs);
    texelPair(y0[l], t.height, t.wrap_t, ys);
    const float w[2][2] = {{w00[l], w10[l]}, {w01[l], w11[l]}};  // [j][i] = wx[i] * wy[j]
    out[l] = filterLinear(t, xs, ys, w);
  }
  return true;
}

#endif

}  // namespace mfcalib::sim::detail
