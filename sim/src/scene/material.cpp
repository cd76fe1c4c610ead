// Materials at a hit: base colour (factor x bilinear texture, in linear RGB) for the camera, and
// the diffuse LiDAR reflectivity, from the material's extras or from the base colour's luminance.
// extras.lidar_reflectivity is what a scene author means by it: the material's mean reflectivity.
// A texture modulates around that mean (texel luminance over the texture's mean luminance), so a
// dark asphalt texture authored at 0.12 returns 12 % on average and its lighter grains a little more.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "scene/internal.hpp"
#include "scene/texture_filter.hpp"

namespace mfcalib::sim {
namespace detail {
namespace {

const std::array<float, 256>& srgbTable() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[static_cast<size_t>(i)] = srgbToLinear(static_cast<float>(i) / 255.0f);
    return t;
  }();
  return table;
}

}  // namespace

float meanLuminance(const Texture& tex) {
  const auto& lut = srgbTable();
  double sum = 0.0;  // double: a 1024 x 1024 texture sums a million terms
  const size_t n = static_cast<size_t>(tex.width) * static_cast<size_t>(tex.height);
  for (size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = &tex.rgba[i * 4];
    sum += 0.2126 * lut[p[0]] + 0.7152 * lut[p[1]] + 0.0722 * lut[p[2]];
  }
  return n > 0 ? static_cast<float>(sum / static_cast<double>(n)) : 0.0f;
}

std::vector<float> linearTexels(const Texture& tex) {
  const auto& lut = srgbTable();
  const size_t n = static_cast<size_t>(tex.width) * static_cast<size_t>(tex.height);
  std::vector<float> out(4 * n, 0.0f);
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 3; ++c) out[4 * i + c] = lut[tex.rgba[4 * i + c]];
  return out;
}

float srgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}
float srgbToLinear(std::uint8_t v) { return srgbTable()[v]; }

Eigen::Vector3f sampleTexture(const Texture& tex, const Eigen::Vector2f& uv) {
  const auto& lut = srgbTable();
  // Texel centres at (i + 0.5) / size; guard the float->int conversion against huge UVs.
  const float x = std::clamp(uv.x(), -1e6f, 1e6f) * static_cast<float>(tex.width) - 0.5f;
  const float y = std::clamp(uv.y(), -1e6f, 1e6f) * static_cast<float>(tex.height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float ax = x - fx0, ay = y - fy0;
  const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  int xs[2], ys[2];
  texelPair(x0, tex.width, tex.wrap_s, xs);
  texelPair(y0, tex.height, tex.wrap_t, ys);
  const float wx[2] = {1.0f - ax, ax}, wy[2] = {1.0f - ay, ay};
#if defined(__SSE2__)
  if (!tex.linear.empty()) {
    // The loop below, four lanes at a time: the same products and sums in the same order.
    const float w[2][2] = {{wx[0] * wy[0], wx[1] * wy[0]}, {wx[0] * wy[1], wx[1] * wy[1]}};
    return filterLinear(tex, xs, ys, w);
  }
#endif
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  for (int j = 0; j < 2; ++j) {
    const size_t row = static_cast<size_t>(ys[j]) * static_cast<size_t>(tex.width);
    for (int i = 0; i < 2; ++i) {
      const std::uint8_t* p = &tex.rgba[(row + static_cast<size_t>(xs[i])) * 4];
      const float w = wx[i] * wy[j];
      c += w * Eigen::Vector3f(lut[p[0]], lut[p[1]], lut[p[2]]);  // filter in linear space
    }
  }
  return c;
}

}  // namespace detail

Eigen::Vector3f Scene::albedo(const Hit& hit) const {
  if (!hit.hit) return Eigen::Vector3f::Zero();
  const detail::SceneData& d = impl_->data;
  const detail::Material& m = d.materials[hit.material_id];
  Eigen::Vector3f c = m.base_color.head<3>();
  if (m.texture >= 0) c = c.cwiseProduct(detail::sampleTexture(d.textures[static_cast<size_t>(m.texture)], hit.uv));
  return c;
}

