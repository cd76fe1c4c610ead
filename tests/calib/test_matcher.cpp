// Matching (Sec. III-D-1): the kappa-NN line fit, the distance, line-likeness and direction gates.
#include <gtest/gtest.h>

#include "mfcalib/calib/registration/matcher.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

CameraModel pinhole() {
  CameraModel c;
  c.width = 400;
  c.height = 300;
  c.fx = c.fy = 300;
  c.cx = 200;
  c.cy = 150;
  c.check();
  return c;
}

// The LiDAR point that projects to pixel (u, v) at depth z with T = identity (camera frame = LiDAR frame).
Eigen::Vector3d at(const CameraModel& c, double u, double v, double z = 5.0) {
  return Eigen::Vector3d((u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z);
}

ImageEdges verticalLine(int x) {
  std::vector<std::uint8_t> mask(400 * 300, 0);
  for (int y = 0; y < 300; ++y) mask[static_cast<std::size_t>(y) * 400 + x] = 1;
  return imageEdgesFromMask(400, 300, mask);
}

}  // namespace

TEST(Matcher, FitsTheLineAndMeasuresTheSignedDistance) {
  const CameraModel cam = pinhole();
  const ImageEdges edges = verticalLine(100);
  MatchPoint p;
  p.P = at(cam, 103.0, 140.0);
  p.direction = Eigen::Vector3d(0, 1, 0);  // runs along the image's vertical line
  const MatchResult r = matchEdges({p}, cam, edges, Isometry3d::Identity(), 5.0, MatcherOptions{});
  ASSERT_EQ(r.matches.size(), 1u);
  const EdgeMatch& m = r.matches[0];
  EXPECT_NEAR(std::abs(m.n.x()), 1.0, 1e-9);  // normal of a vertical line is horizontal
  EXPECT_NEAR(m.q.x(), 100.0, 1e-9);
  EXPECT_NEAR(std::abs(m.distance_px), 3.0, 1e-9);
  EXPECT_NEAR(m.n.dot(cam.project(p.P) - m.q), m.distance_px, 1e-12);
  EXPECT_EQ(r.counts[0].matched, 1u);
}

TEST(Matcher, GatesDistanceDirectionAndVisibility) {
  const CameraModel cam = pinhole();
  const ImageEdges edges = verticalLine(100);
  std::vector<MatchPoint> pts(4);
  pts[0].P = at(cam, 108.0, 140.0);                       // 8 px away: too far at 5 px
  pts[1].P = at(cam, 101.0, 140.0);
  pts[1].direction = Eigen::Vector3d(1, 0, 0);            // horizontal 3D edge against a vertical line
  pts[2].P = Eigen::Vector3d(0, 0, -5);                   // behind the camera
  pts[3].P = at(cam, 500.0, 140.0);                       // off the image
  const MatchResult r = matchEdges(pts, cam, edges, Isometry3d::Identity(), 5.0, MatcherOptions{});
  EXPECT_TRUE(r.matches.empty());
  EXPECT_EQ(r.counts[0].too_far, 1u);
  EXPECT_EQ(r.counts[0].direction, 1u);
  EXPECT_EQ(r.counts[0].outside, 2u);
  EXPECT_EQ(r.counts[0].points, 4u);
  // With a larger distance the far one matches.
  EXPECT_EQ(matchEdges({pts[0]}, cam, edges, Isometry3d::Identity(), 10.0, MatcherOptions{}).matches.size(), 1u);
}

TEST(Matcher, RejectsNeighbourhoodsThatAreNotLines) {
  const CameraModel cam = pinhole();
  std::vector<std::uint8_t> mask(400 * 300, 0);
  for (int y = 100; y < 104; ++y)
    for (int x = 100; x < 104; ++x) mask[static_cast<std::size_t>(y) * 400 + x] = 1;  // a 4x4 blob
  const ImageEdges blob = imageEdgesFromMask(400, 300, mask);
  MatchPoint p;
  p.P = at(cam, 101.5, 101.5);
  const MatchResult r = matchEdges({p}, cam, blob, Isometry3d::Identity(), 10.0, MatcherOptions{});
  EXPECT_TRUE(r.matches.empty());
  EXPECT_EQ(r.counts[0].not_line, 1u);
  // Fewer than kappa pixels in reach.
  std::vector<std::uint8_t> few(400 * 300, 0);
  few[100 * 400 + 100] = few[101 * 400 + 100] = 1;
  const MatchResult r2 = matchEdges({p}, cam, imageEdgesFromMask(400, 300, few), Isometry3d::Identity(), 10.0, MatcherOptions{});
  EXPECT_EQ(r2.counts[0].no_neighbours, 1u);
}

TEST(Matcher, OptionsAreChecked) {
  MatcherOptions o;
  o.kappa = 2;
  EXPECT_THROW(o.check(), Error);
  o.kappa = 6;
  o.max_angle_deg = 0;
  EXPECT_THROW(o.check(), Error);
}
