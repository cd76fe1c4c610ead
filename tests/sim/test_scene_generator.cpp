// Scene generator: determinism and size of the bundled scenes, the rig, loading through sim::Scene,
// the edge analysis on a hand-built scene with known answers, and the edge mix each kind claims.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

#include "../../sim/src/scene_generator/internal.hpp"  // SceneBuilder, for the analytic edge test
#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/scene.hpp"
#include "mfcalib/sim/scene_generator.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;
using namespace mfcalib::sim;

namespace {

std::vector<std::uint8_t> readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Seeds of the edge-mix claims: 1 and 2 as the kinds are, 3 with population variation.
constexpr std::uint64_t kVariedSeed = 3;

const SceneEdgeStats& statsFor(const std::string& kind, std::uint64_t seed) {
  static std::map<std::pair<std::string, std::uint64_t>, SceneEdgeStats> cache;
  auto key = std::make_pair(kind, seed);
  auto it = cache.find(key);
  if (it == cache.end()) {
    SceneGeneratorOptions o;
    o.kind = kind;
    o.seed = seed;
    o.vary = seed == kVariedSeed;
    it = cache.emplace(key, analyzeEdges(generateScene(o))).first;
  }
  return it->second;
}

}  // namespace

TEST(SceneGenerator, BundledScenesRegenerateByteIdenticallyAndAreSmall) {
  const fs::path dir = fs::path(MFCALIB_SOURCE_DIR) / "scenes";
  int bundled = 0;
  for (const SceneKindInfo& k : sceneKinds()) {
    if (!k.bundled) continue;
    ++bundled;
    SCOPED_TRACE(k.name);
    SceneGeneratorOptions o;
    o.kind = k.name;
    const std::vector<std::uint8_t> bytes = encodeGlb(generateScene(o));
    EXPECT_LT(bytes.size(), 250u * 1000u);
    EXPECT_EQ(bytes, encodeGlb(generateScene(o)));  // same options, same bytes
    const fs::path file = dir / (k.name + ".glb");
    ASSERT_TRUE(fs::exists(file)) << file << " missing: run `mfcalib scene --bundled -o scenes`";
    EXPECT_EQ(fs::file_size(file), bytes.size());
    EXPECT_TRUE(readBytes(file) == bytes) << file << " differs from its kind + seed 1";
  }
  EXPECT_EQ(bundled, 8);  // Table 1's scenes (docs/validation.md)
}

TEST(SceneGenerator, AnotherSeedGivesAnotherArrangement) {
  for (const char* kind : {"office", "lab", "street"}) {
    SceneGeneratorOptions a, b;
    a.kind = b.kind = kind;
    b.seed = 2;
    EXPECT_NE(encodeGlb(generateScene(a)), encodeGlb(generateScene(b))) << kind;
  }
}

TEST(SceneGenerator, RigIsAnAviaBesideACamera) {
  SceneGeneratorOptions o;
  o.kind = "corridor";
  const GeneratedScene s = generateScene(o);
  const Isometry3d T = s.T_camera_lidar();
  const double offset = T.inverse().translation().norm();  // camera centre in the LiDAR frame
  EXPECT_GT(offset, 0.05);
  EXPECT_LT(offset, 0.10);
  // Camera z (optical axis) nearly along the LiDAR x (forward), rotation small but not zero.
  const Eigen::Vector3d axis = T.inverse().linear().col(2);
  const double angle = std::acos(axis.dot(Eigen::Vector3d::UnitX())) * 180.0 / M_PI;
  EXPECT_GT(angle, 0.5);
  EXPECT_LT(angle, 3.0);
}

TEST(SceneGenerator, EveryKindLoadsThroughTheSimulatorWithTheSameRig) {
  // Named for this process: support/test_main.cpp removes it at exit.
  const fs::path dir = fs::temp_directory_path() / ("mfcalib_scenegen_load_" + std::to_string(::getpid()));
  for (const SceneKindInfo& k : sceneKinds()) {
    const std::string kind = k.name;
    SCOPED_TRACE(kind);
    SceneGeneratorOptions o;
    o.kind = kind;
    o.vary = !k.bundled;  // the new kinds as a population draws them
    const GeneratedScene g = generateScene(o);
    const fs::path file = dir / (kind + ".glb");
    const SceneWriteResult w = writeSceneGlb(g, file);
    Scene scene = Scene::load(file);
    ASSERT_TRUE(scene.rig().valid);
    EXPECT_EQ(scene.stats().triangles, w.triangles);
    EXPECT_GE(scene.stats().materials, g.materials.size());  // the loader may add its default material
    EXPECT_LE(scene.stats().materials, g.materials.size() + 1);
    EXPECT_TRUE(scene.stats().warnings.empty()) << scene.stats().warnings.front();
    const Isometry3d dT = scene.rig().T_camera_lidar().inverse() * g.T_camera_lidar();
    EXPECT_LT(dT.translation().norm(), 1e-6);
    EXPECT_LT(so3Log(dT.linear()).norm(), 1e-6);
    EXPECT_NEAR(scene.rig().camera_yfov, 2.0 * std::atan(512.0 / g.camera_fx), 1e-9);
  }
}

