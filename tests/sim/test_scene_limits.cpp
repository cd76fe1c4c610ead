// The scene loader's limits (sim/src/scene/internal.hpp), on scenes written in the test: external
// files confined to the scene's folder, JSON nesting checked before tinygltf recurses, one parent
// per node, counts backed by bytes (overflow-safe), coordinates within range, the flattened
// triangle budget, scenes nothing can be seen in, and zero-scaled sensors.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gltf_test_util.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/scene.hpp"

namespace {

using mfcalib::Error;
using mfcalib::sim::Scene;
using mfcalib::test::GltfBuilder;
using mfcalib::test::quadMesh;
namespace fs = std::filesystem;

GltfBuilder wallScene() {
  GltfBuilder b;
  b.addNode("wall", b.addMesh(quadMesh({-2, -2, 5}, {4, 0, 0}, {0, 4, 0})));
  b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  return b;
}

std::string loadError(const fs::path& file) {
  try {
    Scene::load(file);
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << "does not name the file: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  return "";
}

class SceneLimits : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = mfcalib::test::testDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_F(SceneLimits, ExternalFilesMustLieInsideTheScenesFolder) {
  fs::create_directories(dir_ / "scene/sub");
  std::ofstream(dir_ / "secret.bin") << std::string(64, 's');
  wallScene().write(dir_ / "scene/base.gltf");
  std::ifstream in(dir_ / "scene/base.gltf");
  const nlohmann::json base = nlohmann::json::parse(in);
  for (const std::string uri : {"../secret.bin", "sub/../../secret.bin", "sub/../../../../../../../../etc/passwd"}) {
    nlohmann::json j = base;
    j["buffers"].push_back({{"uri", uri}, {"byteLength", 64}});
    std::ofstream(dir_ / "scene/s.gltf") << j.dump();
    EXPECT_NE(loadError(dir_ / "scene/s.gltf").find("leads outside the scene's folder"), std::string::npos) << uri;
  }
  // A link inside the folder that leads out of it is refused too; a file inside loads.
  nlohmann::json j = base;
  j["buffers"].push_back({{"uri", "sub/link.bin"}, {"byteLength", 64}});
  std::ofstream(dir_ / "scene/s.gltf") << j.dump();
  fs::create_symlink(dir_ / "secret.bin", dir_ / "scene/sub/link.bin");
  EXPECT_NE(loadError(dir_ / "scene/s.gltf").find("leads outside the scene's folder"), std::string::npos);
  fs::remove(dir_ / "scene/sub/link.bin");
  fs::copy_file(dir_ / "secret.bin", dir_ / "scene/sub/link.bin");
  EXPECT_EQ(loadError(dir_ / "scene/s.gltf"), "");
}

TEST_F(SceneLimits, DeepExtrasAreRefusedBeforeTinygltfRecurses) {
  GltfBuilder b = wallScene();
  b.write(dir_ / "deep.gltf");
  std::ifstream in(dir_ / "deep.gltf");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("\"asset\"");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "\"extras\": " + std::string(100000, '[') + std::string(100000, ']') + ", ");
  std::ofstream(dir_ / "deep.gltf") << text;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(loadError(dir_ / "deep.gltf").find("nested deeper than 64 levels"), std::string::npos);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
}

TEST_F(SceneLimits, NodesFormATree) {
  GltfBuilder b = wallScene();
  const int a = b.addNode("a"), c = b.addNode("b");
  const int shared = b.addNode("shared", 0, Eigen::Isometry3d::Identity(), a);
  b.model.nodes[static_cast<size_t>(c)].children.push_back(shared);  // a second parent
  b.write(dir_ / "dag.glb");
  EXPECT_NE(loadError(dir_ / "dag.glb").find("has two parents"), std::string::npos);
}

TEST_F(SceneLimits, CountsMustBeBackedByBytesWithoutWrapping) {
  GltfBuilder b = wallScene();
  b.model.bufferViews[0].byteStride = 16;
  b.model.accessors[0].count = (std::size_t{1} << 60) + 1;  // 16 * (count - 1) + 12 wraps to 12
  b.write(dir_ / "wrap.glb");
  EXPECT_NE(loadError(dir_ / "wrap.glb").find("read past the end of its buffer"), std::string::npos);
  GltfBuilder n = wallScene();
  n.model.accessors[0].bufferView = -1;
  n.model.accessors[0].count = 30000000;
  n.write(dir_ / "noview.glb");
  EXPECT_NE(loadError(dir_ / "noview.glb").find("no bufferView"), std::string::npos);
}

TEST_F(SceneLimits, CoordinatesBeyondAMillionMetresAreRefused) {
  GltfBuilder far = wallScene();
  far.model.nodes[1].translation = {1e30, 0, 0};  // the lidar node
  far.write(dir_ / "far_lidar.glb");
  EXPECT_NE(loadError(dir_ / "far_lidar.glb").find("lidar node is 1e+30 m from the origin"), std::string::npos);
  GltfBuilder big = wallScene();
  big.model.nodes[0].scale = {1e30, 1, 1};
  big.model.nodes[0].rotation.clear();
  big.write(dir_ / "far_vertex.glb");
  EXPECT_NE(loadError(dir_ / "far_vertex.glb").find("a vertex lies"), std::string::npos);
}

TEST_F(SceneLimits, InstancesBeyondTheTriangleBudgetAreRefusedBeforeAnyCopy) {
  GltfBuilder b;
  GltfBuilder::MeshSpec spec;
  for (int i = 0; i < 3000; ++i) {  // 1000 triangles
    spec.positions.emplace_back(static_cast<float>(i % 37), static_cast<float>(i % 11), 5.0f + 0.01f * static_cast<float>(i));
  }
  const int mesh = b.addMesh(spec);
  for (int i = 0; i < 2200; ++i) b.addNode("copy" + std::to_string(i), mesh);  // 2.2 M triangles in a ~60 KB file
  b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  b.write(dir_ / "instances.glb");
  ASSERT_LT(fs::file_size(dir_ / "instances.glb"), 262144u);
  EXPECT_NE(loadError(dir_ / "instances.glb").find("the scene flattens to 2200000 triangles"), std::string::npos);
}

TEST_F(SceneLimits, CopiesStackedInOnePlaceAreRefusedByTheirRayCost) {
  // 1000 copies of a closed box (12 triangles) at one place: 12,000 triangles, far under the triangle
  // budget, but a ray from inside crosses 1000 surfaces, one through it from outside 2000.
  GltfBuilder b;
  GltfBuilder::MeshSpec box;
  const float c[8][3] = {{-1, -1, 4}, {1, -1, 4}, {1, 1, 4}, {-1, 1, 4}, {-1, -1, 6}, {1, -1, 6}, {1, 1, 6}, {-1, 1, 6}};
  for (int i = 0; i < 8; ++i) box.positions.emplace_back(c[i][0], c[i][1], c[i][2]);
  box.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 3, 6, 2, 3, 7, 6, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
  const int mesh = b.addMesh(box);
  for (int i = 0; i < 1000; ++i) b.addNode("copy" + std::to_string(i), mesh);
  b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  b.write(dir_ / "stacked.glb");
  EXPECT_NE(loadError(dir_ / "stacked.glb").find("surfaces on average"), std::string::npos);
  // One box: a ray from inside crosses one surface, from outside two; far under the limit.
  GltfBuilder one;
  one.addNode("box", one.addMesh(box));
  one.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  one.write(dir_ / "one.glb");
  const Scene s = Scene::load(dir_ / "one.glb");
  EXPECT_GT(s.stats().mean_surfaces_per_ray, 0.0);
  EXPECT_LT(s.stats().mean_surfaces_per_ray, 3.0);
}

TEST_F(SceneLimits, ScenesThatCannotBeSeenAndZeroScaledSensorsAreRefused) {
  GltfBuilder flat;
  GltfBuilder::MeshSpec spec;
  spec.positions.assign(6, Eigen::Vector3f(1, 2, 3));  // two triangles of zero area
  flat.addNode("dot", flat.addMesh(spec));
  flat.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  flat.write(dir_ / "degenerate.glb");
  EXPECT_NE(loadError(dir_ / "degenerate.glb").find("all 2 triangles are degenerate"), std::string::npos);
  GltfBuilder zero = wallScene();
  zero.model.nodes[1].scale = {0, 0, 0};
  zero.write(dir_ / "zero.glb");
  EXPECT_NE(loadError(dir_ / "zero.glb").find("lidar node (or a parent) is scaled to zero"), std::string::npos);
}

TEST_F(SceneLimits, OnlyRegularFilesAreLoaded) {
  ASSERT_EQ(::mkfifo((dir_ / "pipe.glb").c_str(), 0644), 0);
  EXPECT_NE(loadError(dir_ / "pipe.glb").find("named pipe"), std::string::npos);
  fs::create_symlink("/dev/zero", dir_ / "zero.glb");
  EXPECT_NE(loadError(dir_ / "zero.glb").find("character device"), std::string::npos);
  fs::create_directories(dir_ / "folder.glb");
  EXPECT_NE(loadError(dir_ / "folder.glb").find("is a folder"), std::string::npos);
}
