// Depth-continuous edges against analytic ground truth: planes meeting along known lines.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "calib/synthetic_scan.hpp"
#include "mfcalib/calib/lidar_edges/depth_continuous_edges.hpp"
#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;
using mfcalib::test::Rect;

namespace {

// A room corner: floor z = -1.5, front wall x = 6 (for y < 3), side wall y = 3 (for x < 6).
// The front wall lies exactly on a voxel face (x = 6 with 1 m voxels): the margin logic must cope.
std::vector<Rect> roomCorner() {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  return {
      {{4.0, 0.0, -1.5}, X, Y, 2.0, 3.0, 40.f},    // floor x in [2, 6], y in [-3, 3]
      {{6.0, 0.0, 0.0}, Y, Z, 3.0, 1.5, 80.f},     // front wall y in [-3, 3], z in [-1.5, 1.5]
      {{4.0, 3.0, 0.0}, X, Z, 2.0, 1.5, 120.f},    // side wall x in [2, 6], z in [-1.5, 1.5]
  };
}

struct Line {
  Eigen::Vector3d a, d;
  double lo, hi;  // extent along d (t of a + t d)
};

// The three lines where the corner's planes meet.
std::vector<Line> cornerLines() {
  return {{{6, 0, -1.5}, {0, 1, 0}, -3.0, 3.0},
          {{6, 3, 0}, {0, 0, 1}, -1.5, 1.5},
          {{4, 3, -1.5}, {1, 0, 0}, -2.0, 2.0}};
}

PointCloud cornerCloud() {
  test::ScanSpec s;
  s.az_min_deg = -35;
  s.az_max_deg = 60;
  s.el_min_deg = -40;
  s.el_max_deg = 15;
  s.step_deg = 0.08;
  return test::scan(roomCorner(), s);
}

}  // namespace

TEST(DepthContinuousEdges, RoomCornerLinesAccurateAndCovered) {
  const PointCloud cloud = cornerCloud();
  ASSERT_GT(cloud.size(), 300000u);
  DepthContinuousOptions opt;
  const auto res = extractDepthContinuousEdges(cloud, opt, 0.1, 0.0);
  ASSERT_GT(res.points.size(), 500u);
  EXPECT_GE(res.stats.planes, 3u);

  const auto lines = cornerLines();
  std::vector<std::set<int>> covered(lines.size());  // 5 cm bins hit along each line
  std::size_t close = 0;
  for (const auto& e : res.points) {
    EXPECT_EQ(e.type, EdgeType::kDepthContinuous);
    double best = 1e9;
    std::size_t which = 0;
    for (std::size_t l = 0; l < lines.size(); ++l) {
      const double dl = test::lineDistance(e.point, lines[l].a, lines[l].d);
      if (dl < best) { best = dl; which = l; }
    }
    // Every point is on one of the true lines (no edges on the flat parts) ...
    ASSERT_LT(best, 0.02) << "edge point off every true line: " << e.point.transpose();
    if (best < 0.005) ++close;
    // ... with the line's direction, and a normal of one of the two planes (away from the corner
    // where the three lines meet and the nearest line is ambiguous).
    if ((e.point - Eigen::Vector3d(6, 3, -1.5)).norm() < 0.05) continue;
    EXPECT_GT(std::abs(e.direction.dot(lines[which].d)), 0.999) << e.point.transpose();
    EXPECT_NEAR(e.direction.norm(), 1.0, 1e-9);
    EXPECT_LT(std::abs(e.normal.dot(lines[which].d)), 0.01);
    EXPECT_NEAR(e.range, e.point.norm(), 1e-9);
    covered[which].insert(static_cast<int>(std::floor((e.point - lines[which].a).dot(lines[which].d) / 0.05)));
  }
  EXPECT_GT(double(close) / double(res.points.size()), 0.95);
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const double bins = (lines[l].hi - lines[l].lo) / 0.05;
    EXPECT_GT(double(covered[l].size()) / bins, 0.85) << "line " << l << " poorly covered";
  }
}

