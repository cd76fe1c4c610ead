// Every bundled scene loads in the simulator with a rig, and simulates: a short LiDAR scan returns
// points, mostly true-surface ones, and the top view of the cloud is drawn.
#include <gtest/gtest.h>

#include <filesystem>

#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/lidar_sim.hpp"
#include "mfcalib/sim/ray_caster.hpp"
#include "mfcalib/sim/scan_pattern.hpp"
#include "mfcalib/sim/scene.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/top_view.hpp"

using namespace mfcalib;

TEST(BundledScenes, EachLoadsAndSimulates) {
  const std::filesystem::path dir = std::filesystem::path(MFCALIB_SOURCE_DIR) / "scenes";
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".glb") continue;
    ++scenes;
    SCOPED_TRACE(e.path().string());
    const sim::Scene scene = sim::Scene::load(e.path());
    ASSERT_TRUE(scene.rig().valid);
    EXPECT_GT(scene.stats().triangles, 0u);
    const LidarModel& model = lidarModel("avia");
    const auto pattern = sim::ScanPattern::create(model);
    sim::LidarSimOptions o;
    o.integration_time_s = 0.05;  // 12,000 pulses
    o.sub_rays = 8;
    const sim::SceneRayCaster caster(scene);
    const auto r = sim::simulateLidar(caster, model, *pattern, scene.rig().T_world_lidar, o);
    EXPECT_GT(r.cloud.size(), 0.5 * r.pulses) << "most pulses of a bundled scene must return";
    EXPECT_GT(r.label_counts[sim::kLabelTrue], 0.8 * r.cloud.size());
    const Image8 top = sim::renderTopView(r.cloud);
    EXPECT_EQ(top.width, 800);
  }
  EXPECT_GE(scenes, 7);  // six kinds of the issue plus the degenerate one
}

TEST(TopView, RejectsEmptyCloud) { EXPECT_THROW(sim::renderTopView(PointCloud{}), Error); }
