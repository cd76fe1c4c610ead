// Scene loading and ray queries against scenes written in the test: exact hit distances, the node
// hierarchy, accessor layouts, the rig, texture sampling, reflectivity, and every bad-scene message.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>

#include "gltf_test_util.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/sim/scene.hpp"

namespace {

using mfcalib::Error;
using mfcalib::sim::Hit;
using mfcalib::sim::Ray;
using mfcalib::sim::Scene;
using mfcalib::sim::SceneLoadOptions;
using mfcalib::test::GltfBuilder;
using mfcalib::test::quadMesh;
namespace fs = std::filesystem;

Eigen::Isometry3d pose(double ax, double ay, double az, double angle, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d(ax, ay, az).normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

/// A 4 x 4 m quad in the plane z = z0 (world), centred on the z axis, facing +z.
GltfBuilder planeScene(float z0, int material = -1) {
  GltfBuilder b;
  b.addNode("plane", b.addMesh(quadMesh({-2, -2, z0}, {4, 0, 0}, {0, 4, 0}, material)));
  b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  return b;
}

Hit castOne(const Scene& s, const Eigen::Vector3f& o, const Eigen::Vector3f& d) {
  Ray r;
  r.origin = o;
  r.direction = d;
  Hit h;
  s.intersect(&r, &h, 1);
  return h;
}

std::string loadError(const fs::path& file, const SceneLoadOptions& opt = {}) {
  try {
    Scene::load(file, opt);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, TriangleAtExactDistanceGltfAndGlb) {
  const fs::path dir = mfcalib::test::testDir("scene_exact");
  for (const char* name : {"plane.gltf", "plane.glb"}) {
    planeScene(-5.0f).write(dir / name);
    const Scene s = Scene::load(dir / name);
    EXPECT_EQ(s.stats().triangles, 2u);
    EXPECT_EQ(s.stats().instances, 1u);
    ASSERT_EQ(s.objectNames().size(), 2u);
    EXPECT_EQ(s.objectNames()[1], "plane");
    // A batch of 37 rays: two full packets and a remainder traced one by one, unnormalised directions.
    std::vector<Ray> rays(37);
    for (size_t i = 0; i < rays.size(); ++i) {
      const float x = -1.5f + 0.08f * static_cast<float>(i);
      rays[i].origin = Eigen::Vector3f(0.1f, 0.2f, 0.0f);
      rays[i].direction = 3.0f * Eigen::Vector3f(x, 0.3f, -5.0f);  // hits (0.1 + x, 0.5, -5)
    }
    rays[36].direction = Eigen::Vector3f(0, 0, 1);  // away from the plane: a miss
    std::vector<Hit> hits(rays.size());
    s.intersect(rays.data(), hits.data(), rays.size());
    for (size_t i = 0; i + 1 < rays.size(); ++i) {
      ASSERT_TRUE(hits[i].hit) << i;
      const float expected = Eigen::Vector3f(rays[i].direction / 3.0f).norm();
      EXPECT_NEAR(hits[i].distance, expected, 1e-5f) << i;
      EXPECT_NEAR(hits[i].normal.z(), 1.0f, 1e-6f);  // facing the ray (which travels along -z)
      EXPECT_EQ(hits[i].object_id, 1u);
    }
    EXPECT_FALSE(hits[36].hit);
    EXPECT_EQ(hits[36].object_id, 0u);
    // Shadow rays: blocked through the plane, free when stopped short of it (tfar).
    Ray seg = rays[0];
    std::vector<Ray> segs = {seg, seg};
    segs[1].tfar = 1.0f;
    bool blocked[2];
    s.occluded(segs.data(), blocked, 2);
    EXPECT_TRUE(blocked[0]);
    EXPECT_FALSE(blocked[1]);
    // From behind, the normal flips to face the ray.
    const Hit back = castOne(s, {0, 0, -10}, {0, 0, 1});
    ASSERT_TRUE(back.hit);
    EXPECT_NEAR(back.distance, 5.0f, 1e-5f);
    EXPECT_NEAR(back.normal.z(), -1.0f, 1e-6f);
    EXPECT_TRUE(s.bounds().contains(Eigen::Vector3f(0, 0, -5)));
  }
}

// Invalid rays inside a packet, and packets shorter than 16: every lane Embree must not trace is
// marked inactive in the ray itself. On an AVX2 CPU Embree 3.13 emulates 16-wide packets by its ray
// stream, which ignores the valid mask; a NaN lane there used to abort the process (Debian's Embree
// asserts on it) during a 30 s beam-scene capture.
TEST(Scene, InvalidRaysAndShortPacketsAreMissesWithoutDisturbingTheirNeighbours) {
  const fs::path dir = mfcalib::test::testDir("scene_invalid_rays");
  planeScene(-5.0f).write(dir / "plane.glb");
  const Scene s = Scene::load(dir / "plane.glb");
  const float nan = std::nanf("");
  for (size_t count : {5u, 16u, 21u}) {
    std::vector<Ray> rays(count);
    for (size_t i = 0; i < count; ++i) {
      rays[i].origin = Eigen::Vector3f(0.0f, 0.0f, 0.0f);
      rays[i].direction = Eigen::Vector3f(0.01f * static_cast<float>(i), 0.0f, -1.0f);
    }
    rays[1].origin.x() = nan;                              // non-finite origin
    rays[2].direction = Eigen::Vector3f::Zero();           // no direction
    rays[3].tnear = nan;                                   // NaN interval
    rays[4].tnear = 2.0f, rays[4].tfar = 1.0f;             // empty interval
    if (count > 6) rays[6].direction.y() = nan;            // non-finite direction
    std::vector<Hit> hits(count);
    s.intersect(rays.data(), hits.data(), count);
    std::unique_ptr<bool[]> blocked(new bool[count]);
    s.occluded(rays.data(), blocked.get(), count);
    for (size_t i = 0; i < count; ++i) {
      const bool invalid = (i >= 1 && i <= 4) || (count > 6 && i == 6);
      EXPECT_EQ(hits[i].hit, !invalid) << count << " rays, ray " << i;
      EXPECT_EQ(blocked[i], !invalid) << count << " rays, ray " << i;
      if (!invalid) {
        EXPECT_NEAR(hits[i].distance, Eigen::Vector3f(rays[i].direction).norm() * 5.0f, 1e-4f) << i;
      }
    }
  }
}

TEST(Scene, NodeHierarchyTrsAndMatrix) {
  const fs::path dir = mfcalib::test::testDir("scene_hierarchy");
  for (bool as_matrix : {false, true}) {
    GltfBuilder b;
    // Parent: rotate 90 deg about y and translate; child: translate 3 m along its parent's x.
    const Eigen::Isometry3d Tp = pose(0, 1, 0, M_PI / 2, {1, 2, 3});
    const Eigen::Isometry3d Tc = pose(1, 0, 0, 0.0, {3, 0, 0});
    const int parent = b.addNode("parent", -1, Tp, -1, as_matrix);
    // The mesh: a quad in the child's x-y plane (z = 0) around its origin.
    b.addNode("child", b.addMesh(quadMesh({-1, -1, 0}, {2, 0, 0}, {0, 2, 0})), Tc, parent, as_matrix);
    b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
    const fs::path file = dir / (as_matrix ? "m.glb" : "trs.glb");
    b.write(file);
    const Scene s = Scene::load(file);
    const Eigen::Isometry3d T = Tp * Tc;
    const Eigen::Vector3d centre = T.translation();  // (1, 2, 0) after the rotation: x -> -z
    EXPECT_NEAR(centre.z(), 0.0, 1e-12);
    const Eigen::Vector3d n = T.linear().col(2);
    // Cast from 7 m along the plane normal: distance 7.
    const Eigen::Vector3d o = centre + 7.0 * n;
    const Hit h = castOne(s, o.cast<float>(), (-n).cast<float>());
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.distance, 7.0f, 1e-5f);
    EXPECT_NEAR(std::abs(h.normal.cast<double>().dot(n)), 1.0, 1e-6);
    EXPECT_EQ(s.objectNames()[h.object_id], "child");
  }
}

TEST(Scene, IndexTypesNonIndexedAndStridedAccessors) {
  const fs::path dir = mfcalib::test::testDir("scene_accessors");
  GltfBuilder b;
  int k = 0;
  auto add = [&](int index_type, bool indexed, bool interleaved) {
    auto q = quadMesh({-0.4f, -0.4f, -2.0f - static_cast<float>(k)}, {0.8f, 0, 0}, {0, 0.8f, 0});
    q.index_type = index_type;
    q.interleaved = interleaved;
    if (!indexed) {  // expand to 6 vertices
      GltfBuilder::MeshSpec e = q;
      e.positions.clear();
      e.uvs.clear();
      for (auto i : q.indices) {
        e.positions.push_back(q.positions[i]);
        e.uvs.push_back(q.uvs[i]);
      }
      e.indices.clear();
      q = e;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 2.0 * k;  // side by side along x
    b.addNode("q" + std::to_string(k), b.addMesh(q), T);
    ++k;
  };
  add(TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true, false);
  add(TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true, true);
  add(TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, true, false);
  add(TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false, true);
  b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  b.write(dir / "acc.gltf");
  const Scene s = Scene::load(dir / "acc.gltf");
  EXPECT_EQ(s.stats().triangles, 8u);
  for (int i = 0; i < k; ++i) {
    const Hit h = castOne(s, {2.0f * i + 0.2f, 0.1f, 0.0f}, {0, 0, -1});
    ASSERT_TRUE(h.hit) << i;
    EXPECT_NEAR(h.distance, 2.0f + i, 1e-5f) << i;
    EXPECT_EQ(h.object_id, static_cast<uint32_t>(i + 1));
    // UV at (0.2 + 0.4, 0.1 + 0.4) / 0.8 across the quad.
    EXPECT_NEAR(h.uv.x(), 0.75f, 1e-5f) << i;
    EXPECT_NEAR(h.uv.y(), 0.625f, 1e-5f) << i;
  }
}

TEST(Scene, RigFromNodesAndYaml) {
  const fs::path dir = mfcalib::test::testDir("scene_rig");
  const Eigen::Isometry3d T_world_lidar = pose(0.3, 1, 0.2, 0.7, {0.5, 1.5, -0.2});
  const Eigen::Isometry3d T_world_camera = pose(-0.2, 0.4, 1, 1.9, {0.6, 1.4, -0.1});
  GltfBuilder b = planeScene(-5.0f);
  b.model.nodes.erase(b.model.nodes.begin() + 1, b.model.nodes.end());
  b.model.scenes[0].nodes = {0};
  // Sensors under a transformed parent, the camera carrying a glTF camera.
  const Eigen::Isometry3d Tmount = pose(1, 0, 0, -0.4, {0, 1, 0});
  const int mount = b.addNode("mount", -1, Tmount);
  b.addNode("LiDAR", -1, Tmount.inverse() * T_world_lidar, mount);
  Eigen::Isometry3d T_cv_gltf = Eigen::Isometry3d::Identity();
  T_cv_gltf.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  b.addNode("Camera", -1, Tmount.inverse() * T_world_camera * T_cv_gltf, mount, true,
            b.addPerspectiveCamera(0.8, 1.25));
  b.write(dir / "rig.glb");
  const Scene s = Scene::load(dir / "rig.glb");
  ASSERT_TRUE(s.rig().valid);
  const Eigen::Isometry3d expected = T_world_camera.inverse() * T_world_lidar;
  EXPECT_LT((s.rig().T_camera_lidar().matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_DOUBLE_EQ(s.rig().camera_yfov, 0.8);
  EXPECT_DOUBLE_EQ(s.rig().camera_aspect, 1.25);

  // The rig YAML beside the scene wins: camera via T_camera_lidar.
  std::ofstream(dir / "rig.rig.yaml") << "lidar:\n  translation: [1, 2, 3]\n  rotation_xyzw: [0, 0, 0.6, 0.8]\n"
                                         "T_camera_lidar: [0, -1, 0, 0.1,  0, 0, -1, 0.2,  1, 0, 0, 0.3,  0, 0, 0, 1]\n";
  const Scene y = Scene::load(dir / "rig.glb");
  Eigen::Matrix4d M;
  M << 0, -1, 0, 0.1, 0, 0, -1, 0.2, 1, 0, 0, 0.3, 0, 0, 0, 1;
  EXPECT_LT((y.rig().T_camera_lidar().matrix() - M).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(y.rig().T_world_lidar.translation().z(), 3.0, 1e-12);
  EXPECT_NEAR(Eigen::Quaterniond(y.rig().T_world_lidar.linear()).z(), 0.6, 1e-12);

  // A YAML rig for a scene without nodes, camera in the glTF convention.
  GltfBuilder bare;
  bare.addNode("plane", bare.addMesh(quadMesh({-2, -2, -5}, {4, 0, 0}, {0, 4, 0})));
  bare.write(dir / "bare.gltf");
  std::ofstream(dir / "other.yaml") << "lidar: {translation: [0, 0, 0]}\n"
                                       "camera: {translation: [0, 0, 1], frame: gltf}\n";
  SceneLoadOptions opt;
  opt.rig_yaml = dir / "other.yaml";
  const Scene g = Scene::load(dir / "bare.gltf", opt);
  // Camera looks down world -z with y up: a world point (0, 1, -4) is 5 m ahead, 1 m up (cv: y = -1).
  const Eigen::Vector3d p = g.rig().T_world_camera.inverse() * Eigen::Vector3d(0, 1, -4);
  EXPECT_NEAR(p.z(), 5.0, 1e-12);
  EXPECT_NEAR(p.y(), -1.0, 1e-12);
  std::ofstream(dir / "bad.yaml") << "lidar: {translation: [0, 0]}\ncamera: {}\n";
  opt.rig_yaml = dir / "bad.yaml";
  EXPECT_NE(loadError(dir / "bare.gltf", opt).find("lidar.translation must be a list of 3 numbers"), std::string::npos);
}

TEST(Scene, TextureSamplingAndReflectivity) {
  const fs::path dir = mfcalib::test::testDir("scene_texture");
  GltfBuilder b;
  // 2 x 2 texture: sRGB values, top row first.
  const std::vector<uint8_t> rgba = {255, 0, 0, 255, 0, 255, 0, 255,  //
                                     0, 0, 255, 255, 128, 128, 128, 255};
  const int tex = b.addTexture(2, 2, rgba);
  tinygltf::Value::Object ex_refl{{"lidar_reflectivity", tinygltf::Value(0.8)}};
  tinygltf::Value::Object ex_plain{{"lidar_reflectivity", tinygltf::Value(0.3)},
                                   {"retroreflective", tinygltf::Value(true)}};
  tinygltf::Value::Object ex_notex{{"lidar_reflectivity", tinygltf::Value(0.8)},
                                   {"reflectivity_from_texture", tinygltf::Value(false)}};
  const int m_tex = b.addMaterial({1, 1, 1, 1}, tex, ex_refl);
  const int m_plain = b.addMaterial({0.2, 0.4, 0.6, 1}, -1, ex_plain);
  const int m_colour = b.addMaterial({0.2, 0.4, 0.6, 1});
  const int m_notex = b.addMaterial({0.5, 0.5, 0.5, 1}, tex, ex_notex);
  int k = 0;
  for (int m : {m_tex, m_plain, m_colour, m_notex}) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 3.0 * k++;
    // Quad spanning x, y in [0, 2] at z = -1; uv = (x, y) / 2, so v grows with y.
    b.addNode("m" + std::to_string(m), b.addMesh(quadMesh({0, 0, -1}, {2, 0, 0}, {0, 2, 0}, m)), T);
  }
  b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  b.write(dir / "tex.glb");
  const Scene s = Scene::load(dir / "tex.glb");
  EXPECT_EQ(s.stats().textures, 1u);
  EXPECT_TRUE(s.stats().warnings.empty()) << s.stats().warnings.front();
  auto srgb = [](double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
  // Texel centres: uv (0.25, 0.25) = texel (0, 0) red; (0.75, 0.75) = texel (1, 1) grey 128.
  const Hit red = castOne(s, {0.5f, 0.5f, 0}, {0, 0, -1});
  const Hit grey = castOne(s, {1.5f, 1.5f, 0}, {0, 0, -1});
  ASSERT_TRUE(red.hit && grey.hit);
  EXPECT_NEAR(red.uv.x(), 0.25f, 1e-6f);
  EXPECT_LT((s.albedo(red) - Eigen::Vector3f(1, 0, 0)).norm(), 1e-5f);
  EXPECT_NEAR(s.albedo(grey).x(), srgb(128 / 255.0), 1e-5);
  // Half way between texel (0, 0) red and (1, 0) green: the linear average.
  const Hit mid = castOne(s, {1.0f, 0.5f, 0}, {0, 0, -1});
  EXPECT_LT((s.albedo(mid) - Eigen::Vector3f(0.5f, 0.5f, 0)).norm(), 1e-5f);
  // Reflectivity: explicit x texel luminance / the texture's mean (Rec. 709), explicit, from colour,
  // texture ignored.
  const double mean = (0.2126 + 0.7152 + 0.0722 + srgb(128 / 255.0)) / 4.0;
  bool retro = true;
  EXPECT_NEAR(s.reflectivity(red, &retro), 0.8 * 0.2126 / mean, 1e-5);
  EXPECT_FALSE(retro);
  const Hit plain = castOne(s, {3.5f, 0.5f, 0}, {0, 0, -1});
  EXPECT_NEAR(s.reflectivity(plain, &retro), 0.3, 1e-6);
  EXPECT_TRUE(retro);
  const Hit colour = castOne(s, {6.5f, 0.5f, 0}, {0, 0, -1});
  EXPECT_NEAR(s.reflectivity(colour), 0.2126 * 0.2 + 0.7152 * 0.4 + 0.0722 * 0.6, 1e-5);
  const Hit notex = castOne(s, {9.5f, 0.5f, 0}, {0, 0, -1});
  EXPECT_NEAR(s.reflectivity(notex), 0.8, 1e-6);
  EXPECT_LT((s.albedo(notex) - Eigen::Vector3f(0.5f, 0, 0)).norm(), 1e-5f);
}

// ---- bad scenes: each gets its own message ---------------------------------------------------

TEST(SceneBad, NoRig) {
  const fs::path dir = mfcalib::test::testDir("scene_norig");
  GltfBuilder b;
  b.addNode("plane", b.addMesh(quadMesh({-2, -2, -5}, {4, 0, 0}, {0, 4, 0})));
  b.write(dir / "s.glb");
  EXPECT_NE(loadError(dir / "s.glb").find("no sensor rig"), std::string::npos);
  b.addNode("lidar");
  b.write(dir / "s.glb");
  EXPECT_NE(loadError(dir / "s.glb").find("no camera pose"), std::string::npos);
  SceneLoadOptions opt;
  opt.require_rig = false;
  EXPECT_FALSE(Scene::load(dir / "s.glb", opt).rig().valid);
}

TEST(SceneBad, MissingAndUndecodableTextureFallBackToGrey) {
  const fs::path dir = mfcalib::test::testDir("scene_badtex");
  GltfBuilder b = planeScene(-5.0f);
  const int tex = b.addTexture(1, 1, {0, 0, 0, 255}, "paint.png");
  b.model.meshes[0].primitives[0].material = b.addMaterial({1, 1, 1, 1}, tex);
  b.write(dir / "s.gltf", false, /*external_images=*/true);
  mfcalib::Image8 black{1, 1, 4, {0, 0, 0, 255}};
  mfcalib::writeImage8(dir / "paint.png", black);  // the external texture the .gltf refers to
  {
    const Scene ok = Scene::load(dir / "s.gltf");
    EXPECT_TRUE(ok.stats().warnings.empty());
    EXPECT_NEAR(ok.albedo(castOne(ok, {0, 0, 0}, {0, 0, -1})).x(), 0.0f, 1e-6f);
  }
  fs::remove(dir / "paint.png");
  const Scene missing = Scene::load(dir / "s.gltf");
  ASSERT_FALSE(missing.stats().warnings.empty());
  bool found = false;
  for (const auto& w : missing.stats().warnings) found |= w.find("missing") != std::string::npos;
  EXPECT_TRUE(found);
  EXPECT_NEAR(missing.albedo(castOne(missing, {0, 0, 0}, {0, 0, -1})).x(), 0.5f, 0.01f);
  std::ofstream(dir / "paint.png") << "this is not a png";
  const Scene garbage = Scene::load(dir / "s.gltf");
  found = false;
  for (const auto& w : garbage.stats().warnings) found |= w.find("cannot be decoded") != std::string::npos;
  EXPECT_TRUE(found);
  EXPECT_NEAR(garbage.albedo(castOne(garbage, {0, 0, 0}, {0, 0, -1})).x(), 0.5f, 0.01f);
}

TEST(SceneBad, NonTrianglePrimitives) {
  const fs::path dir = mfcalib::test::testDir("scene_points");
  GltfBuilder b = planeScene(-5.0f);
  auto pts = quadMesh({0, 0, -1}, {1, 0, 0}, {0, 1, 0});
  pts.mode = TINYGLTF_MODE_POINTS;
  b.addNode("points", b.addMesh(pts));
  auto lines = pts;
  lines.mode = TINYGLTF_MODE_LINE;
  b.addNode("lines", b.addMesh(lines));
  b.write(dir / "mixed.glb");
  const Scene s = Scene::load(dir / "mixed.glb");
  EXPECT_EQ(s.stats().triangles, 2u);
  ASSERT_EQ(s.stats().warnings.size(), 1u);
  EXPECT_NE(s.stats().warnings[0].find("2 non-triangle primitive(s)"), std::string::npos);
  // Points only: nothing to trace.
  GltfBuilder p;
  p.addNode("points", p.addMesh(pts));
  p.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  p.write(dir / "points.glb");
  EXPECT_NE(loadError(dir / "points.glb").find("no triangle geometry in the default scene (only point/line"),
            std::string::npos);
}

TEST(SceneBad, MalformedJsonTruncatedGlbMissingBinAndRequiredExtension) {
  const fs::path dir = mfcalib::test::testDir("scene_broken");
  std::ofstream(dir / "json.gltf") << "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [ {";
  std::string e = loadError(dir / "json.gltf");
  EXPECT_NE(e.find((dir / "json.gltf").string() + ": cannot load glTF"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);  // one line

  planeScene(-5.0f).write(dir / "full.glb");
  const auto size = fs::file_size(dir / "full.glb");
  fs::copy_file(dir / "full.glb", dir / "cut.glb");
  fs::resize_file(dir / "cut.glb", size / 2);
  e = loadError(dir / "cut.glb");
  EXPECT_NE(e.find((dir / "cut.glb").string() + ": "), std::string::npos) << e;
  EXPECT_FALSE(e.empty());

  planeScene(-5.0f).write(dir / "ext.gltf", /*external_buffers=*/true);
  ASSERT_TRUE(fs::exists(dir / "ext.bin"));
  EXPECT_NO_THROW(Scene::load(dir / "ext.gltf"));
  fs::remove(dir / "ext.bin");
  e = loadError(dir / "ext.gltf");
  EXPECT_NE(e.find("ext.gltf: cannot load glTF"), std::string::npos) << e;
  EXPECT_NE(e.find("ext.bin"), std::string::npos) << e;

  GltfBuilder d = planeScene(-5.0f);
  d.model.extensionsUsed = {"KHR_draco_mesh_compression"};
  d.model.extensionsRequired = {"KHR_draco_mesh_compression"};
  d.write(dir / "draco.glb");
  e = loadError(dir / "draco.glb");
  EXPECT_NE(e.find("requires the glTF extension KHR_draco_mesh_compression"), std::string::npos) << e;

  EXPECT_NE(loadError(dir / "nothing.glb").find("does not exist"), std::string::npos);
  std::ofstream(dir / "scene.obj") << "v 0 0 0\n";
  EXPECT_NE(loadError(dir / "scene.obj").find("not a glTF scene"), std::string::npos);
}

TEST(Scene, BlenderStyleExportLoads) {
  // What Blender's exporter writes by default: y-up, NORMAL + TEXCOORD_0, a "Camera" node carrying a
  // glTF camera, a light through KHR_lights_punctual, KHR_materials_* extensions used, extras on
  // the material (custom properties).
  const fs::path dir = mfcalib::test::testDir("scene_blender");
  GltfBuilder b;
  b.model.asset.generator = "Khronos glTF Blender I/O v3.6.27";
  b.model.extensionsUsed = {"KHR_materials_specular", "KHR_materials_ior", "KHR_lights_punctual"};
  tinygltf::Value::Object extras{{"lidar_reflectivity", tinygltf::Value(0.6)},
                                 {"retroreflective", tinygltf::Value(1)}};
  const int mat = b.addMaterial({0.8, 0.8, 0.8, 1}, -1, extras, "Material");
  b.model.materials[0].extensions["KHR_materials_specular"] =
      tinygltf::Value(tinygltf::Value::Object{{"specularFactor", tinygltf::Value(0.5)}});
  auto q = quadMesh({-1, 0, -1}, {2, 0, 0}, {0, 0, 2}, mat);  // a ground square in x-z (y up)
  b.model.meshes.clear();
  const int mesh = b.addMesh(q);
  const std::vector<float> normals = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
  b.model.meshes[0].primitives[0].attributes["NORMAL"] =
      b.addAccessor(b.addView(normals.data(), normals.size() * 4), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 4);
  b.addNode("Plane", mesh);
  b.addNode("Light", -1, pose(1, 0, 0, -1.0, {0, 5, 0}));
  b.model.nodes.back().extensions["KHR_lights_punctual"] =
      tinygltf::Value(tinygltf::Value::Object{{"light", tinygltf::Value(0)}});
  // Camera 3 m above the ground looking straight down (glTF camera -z -> world -y).
  b.addNode("Camera", -1, pose(1, 0, 0, -M_PI / 2, {0, 3, 0}), -1, false, b.addPerspectiveCamera(0.69, 1.78));
  b.addNode("LiDAR", -1, pose(0, 1, 0, 0.0, {0.1, 3, 0}));
  b.write(dir / "blender.glb");
  const Scene s = Scene::load(dir / "blender.glb");
  EXPECT_EQ(s.stats().triangles, 2u);
  // The camera's optical axis hits the ground 3 m ahead.
  const Eigen::Isometry3d& Tc = s.rig().T_world_camera;
  const Hit h = castOne(s, Tc.translation().cast<float>(), Tc.linear().col(2).cast<float>());
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 3.0f, 1e-5f);
  bool retro = false;
  EXPECT_NEAR(s.reflectivity(h, &retro), 0.6f, 1e-6f);
  EXPECT_TRUE(retro);
}

}  // namespace