TEST(DepthContinuousEdges, FlatWallGivesNothing) {
  const Eigen::Vector3d Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  test::ScanSpec s;
  s.step_deg = 0.08;
  s.range_sigma = 0.005;
  const PointCloud cloud = test::scan({{{5.3, 0.0, 0.2}, Y, Z, 4.0, 3.0, 70.f}}, s);
  const auto res = extractDepthContinuousEdges(cloud, DepthContinuousOptions{}, 0.1, 0.0);
  EXPECT_GT(res.stats.planes, 10u);
  EXPECT_EQ(res.points.size(), 0u);
}

TEST(DepthContinuousEdges, GapBetweenPlanesGivesNothing) {
  // A wall that stops 0.3 m above the floor: the planes' line exists but no surface meets there.
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  test::ScanSpec s;
  s.el_min_deg = -40;
  s.step_deg = 0.08;
  const PointCloud cloud = test::scan({{{4.0, 0.0, -1.5}, X, Y, 2.5, 3.0, 40.f},
                                       {{5.55, 0.0, 0.15}, Y, Z, 3.0, 1.35, 80.f}}, s);
  const auto res = extractDepthContinuousEdges(cloud, DepthContinuousOptions{}, 0.1, 0.0);
  EXPECT_EQ(res.points.size(), 0u);
}

// A 16-sided pole of radius r (its facets as rectangles) standing on a floor, axis at (x, 0).
std::vector<Rect> poleOnFloor(double x, double r) {
  std::vector<Rect> scene = {{{x, 0.0, -1.5}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 2.0, 2.0, 40.f}};
  const int sides = 16;
  const double half_width = r * std::sin(M_PI / sides), apothem = r * std::cos(M_PI / sides);
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * M_PI * k / sides;
    const Eigen::Vector3d out(std::cos(a), std::sin(a), 0.0);
    scene.push_back({Eigen::Vector3d(x, 0.0, 0.0) + apothem * out, Eigen::Vector3d(-out.y(), out.x(), 0.0),
                     Eigen::Vector3d::UnitZ(), half_width, 1.5, 60.f});
  }
  return scene;
}

TEST(DepthContinuousEdges, CurvedPoleGivesNoEdgesInsideIt) {
  // Planes fitted to a pole's side intersect inside the pole, where a camera sees no edge (on the
  // street scene they biased the pose by 0.4 deg / 6 cm). Only its foot on the floor is an edge.
  test::ScanSpec s;
  s.az_min_deg = -4;
  s.az_max_deg = 4;
  s.el_min_deg = -25;
  s.el_max_deg = 15;
  s.step_deg = 0.03;
  s.range_sigma = 0.02;
  const double x = 5.0, r = 0.08;
  const PointCloud cloud = test::scan(poleOnFloor(x, r), s);
  auto onPoleSide = [&](const LidarEdgePoint& e) {
    return e.point.z() > -1.2 && std::hypot(e.point.x() - x, e.point.y()) < r + 0.05;
  };
  DepthContinuousOptions off;
  off.flat_test = false;
  const auto without = extractDepthContinuousEdges(cloud, off, 0.1, 0.0);
  const auto with = extractDepthContinuousEdges(cloud, DepthContinuousOptions{}, 0.1, 0.0);
  const auto count = [&](const DepthContinuousResult& res) {
    return std::count_if(res.points.begin(), res.points.end(), onPoleSide);
  };
  EXPECT_GT(count(without), 50) << "the scan should make the test bite: plane pairs on the pole's side";
  EXPECT_EQ(count(with), 0);
  EXPECT_GT(with.stats.pairs_curved, 0u);
}

TEST(DepthContinuousEdges, FlatTestKeepsRoomCorner) {
  const PointCloud cloud = cornerCloud();
  DepthContinuousOptions off;
  off.flat_test = false;
  const auto without = extractDepthContinuousEdges(cloud, off, 0.1, 0.0);
  const auto with = extractDepthContinuousEdges(cloud, DepthContinuousOptions{}, 0.1, 0.0);
  EXPECT_GE(with.points.size(), 95 * without.points.size() / 100);
}