TEST(SceneGenerator, WallReflectivityMatchesTheTargetThroughTheTexture) {
  // degenerate: the wall material targets 0.6 mean reflectivity through a noisy plaster texture.
  SceneGeneratorOptions o;
  o.kind = "degenerate";
  const fs::path file = fs::temp_directory_path() / ("mfcalib_scenegen_refl_" + std::to_string(::getpid())) / "wall.glb";
  const GeneratedScene g = generateScene(o);
  writeSceneGlb(g, file);
  const Scene scene = Scene::load(file);
  const Eigen::Vector3d o_w = g.T_world_lidar.translation();
  double sum = 0.0;
  int n = 0;
  for (int i = -20; i <= 20; ++i) {
    Ray r;
    r.origin = o_w.cast<float>();
    r.direction = Eigen::Vector3f(0.5f * static_cast<float>(i) / 20.0f, 0.0f, -1.0f);  // a horizontal fan
    Hit h;
    scene.intersect(&r, &h, 1);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.distance * std::abs(r.direction.normalized().z()), 8.0, 0.01);
    const float refl = scene.reflectivity(h);
    if (refl > 0.3f) {  // skip the painted stripes
      sum += refl;
      ++n;
    }
  }
  ASSERT_GT(n, 10);
  EXPECT_NEAR(sum / n, 0.6, 0.06);
}

TEST(SceneGenerator, EdgeAnalysisOfACubeOnTheGround) {
  // A 2 m cube turned 45 degrees, 8 m ahead, LiDAR at 1.5 m (below the top face): two faces
  // visible. Expected: 1 convex crease (front corner, 2 m), concave creases along the two visible
  // bottom edges (2 x 2 m), silhouettes at the two side corners and the two visible top edges (4 x 2 m).
  GeneratedScene s;
  gen::SceneBuilder b(&s);
  const int m = b.addMaterial("grey", {0.5, 0.5, 0.5}, -1, 0.5);
  b.quad("ground", gen::at(-40, 0, 60), {80, 0, 0}, {0, 0, 63}, m);
  b.box("cube", gen::at(0, 1, 8), {1, 1, 1}, m, M_PI / 4);
  gen::placeRig(&s, gen::at(0, 1.5, 0), 0.0);
  EdgeAnalysisOptions opt;
  opt.sample_spacing_m = 0.02;
  const SceneEdgeStats st = analyzeEdges(s, opt);
  EXPECT_EQ(st.crease_convex.edges, 1u);
  EXPECT_NEAR(st.crease_convex.length_m, 2.0, 0.15);
  EXPECT_EQ(st.crease_concave.edges, 2u);
  EXPECT_NEAR(st.crease_concave.length_m, 4.0, 0.3);
  EXPECT_EQ(st.silhouette.edges, 4u);
  EXPECT_NEAR(st.silhouette.length_m, 8.0, 0.5);
  EXPECT_EQ(st.texture.edges, 0u);
}

TEST(SceneGenerator, EdgeAnalysisOfAPole) {
  // A vertical pole 6 m ahead, 4 m tall: two contour silhouettes, but only the part of it inside
  // the camera's view (vertical half-angle atan(512/1100) = 25 deg) above and below the rig.
  GeneratedScene s;
  gen::SceneBuilder b(&s);
  const int m = b.addMaterial("grey", {0.5, 0.5, 0.5}, -1, 0.5);
  b.quad("ground", gen::at(-40, 0, 60), {80, 0, 0}, {0, 0, 63}, m);
  b.cylinder("pole", gen::at(0, 0, 6), gen::at(0, 4, 6), 0.05, m);
  gen::placeRig(&s, gen::at(0, 1.5, 0), 0.0);
  const SceneEdgeStats st = analyzeEdges(s);
  const double half = 6.0 * 512.0 / 1100.0;  // visible half height at 6 m
  const double visible = std::min(4.0, 1.5 + half) - std::max(0.0, 1.5 - half);
  EXPECT_NEAR(st.silhouette.length_m, 2.0 * visible, 0.3);
  EXPECT_LT(st.creaseLength(), 0.2);
}

