// Scene populations (scene_population.hpp): a seed gives the same member and the same scene bytes
// every time; the draws cover the documented ranges; every drawn lens is valid and has the drawn
// field of view; members survive JSON; restricting kinds or models leaves the other draws alone;
// and simulating a member gives a capture with the member's rig, camera and LiDAR.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/scene.hpp"
#include "mfcalib/sim/scene_population.hpp"

using namespace mfcalib;
using namespace mfcalib::sim;

namespace {

/// The members of seeds 1..n with default options, drawn once for the whole file.
const std::vector<PopulationMember>& members(int n = 1000) {
  static const std::vector<PopulationMember> all = [n] {
    std::vector<PopulationMember> v;
    for (int s = 1; s <= n; ++s) v.push_back(drawMember(PopulationOptions{}, static_cast<std::uint64_t>(s)));
    return v;
  }();
  return all;
}

/// Angle between the rays through the left and right image edges (through the principal point).
double measuredHfovDeg(const CameraModel& c) {
  Eigen::Vector3d left, right;
  EXPECT_TRUE(c.unproject({-0.5, c.cy}, &left));
  EXPECT_TRUE(c.unproject({c.width - 0.5, c.cy}, &right));
  return std::acos(std::clamp(left.normalized().dot(right.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

/// Every pixel corner on the image border unprojects to a ray in front of the camera.
bool borderUnprojects(const CameraModel& c) {
  for (int i = 0; i <= 32; ++i) {
    const double u = -0.5 + c.width * i / 32.0, v = -0.5 + c.height * i / 32.0;
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(u, -0.5), Eigen::Vector2d(u, c.height - 0.5),
                                      Eigen::Vector2d(-0.5, v), Eigen::Vector2d(c.width - 0.5, v)}) {
      Eigen::Vector3d ray;
      if (!c.unproject(px, &ray) || !(ray.z() > 0.0)) return false;
    }
  }
  return true;
}

}  // namespace

TEST(Population, SeedGivesTheSameMemberAndTheSameSceneBytes) {
  for (std::uint64_t seed : {1ull, 77ull, 123456789ull, 0xFFFFFFFFFFFFFFFFull}) {
    SCOPED_TRACE(seed);
    const PopulationMember a = drawMember(PopulationOptions{}, seed), b = drawMember(PopulationOptions{}, seed);
    EXPECT_EQ(a.toJson(), b.toJson());
    EXPECT_NE(a.toJson(), drawMember(PopulationOptions{}, seed + 1).toJson());
  }
  for (std::uint64_t seed : {3ull, 4ull}) {
    const PopulationMember m = drawMember(PopulationOptions{}, seed);
    SCOPED_TRACE(m.scene.kind);
    EXPECT_EQ(encodeGlb(generateMember(m)), encodeGlb(generateMember(drawMember(PopulationOptions{}, seed))));
  }
}

TEST(Population, SeedFromStringIsStableAndNeverATuningSeed) {
  // Fixed values (checked against an independent FNV-1a + splitmix64 finaliser): a CI gate drawn
  // from a commit hash must draw the same population on every machine.
  EXPECT_EQ(seedFromString(""), 0x552D3FB62B3C344Full);
  EXPECT_EQ(seedFromString("3f9c2ab"), 0x32B7A05CCE245C8Aull);
  std::set<std::uint64_t> seen;
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t s = seedFromString("eval-" + std::to_string(i));
    EXPECT_FALSE(isTuningSeed(s));
    seen.insert(s);
  }
  EXPECT_EQ(seen.size(), 20000u);
  EXPECT_TRUE(isTuningSeed(1) && isTuningSeed(1000) && !isTuningSeed(0) && !isTuningSeed(1001));
}

TEST(Population, DrawsCoverTheirDocumentedRanges) {
  const PopulationOptions o;
  std::map<std::string, int> kinds, models, lenses;
  std::set<std::pair<int, int>> sizes;
  double b_min = 1e9, b_max = 0.0, fov_min = 1e9, fov_max = 0.0, mount_max = 0.0;
  int below_geometric_mean = 0, fov_below_60 = 0;
  for (const PopulationMember& m : members()) {
    const GeneratorRig& r = m.scene.rig;
    const SceneKindInfo& k = sceneKind(m.scene.kind);
    ++kinds[m.scene.kind];
    ++models[m.lidar_model];
    ++lenses[m.distortion];
    EXPECT_FALSE(k.hopeless) << "the degenerate kind belongs in a hopeless set of its own";
    EXPECT_TRUE(m.scene.vary);
    EXPECT_GE(m.scene.size, 0.8);
    EXPECT_LE(m.scene.size, 1.25);
    EXPECT_LT(m.scene.seed, 1ull << 31);
    // Rig
    EXPECT_GE(r.height_offset_m, o.height_offset_min_m);
    EXPECT_LE(r.height_offset_m, o.height_offset_max_m);
    EXPECT_LE(std::abs(r.tilt_offset_deg), o.max_tilt_offset_deg);
    const double b = m.baselineM();
    EXPECT_GE(b, 0.03 * (1 - 1e-12));
    EXPECT_LE(b, 1.5 * (1 + 1e-12));
    b_min = std::min(b_min, b);
    b_max = std::max(b_max, b);
    below_geometric_mean += b < std::sqrt(0.03 * 1.5) ? 1 : 0;
    const Eigen::Vector3d& c = r.camera_in_lidar_m;
    EXPECT_LE(std::abs(c.y()), k.max_camera_lateral_m + 1e-12) << m.scene.kind;
    EXPECT_LE(c.z(), k.max_camera_up_m + 1e-12) << m.scene.kind;
    EXPECT_GE(c.z(), -k.max_camera_down_m - 1e-12) << m.scene.kind;
    EXPECT_LE(r.mount_rotation_deg.norm(), o.max_mount_rotation_deg + 1e-9);
    mount_max = std::max(mount_max, r.mount_rotation_deg.norm());
    // Camera
    sizes.insert({r.image_width, r.image_height});
    EXPECT_GE(m.hfov_deg, 40.0);
    EXPECT_LE(m.hfov_deg, 120.0);
    fov_min = std::min(fov_min, m.hfov_deg);
    fov_max = std::max(fov_max, m.hfov_deg);
    fov_below_60 += m.hfov_deg < 60.0 ? 1 : 0;
    EXPECT_NEAR(r.camera_fx, 0.5 * r.image_width / std::tan(0.5 * m.hfov_deg * M_PI / 180.0), 1e-9);
    const double scale = k.exposure_scale;
    EXPECT_GE(m.exposure, 0.3 * scale * (1 - 1e-12));
    EXPECT_LE(m.exposure, 1.2 * scale * (1 + 1e-12));
    EXPECT_GE(m.full_well_e, 4000.0);
    EXPECT_LE(m.full_well_e, 40000.0);
    EXPECT_GE(m.read_noise_e, 2.0);
    EXPECT_LE(m.read_noise_e, 20.0);
    // LiDAR: Livox models accumulate 30 s, spinning ones one sweep.
    const LidarModel& lm = lidarModel(m.lidar_model);
    if (lm.kind == LidarModel::Kind::kSpinning) EXPECT_NEAR(m.integration_time_s, 1.0 / lm.rotation_hz, 1e-12);
    else EXPECT_EQ(m.integration_time_s, 30.0);
    EXPECT_GE(m.capture_seed, 1u);
  }
  const int n = static_cast<int>(members().size());
  // Every kind but the hopeless one, every model, every lens and every size, each near uniform.
  EXPECT_EQ(kinds.size(), sceneKinds().size() - 1);
  for (const auto& [name, count] : kinds) EXPECT_NEAR(count, n / 11.0, 0.4 * n / 11.0) << name;
  EXPECT_EQ(models.size(), lidarModelNames().size());
  for (const auto& [name, count] : models) EXPECT_NEAR(count, n / 8.0, 0.4 * n / 8.0) << name;
  EXPECT_EQ(lenses.size(), 4u);
  EXPECT_EQ(sizes.size(), kImageSizes.size());
  // Ranges reached: baselines from 3 cm to 1.5 m (log-uniform: half below the geometric mean; the
  // free-space clip only shortens), fields of view from 40 to 120 degrees (uniform).
  EXPECT_LT(b_min, 0.035);
  EXPECT_GT(b_max, 1.35);
  EXPECT_NEAR(static_cast<double>(below_geometric_mean) / n, 0.53, 0.07);
  EXPECT_LT(fov_min, 41.0);
  EXPECT_GT(fov_max, 119.0);
  EXPECT_NEAR(static_cast<double>(fov_below_60) / n, 0.25, 0.05);
  EXPECT_GT(mount_max, 9.5);
}

TEST(Population, EveryLensIsValidAndHasTheDrawnField) {
  for (size_t i = 0; i < 300; ++i) {
    const PopulationMember& m = members()[i];
    SCOPED_TRACE(m.toJson());
    const CameraModel c = makeSimulatedCamera(simulateOptionsFor(m).camera, 0.0);
    EXPECT_EQ(distortionModelName(c.model), m.distortion);
    EXPECT_EQ(c.fx, m.focal_px);
    EXPECT_TRUE(borderUnprojects(c));
    EXPECT_NEAR(measuredHfovDeg(c), m.hfov_deg, 0.3);
  }
  // The extreme draws at the extreme fields, wide and narrow images: still valid, still distorted.
  for (const char* model : {"plumb_bob", "rational_polynomial", "equidistant"})
    for (double fov : {40.0, 120.0})
      for (const auto& size : {std::array<int, 2>{640, 480}, std::array<int, 2>{1920, 1080}})
        for (double d : {0.0, 0.999}) {
          SCOPED_TRACE(std::string(model) + " " + std::to_string(fov) + " deg, draws " + std::to_string(d));
          const CameraModel c = populationLens(model, size[0], size[1], fov, {d, d, d, d, d, d});
          EXPECT_TRUE(borderUnprojects(c));
          EXPECT_NEAR(measuredHfovDeg(c), fov, 0.3);
          EXPECT_GT(std::abs(c.distortion[0]) + std::abs(c.distortion[1]), 0.0);
        }
}

TEST(Population, CameraSitsInFreeSpace) {
  // The baseline's clip to the kind's free space: no camera inside or against a wall, floor,
  // ceiling or object (12 cm clear in 26 directions), and nothing between it and the LiDAR.
  const auto dir = std::filesystem::temp_directory_path() / ("mfcalib_population_free_" + std::to_string(::getpid()));
  for (size_t i = 0; i < 80; ++i) {
    PopulationMember m = members()[i];
    SCOPED_TRACE(m.toJson());
    m.scene.texture_size = 64;  // geometry is what counts here
    writeSceneGlb(generateMember(m), dir / "s.glb");
    const Scene s = Scene::load(dir / "s.glb");
    const Eigen::Vector3f c = s.rig().T_world_camera.translation().cast<float>();
    const Eigen::Vector3f l = s.rig().T_world_lidar.translation().cast<float>();
    for (int k = 0; k < 27; ++k) {
      const Eigen::Vector3f d(static_cast<float>(k % 3 - 1), static_cast<float>((k / 3) % 3 - 1),
                              static_cast<float>(k / 9 - 1));
      if (k == 13) continue;  // (0, 0, 0)
      Ray r;
      r.origin = c;
      r.direction = d.normalized();
      Hit h;
      s.intersect(&r, &h, 1);
      EXPECT_TRUE(!h.hit || h.distance > 0.12f) << "direction " << k;
    }
    Ray r;
    r.origin = l;
    r.direction = (c - l).normalized();
    r.tfar = (c - l).norm();
    bool blocked = true;
    s.occluded(&r, &blocked, 1);
    EXPECT_FALSE(blocked);
  }
  std::filesystem::remove_all(dir);
}

TEST(Population, MemberSurvivesJson) {
  for (size_t i = 0; i < 20; ++i) {
    const PopulationMember& m = members()[i];
    EXPECT_EQ(PopulationMember::fromJson(m.toJson()).toJson(), m.toJson());
  }
  const PopulationMember big = drawMember(PopulationOptions{}, seedFromString("a string"));  // a 64-bit seed
  EXPECT_EQ(PopulationMember::fromJson(big.toJson()).seed, big.seed);
  const std::string good = members()[0].toJson();
  auto error = [](const std::string& text) {
    try {
      PopulationMember::fromJson(text, "m.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("{").find("m.json"), std::string::npos);
  std::string missing = good;
  missing.erase(missing.find("\"lidar_model\""), missing.find("\"integration_time_s\"") - missing.find("\"lidar_model\""));
  EXPECT_NE(error(missing).find("lidar_model"), std::string::npos);
  std::string bad_kind = good;
  const size_t k = bad_kind.find("\"kind\": \"") + 9;
  bad_kind.replace(k, bad_kind.find('"', k) - k, "castle");
  EXPECT_NE(error(bad_kind).find("castle"), std::string::npos);
}

TEST(Population, RestrictingKindsOrModelsKeepsTheOtherDraws) {
  PopulationOptions only;
  only.kinds = {"lot"};
  only.lidar_models = {"avia", "spin64"};
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const PopulationMember a = drawMember(only, seed);
    const PopulationMember& b = members()[seed - 1];
    EXPECT_EQ(a.scene.kind, "lot");
    EXPECT_TRUE(a.lidar_model == "avia" || a.lidar_model == "spin64");
    EXPECT_EQ(a.scene.seed, b.scene.seed);
    EXPECT_EQ(a.hfov_deg, b.hfov_deg);
    EXPECT_EQ(a.distortion, b.distortion);
    EXPECT_EQ(a.coefficients, b.coefficients);
    EXPECT_EQ(a.scene.rig.mount_rotation_deg, b.scene.rig.mount_rotation_deg);
    EXPECT_EQ(a.capture_seed, b.capture_seed);
  }
}

TEST(Population, IntegrationPolicies) {
  PopulationOptions o;
  o.integration = IntegrationPolicy::kFixed;
  o.fixed_integration_s = 4.0;
  for (std::uint64_t s = 1; s <= 30; ++s) EXPECT_EQ(drawMember(o, s).integration_time_s, 4.0);
  o.integration = IntegrationPolicy::kRange;
  o.integration_min_s = 0.5;
  o.integration_max_s = 20.0;
  for (std::uint64_t s = 1; s <= 200; ++s) {
    const PopulationMember m = drawMember(o, s);
    const LidarModel& lm = lidarModel(m.lidar_model);
    if (lm.kind == LidarModel::Kind::kSpinning) {
      const double sweeps = m.integration_time_s * lm.rotation_hz;
      EXPECT_NEAR(sweeps, std::round(sweeps), 1e-9);
      EXPECT_GE(sweeps, 1.0 - 1e-9);
    }
    EXPECT_GE(m.integration_time_s, 0.5 - 0.05);  // spinning: rounded to whole 0.1 s sweeps
    EXPECT_LE(m.integration_time_s, 20.0 + 0.05);
  }
  EXPECT_EQ(parseIntegrationPolicy("range"), IntegrationPolicy::kRange);
  EXPECT_THROW(parseIntegrationPolicy("forever"), Error);
}

TEST(Population, OptionsAreChecked) {
  auto bad = [](auto edit) {
    PopulationOptions o;
    edit(o);
    EXPECT_THROW(o.check(), Error);
    EXPECT_THROW(drawMember(o, 1), Error);
  };
  bad([](PopulationOptions& o) { o.kinds = {"castle"}; });
  bad([](PopulationOptions& o) { o.lidar_models = {"hdl999"}; });
  bad([](PopulationOptions& o) { o.distortion_models = {"fisheye62"}; });
  bad([](PopulationOptions& o) { o.baseline_min_m = 0.0; });
  bad([](PopulationOptions& o) { o.hfov_max_deg = 200.0; });
  bad([](PopulationOptions& o) { o.integration_max_s = 0.01; });
  bad([](PopulationOptions& o) { o.height_offset_max_m = 2.0; });
  PopulationOptions hopeless;
  hopeless.kinds = {"degenerate"};  // allowed when asked for: the hopeless set of its own
  EXPECT_EQ(drawMember(hopeless, 5).scene.kind, "degenerate");
}

TEST(Population, SimulatingAMemberGivesItsCapture) {
  PopulationOptions o;
  o.kinds = {"low_texture"};  // few triangles, no textures: quick to write and trace
  o.lidar_models = {"spin16"};
  o.image_scale = 0.25;
  const PopulationMember m = drawMember(o, 11);
  const auto dir = std::filesystem::temp_directory_path() / ("mfcalib_population_" + std::to_string(::getpid()));
  writeSceneGlb(generateMember(m), dir / "scene.glb");
  SimulateOptions base;
  base.scene = dir / "scene.glb";
  base.output_dir = dir / "capture";
  base.lidar.sub_rays = 4;
  base.lidar.edge_sub_rays = 0;
  base.render.samples_per_pixel = 1;
  const SimulateResult r = simulateCapture(simulateOptionsFor(m, base));
  EXPECT_EQ(r.lidar_model, "spin16");
  EXPECT_GT(r.points, 10000u);  // one sweep of 16 rings in a closed hall: nearly every pulse returns
  EXPECT_EQ(r.camera.width, m.scene.rig.image_width);
  EXPECT_EQ(r.camera.fx, m.focal_px);
  EXPECT_EQ(r.camera.distortion, m.coefficients);
  // The ground truth is the member's rig: camera centre at the baseline, turned by the mounting.
  const Isometry3d T_lidar_camera = r.T_camera_lidar.inverse();
  EXPECT_LT((T_lidar_camera.translation() - m.scene.rig.camera_in_lidar_m).norm(), 1e-5);
  Eigen::Matrix3d R_lidar_cv0;
  R_lidar_cv0 << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Vector3d mount = so3Log(R_lidar_cv0.transpose() * T_lidar_camera.linear()) * 180.0 / M_PI;
  EXPECT_LT((mount - m.scene.rig.mount_rotation_deg).norm(), 1e-4);
  std::filesystem::remove_all(dir);
}
