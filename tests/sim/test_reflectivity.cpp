// extras.lidar_reflectivity is what a scene author means by it: the material's mean reflectivity,
// its texture modulating around that mean (scene.hpp, docs/scenes.md). Checked on a hand-made dark
// texture, on the other two rules (no value: the colour; reflectivity_from_texture false: constant),
// and end to end on the generator's asphalt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>

#include "gltf_test_util.hpp"
#include "mfcalib/sim/scene.hpp"
#include "mfcalib/sim/scene_generator.hpp"

using namespace mfcalib;
using namespace mfcalib::sim;
using mfcalib::test::GltfBuilder;
using mfcalib::test::quadMesh;

namespace {

/// A 16 x 16 dark grey texture (sRGB 40-110, linear 2-16 %), from a fixed integer sequence.
std::vector<std::uint8_t> asphaltTexels() {
  std::vector<std::uint8_t> rgba;
  std::uint32_t x = 12345;
  for (int i = 0; i < 16 * 16; ++i) {
    x = x * 1664525u + 1013904223u;
    const auto g = static_cast<std::uint8_t>(40 + (x >> 24) % 71);
    rgba.insert(rgba.end(), {g, g, g, 255});
  }
  return rgba;
}

/// Reflectivities of a 97 x 97 grid of downward rays over the unit quad of object `name`.
std::vector<float> sampleGrid(const Scene& s, float x0) {
  std::vector<float> r;
  for (int i = 0; i < 97; ++i)
    for (int j = 0; j < 97; ++j) {
      Ray ray;
      ray.origin = Eigen::Vector3f(x0 + (i + 0.5f) / 97.0f, (j + 0.5f) / 97.0f, 1.0f);
      ray.direction = Eigen::Vector3f(0, 0, -1);
      Hit h;
      s.intersect(&ray, &h, 1);
      EXPECT_TRUE(h.hit);
      r.push_back(s.reflectivity(h));
    }
  return r;
}

/// One unit quad at z = 0 per material, 2 m apart along x (material i's at x in [2 i, 2 i + 1]),
/// with uv = (x - 2 i, y): one whole texture tile each; written to `file` and loaded.
Scene quadRow(GltfBuilder& b, const std::vector<int>& materials, const std::filesystem::path& file) {
  int k = 0;
  for (int m : materials) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 2.0 * k++;
    b.addNode("q" + std::to_string(m), b.addMesh(quadMesh({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, m)), T);
  }
  b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  b.write(file);
  return Scene::load(file);
}

double mean(const std::vector<float>& v) {
  double sum = 0.0;
  for (float x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

}  // namespace

TEST(Reflectivity, AuthoredValueIsTheMeanOfATexturedMaterial) {
  const auto dir = mfcalib::test::testDir("reflectivity_mean");
  GltfBuilder b;
  const int tex = b.addTexture(16, 16, asphaltTexels(), "", TINYGLTF_TEXTURE_WRAP_REPEAT);
  tinygltf::Value::Object authored{{"lidar_reflectivity", tinygltf::Value(0.12)}};
  tinygltf::Value::Object constant{{"lidar_reflectivity", tinygltf::Value(0.12)},
                                   {"reflectivity_from_texture", tinygltf::Value(false)}};
  const int m_authored = b.addMaterial({1, 1, 1, 1}, tex, authored);
  const int m_colour = b.addMaterial({1, 1, 1, 1}, tex);
  const int m_constant = b.addMaterial({1, 1, 1, 1}, tex, constant);
  const Scene s = quadRow(b, {m_authored, m_colour, m_constant}, dir / "r.glb");

  // Authored 0.12: the surface averages 12 %, and the texture still shows (the grains differ).
  const std::vector<float> a = sampleGrid(s, 0.0f);
  EXPECT_NEAR(mean(a), 0.12, 0.12 * 0.01);
  const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
  EXPECT_GT(*hi / *lo, 2.0);
  // No value: the colour's luminance, i.e. the texture's own mean (linear 2-16 %, about 7 %).
  const std::vector<float> c = sampleGrid(s, 2.0f);
  EXPECT_LT(mean(c), 0.10);
  EXPECT_GT(mean(c), 0.04);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i] / c[i], 0.12 / mean(c), 0.01 * 0.12 / mean(c));
  // reflectivity_from_texture false: 0.12 everywhere.
  for (float r : sampleGrid(s, 4.0f)) EXPECT_NEAR(r, 0.12, 1e-6);
}