TEST(SceneGenerator, EachKindHasTheEdgeMixItClaims) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SceneEdgeStats& office = statsFor("office", seed);
    EXPECT_GT(office.creaseLength(), 30.0);
    EXPECT_GT(office.creaseLength(), 0.45 * office.totalLength());
    EXPECT_GT(office.creaseLength(), office.silhouette.length_m);
    EXPECT_EQ(office.constrained_dof, 6);

    const SceneEdgeStats& corridor = statsFor("corridor", seed);
    EXPECT_GT(corridor.texture.length_m, 1.5 * corridor.creaseLength());
    EXPECT_GT(corridor.texture.length_m, corridor.silhouette.length_m);
    EXPECT_EQ(corridor.constrained_dof, 6);

    const SceneEdgeStats& lab = statsFor("lab", seed);
    EXPECT_GT(lab.silhouette.length_m, lab.creaseLength() + lab.texture.length_m);
    EXPECT_EQ(lab.constrained_dof, 6);

    const SceneEdgeStats& facade = statsFor("facade", seed);
    EXPECT_GT(facade.creaseLength(), 20.0);
    EXPECT_GT(facade.texture.length_m, 20.0);
    EXPECT_GT(facade.silhouette.length_m, 5.0);
    EXPECT_EQ(facade.constrained_dof, 6);

    const SceneEdgeStats& street = statsFor("street", seed);
    EXPECT_GT(street.texture.length_m, street.creaseLength());
    EXPECT_GT(street.silhouette.length_m, street.creaseLength());
    EXPECT_EQ(street.constrained_dof, 6);

    const SceneEdgeStats& open = statsFor("open", seed);
    EXPECT_LT(open.creaseLength(), 0.15 * open.totalLength());
    EXPECT_GT(open.texture.length_m, 20.0);
    EXPECT_GT(open.silhouette.length_m, 10.0);
    EXPECT_EQ(open.constrained_dof, 6);

    const SceneEdgeStats& degenerate = statsFor("degenerate", seed);
    EXPECT_LT(degenerate.constrained_dof, 6);
    EXPECT_LT(degenerate.constraint_eigenvalues(0), 1e-6);

    const SceneEdgeStats& beam = statsFor("beam", seed);
    EXPECT_GT(beam.silhouette.length_m, 10.0);
    EXPECT_EQ(beam.constrained_dof, 6);

    // lot: ground paint first, far poles second, hardly a crease.
    const SceneEdgeStats& lot = statsFor("lot", seed);
    EXPECT_GT(lot.texture.length_m, 0.5 * lot.totalLength());
    EXPECT_GT(lot.silhouette.length_m, 50.0);
    EXPECT_LT(lot.creaseLength(), 0.03 * lot.totalLength());
    EXPECT_EQ(lot.constrained_dof, 6);

    // vegetation: silhouettes in front of foliage.
    const SceneEdgeStats& vegetation = statsFor("vegetation", seed);
    EXPECT_GT(vegetation.silhouette.length_m, 0.7 * vegetation.totalLength());
    EXPECT_LT(vegetation.creaseLength(), 0.1 * vegetation.totalLength());
    EXPECT_EQ(vegetation.constrained_dof, 6);

    // low_texture: no texture edge at all and few edges overall, yet 6 constrained directions.
    const SceneEdgeStats& low_texture = statsFor("low_texture", seed);
    EXPECT_EQ(low_texture.texture.edges, 0u);
    EXPECT_LT(low_texture.totalLength(), 0.75 * office.totalLength());
    EXPECT_GT(low_texture.creaseLength(), 15.0);
    EXPECT_EQ(low_texture.constrained_dof, 6);

    // low_contrast: texture edges are a minority, and weak (checked on the candidates below).
    const SceneEdgeStats& low_contrast = statsFor("low_contrast", seed);
    EXPECT_LT(low_contrast.texture.length_m, 0.35 * low_contrast.totalLength());
    EXPECT_GT(low_contrast.creaseLength(), 15.0);
    EXPECT_EQ(low_contrast.constrained_dof, 6);
  }
}