// A square column 0.44 m wide, 10 m away, whose side face the LiDAR sees at 86 degrees of
// incidence: that face spans 0.18 deg, its crease with the front face lies 3 px from the column's
// silhouette in the image, and matching confuses them (facade scene: 320 points 3.2 px off).
TEST(DepthContinuousEdges, CreaseOfAFaceSeenEdgeOnIsDropped) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double cx = 10.0, cy = -0.92, h = 0.22;
  const std::vector<Rect> scene = {
      {{cx - h, cy, 0.0}, Y, Z, h, 1.5, 60.f},  // front face, facing the sensor
      {{cx, cy + h, 0.0}, X, Z, h, 1.5, 60.f},  // side face, seen edge-on
      {{cx, cy - h, 0.0}, X, Z, h, 1.5, 60.f},  // hidden side
      {{16.0, 0.0, 0.0}, Y, Z, 8.0, 4.0, 40.f},  // wall behind
  };
  test::ScanSpec s;
  s.az_min_deg = -9;
  s.az_max_deg = 0;
  s.el_min_deg = -8;
  s.el_max_deg = 8;
  s.step_deg = 0.02;
  const PointCloud cloud = test::scan(scene, s);
  auto onCrease = [&](const LidarEdgePoint& e) {
    return std::hypot(e.point.x() - (cx - h), e.point.y() - (cy + h)) < 0.05;
  };
  // The edge-on side face is also too narrow to refit beyond the mixing band: the edge-on test is
  // judged alone, with unrefitted pairs kept (drop_unrefitted would drop the crease too).
  DepthContinuousOptions on;
  on.drop_unrefitted = false;
  DepthContinuousOptions off = on;
  off.min_apparent_width_deg = 0.0;
  const auto without = extractDepthContinuousEdges(cloud, off, 0.1, 0.0);
  const auto with = extractDepthContinuousEdges(cloud, on, 0.1, 0.0);
  const auto count = [&](const DepthContinuousResult& res) {
    return std::count_if(res.points.begin(), res.points.end(), onCrease);
  };
  EXPECT_GT(count(without), 50) << "the scan should make the test bite: the crease is found without it";
  EXPECT_EQ(count(with), 0);
  EXPECT_GT(with.stats.pairs_edge_on, 0u);
}

TEST(DepthContinuousEdges, EdgeOnTestKeepsRoomCorner) {
  // The corner's floor is seen at up to 76 degrees of incidence, yet spans degrees of the view.
  const PointCloud cloud = cornerCloud();
  DepthContinuousOptions off;
  off.min_apparent_width_deg = 0.0;
  const auto without = extractDepthContinuousEdges(cloud, off, 0.1, 0.0);
  const auto with = extractDepthContinuousEdges(cloud, DepthContinuousOptions{}, 0.1, 0.0);
  EXPECT_GE(with.points.size(), 95 * without.points.size() / 100);
}

// The edges of `cloud` with unrefittable plane pairs kept (the default) and dropped.
std::pair<DepthContinuousResult, DepthContinuousResult> unrefittedKeptAndDropped(const PointCloud& cloud) {
  DepthContinuousOptions keep;
  keep.drop_unrefitted = false;
  DepthContinuousOptions drop = keep;
  drop.drop_unrefitted = true;
  return {extractDepthContinuousEdges(cloud, keep, 0.1, 0.0), extractDepthContinuousEdges(cloud, drop, 0.1, 0.0)};
}