TEST(Reflectivity, GeneratedAsphaltReturnsWhatItsMaterialSays) {
  // The lot with variation: its asphalt's authored value (3-15 %) on a dark, noisy texture.
  SceneGeneratorOptions o;
  o.kind = "lot";
  o.vary = true;
  o.seed = 4;
  const GeneratedScene g = generateScene(o);
  double authored = -1.0;
  for (const GenMaterial& m : g.materials)
    if (m.name == "asphalt") authored = m.lidar_reflectivity;
  ASSERT_GE(authored, 0.03);
  ASSERT_LE(authored, 0.15);
  const auto dir = mfcalib::test::testDir("reflectivity_lot");
  writeSceneGlb(g, dir / "lot.glb");
  const Scene s = Scene::load(dir / "lot.glb");
  const auto& names = s.objectNames();
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {  // 0.37 m apart: across many texels of the 2 m tile
      Ray ray;
      ray.origin = Eigen::Vector3f(-11.0f + 0.37f * i, 5.0f, -2.0f - 0.37f * j);
      ray.direction = Eigen::Vector3f(0, -1, 0);
      Hit h;
      s.intersect(&ray, &h, 1);
      if (!h.hit || names[h.object_id] != "lot") continue;  // paint, kerbs, cars
      sum += s.reflectivity(h);
      ++n;
    }
  ASSERT_GT(n, 2000);
  EXPECT_NEAR(sum / n, authored, 0.02 * authored);
}

// Scene::reflectivities filters a pulse's textured hits four at a time (material.cpp): each must
// get the bits Scene::reflectivity gives it alone, whatever its neighbours in the batch (other
// materials, other textures and wrap modes, a hit that missed, a NaN uv the batch hands back to
// the hit-by-hit path, uv at and beyond the tiles' borders, -0).
TEST(Reflectivity, BatchedLookupsGiveEachHitsOwnBits) {
  const auto dir = mfcalib::test::testDir("reflectivity_batch");
  GltfBuilder b;
  const int repeat = b.addTexture(16, 16, asphaltTexels(), "", TINYGLTF_TEXTURE_WRAP_REPEAT);
  std::vector<std::uint8_t> odd;
  for (int i = 0; i < 5 * 3; ++i) odd.insert(odd.end(), {static_cast<std::uint8_t>(17 * i), 200, 30, 255});
  const int mirror = b.addTexture(5, 3, odd, "", TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT);
  const int clamp = b.addTexture(5, 3, odd, "", TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
  tinygltf::Value::Object authored{{"lidar_reflectivity", tinygltf::Value(0.12)}};
  tinygltf::Value::Object bright{{"lidar_reflectivity", tinygltf::Value(0.9)}};
  const std::vector<int> materials = {b.addMaterial({1, 1, 1, 1}, repeat, authored),
                                      b.addMaterial({0.7, 0.5, 0.3, 1}, repeat),
                                      b.addMaterial({1, 1, 1, 1}, mirror, bright),
                                      b.addMaterial({0.4, 0.9, 0.6, 1}, clamp),
                                      b.addMaterial({0.2, 0.4, 0.6, 1})};
  const Scene s = quadRow(b, materials, dir / "b.glb");
  // One hit on each quad, whose material the batch then keeps with other uvs.
  std::vector<Hit> kinds;
  for (int q = 0; q < static_cast<int>(materials.size()); ++q) {
    Ray ray;
    ray.origin = Eigen::Vector3f(2.0f * q + 0.5f, 0.5f, 1.0f);
    ray.direction = Eigen::Vector3f(0, 0, -1);
    Hit h;
    s.intersect(&ray, &h, 1);
    ASSERT_TRUE(h.hit);
    kinds.push_back(h);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> special = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f / 16, 1e-30f, -1e-30f, 0.9999999f, 3.0f, -7.25f,
                                      1e6f, -1e6f, 1e9f, -3e38f, std::numeric_limits<float>::infinity(), nan};
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uv(-3.0f, 3.0f);
  std::vector<Hit> batch;
  for (int i = 0; i < 4000; ++i) {
    Hit h = kinds[rng() % kinds.size()];
    if (rng() % 29 == 0) h = Hit{};  // a sub-ray that missed
    const bool edge = rng() % 4 == 0;
    const float u = edge ? special[rng() % special.size()] : uv(rng);
    const float v = edge ? special[rng() % special.size()] : uv(rng);
    h.uv = Eigen::Vector2f(u, v);
    batch.push_back(h);
  }
  std::vector<float> rho(batch.size());
  std::unique_ptr<bool[]> retro(new bool[batch.size()]);
  // Every length from 1 to 9 (partial groups of four at the end), then the whole batch.
  for (std::size_t n = 1; n <= batch.size(); n = n < 9 ? n + 1 : batch.size()) {
    s.reflectivities(batch.data(), n, rho.data(), retro.get());
    for (std::size_t i = 0; i < n; ++i) {
      const float alone = s.reflectivity(batch[i]);
      if (std::isnan(alone)) {
        EXPECT_TRUE(std::isnan(rho[i])) << i;
      } else {
        EXPECT_EQ(std::memcmp(&alone, &rho[i], sizeof(float)), 0)
            << "hit " << i << " of " << n << ": uv " << batch[i].uv.transpose() << " material " << batch[i].material_id
            << ": " << rho[i] << " batched, " << alone << " alone";
      }
    }
    if (n == batch.size()) break;
  }
}