bool Scene::textured(const Hit& hit) const {
  return hit.hit && impl_->data.materials[hit.material_id].texture >= 0;
}

namespace {

/// The reflectivity of material m at uv (Scene::reflectivity's definition).
inline float materialReflectivity(const detail::SceneData& d, const detail::Material& m, const Eigen::Vector2f& uv) {
  if (m.texture >= 0 && m.reflectivity_from_texture) {
    const detail::Texture& t = d.textures[static_cast<size_t>(m.texture)];
    // A mean reflectivity over a black texture reads no sample.
    const bool sampled = m.lidar_reflectivity < 0.0f || t.mean_luminance > 1e-6f;
    return detail::texturedReflectivity(m, t, sampled ? detail::sampleTexture(t, uv) : Eigen::Vector3f::Zero());
  }
  const float r = m.lidar_reflectivity >= 0.0f ? m.lidar_reflectivity : detail::luminance(m.base_color.head<3>());
  return std::clamp(r, 0.0f, 1.0f);
}

}  // namespace

float Scene::reflectivity(const Hit& hit, bool* retro) const {
  if (retro != nullptr) *retro = false;
  if (!hit.hit) return 0.0f;
  const detail::SceneData& d = impl_->data;
  const detail::Material& m = d.materials[hit.material_id];
  if (retro != nullptr) *retro = m.retroreflective;
  return materialReflectivity(d, m, hit.uv);
}

void Scene::reflectivities(const Hit* hits, std::size_t count, float* rho, bool* retro) const {
  const detail::SceneData& d = impl_->data;
  // The last untextured material seen and its reflectivity: a pulse's sub-rays mostly end on one.
  std::uint32_t last = 0;
  float last_rho = -1.0f;
#if defined(__SSE2__)
  const detail::Texture* lane_tex[4];
  const detail::Material* lane_material[4];
  const Eigen::Vector2f* lane_uv[4];
  Eigen::Vector3f lane_sample[4];
  std::size_t lane_k[4];
  int lanes = 0;
  // The queued hits' reflectivities; a partial group, or one the lanes cannot take, hit by hit.
  const auto flush = [&] {
    const bool batched = lanes == 4 && detail::sampleTextures4(lane_tex, lane_uv, lane_sample);
    for (int l = 0; l < lanes; ++l)
      rho[lane_k[l]] = batched ? detail::texturedReflectivity(*lane_material[l], *lane_tex[l], lane_sample[l])
                               : materialReflectivity(d, *lane_material[l], *lane_uv[l]);
    lanes = 0;
  };
#endif
  for (std::size_t k = 0; k < count; ++k) {
    const Hit& h = hits[k];
    if (!h.hit) {
      rho[k] = 0.0f;
      retro[k] = false;
      continue;
    }
    const detail::Material& m = d.materials[h.material_id];
    retro[k] = m.retroreflective;
    if (m.texture >= 0 && m.reflectivity_from_texture) {
#if defined(__SSE2__)
      const detail::Texture& t = d.textures[static_cast<size_t>(m.texture)];
      if (!t.linear.empty()) {
        // Queued: four such hits are looked up together (sampleTextures4).
        lane_tex[lanes] = &t;
        lane_material[lanes] = &m;
        lane_uv[lanes] = &h.uv;
        lane_k[lanes] = k;
        if (++lanes == 4) flush();
        continue;
      }
#endif
      rho[k] = materialReflectivity(d, m, h.uv);
      continue;
    }
    if (!(last_rho >= 0.0f) || h.material_id != last) {
      last = h.material_id;
      last_rho = materialReflectivity(d, m, h.uv);
    }
    rho[k] = last_rho;
  }
#if defined(__SSE2__)
  flush();
#endif
}

}  // namespace mfcalib::sim
