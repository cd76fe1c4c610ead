// Shared offsets of neighbouring matches (registration/group_offsets.hpp): the grouping, the
// weights, and what they do to a fine-stage run whose image has one edge drawn off its true place.
#include <gtest/gtest.h>

#include "mfcalib/calib/registration/fine_stage.hpp"
#include "mfcalib/calib/registration/group_offsets.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

TEST(GroupOffsets, OneLineIsOneGroupWhateverTheSignOfItsNormals) {
  double s1 = 0.0, s2 = 0.0, s3 = 0.0;
  const Eigen::Vector2d q(100.0, 50.0), n = Eigen::Vector2d(1.0, 0.2).normalized();
  const auto k1 = groupKey(0, EdgeType::kDepthContinuous, q, n, 24.0, &s1);
  const auto k2 = groupKey(0, EdgeType::kDepthContinuous, q + Eigen::Vector2d(3.0, 4.0), -n, 24.0, &s2);
  EXPECT_EQ(k1, k2);
  EXPECT_EQ(s1, -s2);
  // Another type, camera, cell or orientation is another group.
  EXPECT_NE(k1, groupKey(0, EdgeType::kIntensity, q, n, 24.0, &s3));
  EXPECT_NE(k1, groupKey(1, EdgeType::kDepthContinuous, q, n, 24.0, &s3));
  EXPECT_NE(k1, groupKey(0, EdgeType::kDepthContinuous, q + Eigen::Vector2d(30.0, 0.0), n, 24.0, &s3));
  EXPECT_NE(k1, groupKey(0, EdgeType::kDepthContinuous, q, Eigen::Vector2d(-n.y(), n.x()), 24.0, &s3));
  // Negative cells (points just outside the image) are cells too.
  EXPECT_NE(groupKey(0, EdgeType::kDepthContinuous, Eigen::Vector2d(-5.0, 10.0), n, 24.0, &s3),
            groupKey(0, EdgeType::kDepthContinuous, Eigen::Vector2d(5.0, 10.0), n, 24.0, &s3));
}

TEST(GroupOffsets, AGroupOffByTheScaleGetsHalfTheWeight) {
  GroupOffsetOptions o;
  o.cell_px = 24.0;
  o.scale_px = 1.0;
  std::vector<double> z, signs;
  std::vector<std::int64_t> keys;
  // Group 7: 20 residuals of +1 px, half of them with a flipped normal (sign -1, residual -1).
  for (int i = 0; i < 20; ++i) {
    const double s = i % 2 ? -1.0 : 1.0;
    z.push_back(s * 1.0);
    signs.push_back(s);
    keys.push_back(7);
  }
  // Group 8: noise about zero. Group 9: three residuals far off (too few to judge).
  for (int i = 0; i < 20; ++i) {
    z.push_back(i % 2 ? 0.3 : -0.3);
    signs.push_back(1.0);
    keys.push_back(8);
  }
  for (int i = 0; i < 3; ++i) {
    z.push_back(5.0);
    signs.push_back(1.0);
    keys.push_back(9);
  }
  z.push_back(std::numeric_limits<double>::quiet_NaN());  // does not project: skipped
  signs.push_back(1.0);
  keys.push_back(7);
  const GroupWeights w = groupOffsetWeights(z, keys, signs, o);
  ASSERT_EQ(w.count(7), 1u);
  EXPECT_NEAR(w.at(7), 0.5, 1e-12);
  EXPECT_NEAR(w.at(8), 1.0, 1e-12);
  EXPECT_EQ(w.count(9), 0u);
  keys.pop_back();
  EXPECT_THROW(groupOffsetWeights(z, keys, signs, o), Error);
  o.scale_px = 0.0;
  EXPECT_THROW(o.check(), Error);
}