TEST(DepthContinuousEdges, JunctionWithAStripNarrowerThanTheMixingBandIsDropped) {
  // A wall at x = 10.5 m rising from a ground strip only 35 cm deep (the rest of the ground hidden,
  // as behind a nearer board), seen 7 deg below the horizon. Near their line a divergent footprint
  // covers both planes; on the ground it stretches by 1 / sin 7 deg, so the band where the echo
  // mixes them (the refit margin, 5.25 cm at 10.5 m, over sin 7 deg: 43 cm) is wider than the strip.
  // Nothing of the ground is left beyond the band to refit it, so every point of the ground plane
  // may be a mixed one (the scan here is clean; a simulated beam scene's strip tilted its plane by
  // 4 deg and put the line 3 cm below the junction): the pair is dropped.
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double wall_x = 10.5, ground_z = -1.3;
  const std::vector<Rect> scene = {
      {{wall_x - 0.175, 0.0, ground_z}, X, Y, 0.175, 2.0, 10.f},  // the strip, x in [10.15, 10.5]
      {{wall_x, 0.0, 0.0}, Y, Z, 2.0, 1.3, 90.f},                // the wall, z in [-1.3, 1.3]
  };
  test::ScanSpec s;
  s.az_min_deg = -10;
  s.az_max_deg = 10;
  s.el_min_deg = -8;
  s.el_max_deg = -3;
  s.step_deg = 0.02;
  s.range_sigma = 0.005;
  const PointCloud cloud = test::scan(scene, s);
  auto onJunction = [&](const LidarEdgePoint& e) {
    return std::abs(e.point.x() - wall_x) < 0.1 && std::abs(e.point.z() - ground_z) < 0.1;
  };
  const auto [kept, dropped] = unrefittedKeptAndDropped(cloud);
  const auto count = [&](const DepthContinuousResult& res) {
    return std::count_if(res.points.begin(), res.points.end(), onJunction);
  };
  EXPECT_GT(count(kept), 50) << "the scan should make the test bite: the junction is found unrefitted";
  EXPECT_GT(kept.stats.pairs_unrefitted, 0u);
  EXPECT_EQ(count(dropped), 0);
  EXPECT_EQ(dropped.stats.pairs_unrefitted, kept.stats.pairs_unrefitted);
}

TEST(DepthContinuousEdges, RefitKeepsEveryRoomCornerLine) {
  // The corner's planes extend far beyond the mixing band: every pair is refitted, none dropped.
  const PointCloud cloud = cornerCloud();
  const auto [kept, dropped] = unrefittedKeptAndDropped(cloud);
  EXPECT_EQ(kept.stats.pairs_unrefitted, 0u);
  EXPECT_EQ(dropped.points.size(), kept.points.size());
}

TEST(DepthContinuousEdges, DeterministicAndSubsampled) {
  const PointCloud cloud = cornerCloud();
  DepthContinuousOptions opt;
  opt.max_points = 300000;  // forces the pseudo-random subset (the cloud has ~800 k points)
  const auto a = extractDepthContinuousEdges(cloud, opt, 0.1, 0.0);
  const auto b = extractDepthContinuousEdges(cloud, opt, 0.1, 0.0);
  EXPECT_EQ(a.stats.points_used, b.stats.points_used);
  EXPECT_LE(a.stats.points_used, 303000u);
  EXPECT_GE(a.stats.points_used, 297000u);
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_GT(a.points.size(), 300u);
  for (std::size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i].point, b.points[i].point);
}

// The voxel grid is filled block by block in parallel (points of several blocks share a voxel
// here: the cloud has ~800 k points); its order, and so the RANSAC picks, must not follow threads.
TEST(DepthContinuousEdges, SameEdgesForAnyThreadCount) {
  const PointCloud cloud = cornerCloud();
  DepthContinuousOptions opt;
  opt.max_points = 0;  // every point: many blocks per voxel
  DepthContinuousResult one;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    one = extractDepthContinuousEdges(cloud, opt, 0.1, 0.0);
  }
  const auto many = extractDepthContinuousEdges(cloud, opt, 0.1, 0.0);
  EXPECT_EQ(one.stats.voxels, many.stats.voxels);
  EXPECT_EQ(one.stats.planes, many.stats.planes);
  ASSERT_GT(one.points.size(), 500u);
  ASSERT_EQ(one.points.size(), many.points.size());
  for (std::size_t i = 0; i < one.points.size(); ++i) {
    EXPECT_EQ(one.points[i].point, many.points[i].point);
    EXPECT_EQ(one.points[i].intensity, many.points[i].intensity);
  }
}

TEST(DepthContinuousEdges, OptionsChecked) {
  DepthContinuousOptions opt;
  opt.voxel_size = 0.0;
  EXPECT_THROW(opt.check(), Error);
  opt = {};
  opt.min_angle_deg = 100;
  opt.max_angle_deg = 90;
  EXPECT_THROW(opt.check(), Error);
  opt = {};
  opt.plane.thickness = -1;
  EXPECT_THROW(opt.check(), Error);
  opt = {};
  opt.flatness.max_bow = 0.0;
  EXPECT_THROW(opt.check(), Error);
  opt = {};
  opt.min_apparent_width_deg = -1.0;
  EXPECT_THROW(opt.check(), Error);
}
