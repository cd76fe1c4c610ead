// The coarse stage's direction test: a LiDAR edge point scores near an image edge only when the
// edge runs its way (clutter otherwise lets a sparse sweep score better at a wrong rotation).
#include <gtest/gtest.h>

#include "mfcalib/calib/registration/coarse_search.hpp"
#include "mfcalib/calib/image_edges/image_edges.hpp"
#include "synthetic_scene.hpp"

namespace mfcalib::calib {
namespace {

// A vertical step at x = 640 in a 1280x1024 image (the test camera's principal column).
ImageEdgeResult verticalStep() {
  Image8 im;
  im.width = 1280;
  im.height = 1024;
  im.channels = 1;
  im.data.assign(static_cast<std::size_t>(im.width) * im.height, 60);
  for (int y = 0; y < im.height; ++y)
    for (int x = 640; x < im.width; ++x) im.data[static_cast<std::size_t>(y) * im.width + x] = 180;
  return extractImageEdges(im, ImageEdgeOptions{});
}

TEST(CoarseDirection, ImageEdgesKnowTheirNormalAndNearestPixel) {
  const ImageEdgeResult r = verticalStep();
  const ImageEdges& e = r.edges;
  ASSERT_EQ(e.normals.size(), e.pixels.size());
  ASSERT_EQ(e.nearest.size(), static_cast<std::size_t>(e.width) * e.height);
  for (const auto& n : e.normals) EXPECT_GT(std::abs(n.x()), 0.99f);  // the gradient of a vertical step is horizontal
  const Eigen::Vector2f* n = e.nearestNormalAt(600, 300);
  ASSERT_NE(n, nullptr);
  const std::int32_t k = e.nearest[300 * e.width + 600];
  EXPECT_NEAR(e.pixels[static_cast<std::size_t>(k)].x(), 639.5, 1.5);
  EXPECT_NEAR(e.pixels[static_cast<std::size_t>(k)].y(), 300, 3.0);
  EXPECT_EQ(e.nearestNormalAt(-3, 10), nullptr);
}

TEST(CoarseDirection, PointsScoreOnlyNearEdgesRunningTheirWay) {
  const ImageEdgeResult r = verticalStep();
  const CameraModel cam = synth::testCamera();
  // Points on the ray plane of column 639.5, 5 m away, in the camera frame (T = identity).
  std::vector<Eigen::Vector3d> pts, along, across;
  for (int i = -20; i <= 20; ++i) {
    const double v = 512 + 15.0 * i;
    pts.push_back(Eigen::Vector3d((639.5 - cam.cx) / cam.fx * 5.0, (v - cam.cy) / cam.fy * 5.0, 5.0));
    along.push_back(Eigen::Vector3d::UnitY());   // a vertical 3D edge: runs along the image edge
    across.push_back(Eigen::Vector3d::UnitX());  // a horizontal one: crosses it
  }
  auto score = [&](const std::vector<Eigen::Vector3d>* dirs, double max_angle) {
    CoarseView v;
    v.points = &pts;
    v.camera = &cam;
    v.edges = &r.edges;
    v.directions = dirs;
    v.max_angle_deg = max_angle;
    return alignmentScore({v}, Isometry3d::Identity(), 20.0);
  };
  const double plain = score(nullptr, 0.0);
  EXPECT_LT(plain, 3.0);  // distortion moves the column off 639.5 away from the centre, a little
  EXPECT_DOUBLE_EQ(score(&along, 25.0), plain);
  EXPECT_DOUBLE_EQ(score(&across, 0.0), plain);  // the test is off
  EXPECT_NEAR(score(&across, 25.0), 20.0, 1e-9);  // every point is "far": nearest edge runs across
}

}  // namespace
}  // namespace mfcalib::calib