// The box scene with one receding (depth-continuous) edge drawn 2.5 px off in the image, as when a
// crease between two alike faces is matched to a neighbouring edge: started at the truth, the run
// is pulled off; with group offsets the drawn-off edge weighs little and the pose stays closer.
TEST(GroupOffsets, AnEdgeDrawnOffPullsThePoseLessWithThem) {
  const Isometry3d T = synth::testExtrinsic();
  const auto segs = synth::boxScene();
  CalibrationView v = synth::makeView(segs, 21);
  auto drawn = segs;
  int moved = 0;
  for (auto& s : drawn)
    if (s.type == EdgeType::kDepthContinuous && moved++ < 2) {
      // 2.5 px in the image at the segment's range: perpendicular to the segment and the ray.
      const Eigen::Vector3d mid = 0.5 * (s.a + s.b);
      const Eigen::Vector3d side = (s.b - s.a).cross(mid).normalized();
      const Eigen::Vector3d shift = side * (2.5 / v.camera.fx * (T * mid).z());
      s.a += shift;
      s.b += shift;
    }
  v.image_edges = synth::renderEdges(drawn, v.camera, T);
  std::vector<std::vector<MatchPoint>> points(1);
  for (std::size_t i = 0; i < v.lidar_edges.points.size(); ++i) {
    const LidarEdgePoint& p = v.lidar_edges.points[i];
    MatchPoint m;
    m.P = p.point;  // not inflated: makeView inflates only depth jumps, and this test reads no jump
    m.direction = p.direction;
    m.type = p.type;
    m.source = static_cast<int>(i);
    if (p.type != EdgeType::kDepthDiscontinuous) points[0].push_back(m);
  }
  const std::vector<CalibrationView> views{v};
  const std::vector<CameraModel> cameras{v.camera};
  MatcherOptions mo;
  SolverOptions so;
  NoiseModelOptions no;
  const FineStageParts parts{mo, so, no};
  FineStageOptions on;  // the defaults: group offsets on
  on.initial_max_distance_px = 6.0;
  ASSERT_GT(on.group_offsets.cell_px, 0.0);
  FineStageOptions off = on;
  off.group_offsets.cell_px = 0.0;
  const FineOutcome a = fineStage(views, points, cameras, T, T, off, parts);
  const FineOutcome b = fineStage(views, points, cameras, T, T, on, parts);
  ASSERT_EQ(a.failure, FailureReason::kNone) << a.reason;
  ASSERT_EQ(b.failure, FailureReason::kNone) << b.reason;
  const PoseError ea = poseError(a.T, T), eb = poseError(b.T, T);
  // Without them the drawn-off edges pull the pose measurably; with them it stays much closer.
  EXPECT_GT(ea.translation_cm + 10.0 * ea.rotation_deg, 0.1) << ea.rotation_deg << " deg / " << ea.translation_cm << " cm";
  EXPECT_LT(eb.translation_cm + 10.0 * eb.rotation_deg, 0.5 * (ea.translation_cm + 10.0 * ea.rotation_deg))
      << "off " << ea.rotation_deg << " deg / " << ea.translation_cm << " cm, on " << eb.rotation_deg << " deg / "
      << eb.translation_cm << " cm";
}

// The verdict judges a run without its group weights: the noise model's sigma_i back, and the sum
// of squared whitened residuals with them.
TEST(GroupOffsets, TheVerdictSeesTheRunWithoutItsWeights) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T = synth::testExtrinsic();
  FineOutcome run;
  run.T = T;
  for (int i = 0; i < 4; ++i) {
    LineResidual r;
    r.P = Eigen::Vector3d(5.0, 0.3 * i, 0.2);
    r.q = cam.project(T * r.P) + Eigen::Vector2d(1.0, 0.0);  // 1 px off along the normal
    r.n = Eigen::Vector2d::UnitX();
    r.sigma_px = 0.5;
    run.residuals.push_back(r);
  }
  run.group_weights = {1.0, 0.25, 1.0, 0.04};
  for (std::size_t i = 0; i < 4; ++i) run.residuals[i].sigma_px /= std::sqrt(run.group_weights[i]);
  const FineOutcome judged = withoutGroupWeights(run, {cam});
  for (const LineResidual& r : judged.residuals) EXPECT_NEAR(r.sigma_px, 0.5, 1e-12);
  EXPECT_NEAR(judged.last.sum_sq_whitened, 4 * (1.0 / 0.5) * (1.0 / 0.5), 1e-6);
  EXPECT_NEAR(run.residuals[3].sigma_px, 2.5, 1e-12);  // the run itself keeps them
}
