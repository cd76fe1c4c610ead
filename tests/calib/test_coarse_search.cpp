// The coarse stage on an analytic scene: from a start that lies along the rotation-translation
// valley (a lateral camera offset whose image motion at mid depth a rotation cancels), and from the
// paper's 5 deg / 10 cm starts, it must end in the truth's basin; its options are validated.
#include <gtest/gtest.h>

#include <random>

#include "mfcalib/calib/registration/coarse_search.hpp"
#include "mfcalib/core/error.hpp"
#include "synthetic_scene.hpp"

namespace mfcalib::calib {
namespace {

struct Fixture {
  CameraModel cam = synth::testCamera();
  Isometry3d T_true = synth::testExtrinsic();
  ImageEdges edges;
  std::vector<Eigen::Vector3d> points, dirs;
  Fixture() {
    const auto segs = synth::boxScene();
    edges = synth::renderEdges(segs, cam, T_true);
    for (const auto& p : synth::sampleEdges(segs, 0.02, 0.0, 1, synth::aviaBeam(), false).points) {
      points.push_back(p.point);
      dirs.push_back(p.direction);
    }
  }
  CoarseResult run(const Isometry3d& T0, const CoarseOptions& o) const {
    CoarseView v;
    v.points = &points;
    v.directions = &dirs;
    v.max_angle_deg = 25.0;
    v.camera = &cam;
    v.edges = &edges;
    return coarseSearch({v}, T0, o);
  }
};

double rotDeg(const Isometry3d& a, const Isometry3d& b) { return so3Log(a.linear() * b.linear().transpose()).norm() * 180.0 / M_PI; }
double transCm(const Isometry3d& a, const Isometry3d& b) { return (a.translation() - b.translation()).norm() * 100.0; }

TEST(CoarseSearch, LeavesTheValleyBetweenRotationAndLateralTranslation) {
  const Fixture f;
  // 15 cm to the camera's right, turned so the boxes' mid depth (about 6.5 m) keeps its image.
  Vector6d d = Vector6d::Zero();
  d[3] = 0.15;
  d[1] = -0.15 / 6.5;
  const Isometry3d T0 = boxplus(f.T_true, d);
  const CoarseResult r = f.run(T0, CoarseOptions{});
  EXPECT_LT(rotDeg(r.T_camera_lidar, f.T_true), 0.1) << "from " << rotDeg(T0, f.T_true) << " deg";
  EXPECT_LT(transCm(r.T_camera_lidar, f.T_true), 2.0) << "from " << transCm(T0, f.T_true) << " cm";
  EXPECT_LT(r.final_score, 0.5 * r.initial_score);
  // The premise: single-axis steps stall in this valley (measured: 1.2 deg / 16 cm; with the
  // screening but not the turned steps, 0.44 deg / 5.6 cm).
  CoarseOptions plain;
  plain.parallax_steps = false;
  const CoarseResult p = f.run(T0, plain);
  EXPECT_GT(transCm(p.T_camera_lidar, f.T_true), 3.0);
}

TEST(CoarseSearch, BringsThePapersStartsIntoTheBasin) {
  const Fixture f;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 6; ++trial) {
    Eigen::Vector3d a(g(rng), g(rng), g(rng)), b(g(rng), g(rng), g(rng));
    Vector6d d;
    d << a.normalized() * (5.0 * M_PI / 180.0), b.normalized() * 0.10;
    const Isometry3d T0 = boxplus(f.T_true, d);
    const CoarseResult r = f.run(T0, CoarseOptions{});
    // Measured on these exact edges: at most 0.027 deg / 0.21 cm (the fine stage's basin is about
    // 1 deg / 5 cm wide; the bounds keep a 4x margin over the measured, not the basin's width).
    EXPECT_LT(rotDeg(r.T_camera_lidar, f.T_true), 0.1) << "trial " << trial;
    EXPECT_LT(transCm(r.T_camera_lidar, f.T_true), 1.0) << "trial " << trial;
    ASSERT_FALSE(r.candidates.empty());
  }
}

// A 360-degree sweep: the same boxes behind the camera too. Those points can never come into view,
// and scoring them would only add tau everywhere and dilute the score's differences.
TEST(CoarseSearch, ScoresOnlyThePointsTheSearchCanBringIntoView) {
  Fixture f;
  const std::size_t in_front = f.points.size();
  for (std::size_t i = 0; i < in_front; ++i) {
    f.points.push_back(Eigen::Vector3d(-f.points[i].x(), -f.points[i].y(), f.points[i].z()));  // turned 180 deg about z
    f.dirs.push_back(f.dirs[i]);
  }
  CoarseOptions o;
  o.enabled = false;  // just the subsample and the initial score
  o.max_points = 100000;
  const CoarseResult cone = f.run(f.T_true, o);
  EXPECT_EQ(cone.points_used, in_front);
  EXPECT_EQ(cone.visible_initial, in_front);
  EXPECT_LT(cone.initial_score, 0.1);
  o.view_cone_only = false;
  const CoarseResult all = f.run(f.T_true, o);
  EXPECT_EQ(all.points_used, 2 * in_front);
  EXPECT_NEAR(all.initial_score, 0.5 * (o.min_tau_px + cone.initial_score), 1e-9);  // half of them score tau
  // Nothing in the cone: every point is kept, so the caller's visibility test can say so.
  Vector6d away = Vector6d::Zero();
  away[1] = M_PI;  // the camera turned around
  o.view_cone_only = true;
  const Fixture behind;
  const CoarseResult none = behind.run(boxplus(behind.T_true, away), o);
  EXPECT_EQ(none.points_used, in_front);
  EXPECT_EQ(none.visible_initial, 0u);
}

TEST(CoarseSearch, OptionsAreChecked) {
  CoarseOptions o;
  EXPECT_NO_THROW(o.check());
  o.screen_starts = 0;
  EXPECT_THROW(o.check(), Error);
  o = CoarseOptions{};
  o.screen_rotation_step_deg = 0.01;  // below min_rotation_step_deg
  EXPECT_THROW(o.check(), Error);
  o = CoarseOptions{};
  o.screen_starts = 1;  // at most `starts`: no screening, still valid
  EXPECT_NO_THROW(o.check());
}

}  // namespace
}  // namespace mfcalib::calib