TEST(SceneGenerator, LowContrastStepsAreSmallInBothSensors) {
  for (bool vary : {false, true}) {
    SceneGeneratorOptions o;
    o.kind = "low_contrast";
    o.vary = vary;
    const GeneratedScene s = generateScene(o);
    double max_contrast = 0.0, lo = 1.0, hi = 0.0;
    for (const FeatureEdge& e : s.edges)
      if (e.kind == FeatureEdge::Kind::kTexture) max_contrast = std::max(max_contrast, e.contrast);
    for (const GenMaterial& m : s.materials) {
      lo = std::min(lo, m.lidar_reflectivity);
      hi = std::max(hi, m.lidar_reflectivity);
    }
    EXPECT_GT(max_contrast, 0.05);
    EXPECT_LT(max_contrast, 0.2);  // other kinds' paint: 0.5-0.9
    EXPECT_GT(lo, 0.0);
    EXPECT_LT(hi / lo, 1.4);       // every surface within -15 % / +25 % of one reflectivity
  }
  EXPECT_LT(sceneKind("low_contrast").exposure_scale, 0.5);
}

TEST(SceneGenerator, VegetationIsMostlyFoliage) {
  // Leaf cards hold most triangles, and they carry no candidate edge.
  SceneGeneratorOptions o;
  o.kind = "vegetation";
  const GeneratedScene s = generateScene(o);
  std::size_t leaf_tris = 0;
  std::vector<bool> leafy(s.meshes.size(), false);
  for (size_t i = 0; i < s.meshes.size(); ++i)
    if (s.meshes[i].name == "tree_crown" || s.meshes[i].name == "bush") {
      leafy[i] = true;
      leaf_tris += s.meshes[i].indices.size() / 3;
    }
  EXPECT_GT(leaf_tris, s.triangleCount() / 2);
  for (const FeatureEdge& e : s.edges) EXPECT_FALSE(leafy[static_cast<size_t>(e.mesh)]);
}

TEST(SceneGenerator, VariationChangesMaterialsAndKeepsTheBaseDraws) {
  // Variation draws from its own stream: the street's sign posts (base draws) stay where they
  // were, while the asphalt gets an authored reflectivity and the road another width.
  SceneGeneratorOptions a;
  a.kind = "street";
  SceneGeneratorOptions b = a;
  b.vary = true;
  const GeneratedScene sa = generateScene(a), sb = generateScene(b);
  auto material = [](const GeneratedScene& s, const std::string& name) {
    for (const GenMaterial& m : s.materials)
      if (m.name == name) return m;
    throw Error("no material " + name);
  };
  EXPECT_LT(material(sa, "asphalt").lidar_reflectivity, 0.0);  // its texture's luminance
  EXPECT_GE(material(sb, "asphalt").lidar_reflectivity, 0.03);
  EXPECT_LE(material(sb, "asphalt").lidar_reflectivity, 0.15);
  auto heights = [](const GeneratedScene& s) {
    std::vector<float> h;
    for (const GenMesh& m : s.meshes)
      if (m.name == "sign_pole") h.push_back(m.positions.front().y());
    return h;
  };
  EXPECT_FALSE(heights(sa).empty());
  EXPECT_EQ(heights(sa), heights(sb));
}

TEST(SceneGenerator, BeamSilhouettesAreHorizontal) {
  // Every depth-discontinuous sample of the beam scene lies on an upper board edge: horizontal.
  SceneGeneratorOptions o;
  o.kind = "beam";
  GeneratedScene s = generateScene(o);
  std::vector<FeatureEdge> kept;
  for (const FeatureEdge& e : s.edges)
    if (e.kind != FeatureEdge::Kind::kTexture && std::abs((e.b - e.a).normalized().y()) > 0.1) kept.push_back(e);
  s.edges = kept;  // only the non-horizontal geometric candidates
  EXPECT_LT(analyzeEdges(s).silhouette.length_m, 0.2);
}

TEST(SceneGenerator, RejectsBadOptions) {
  SceneGeneratorOptions o;
  o.kind = "castle";
  EXPECT_THROW(generateScene(o), Error);
  o.kind = "office";
  o.size = 3.0;
  EXPECT_THROW(generateScene(o), Error);
  o.size = 1.0;
  o.texture_size = 8;
  EXPECT_THROW(generateScene(o), Error);
  EdgeAnalysisOptions e;
  e.sample_spacing_m = 0.0;
  EXPECT_THROW(e.check(), Error);
}
