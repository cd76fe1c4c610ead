// Edges along the rings of a spinning LiDAR (ring_edges.hpp) and rings estimated from elevation
// bands (clouds without a ring field), on ray-cast scenes with known geometry.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <map>
#include <set>

#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"
#include "mfcalib/core/error.hpp"
#include "synthetic_scan.hpp"

namespace mfcalib::calib {
namespace {

const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();

// A road 1.8 m below the sensor with a paint stripe along x at y in [1.0, 1.5] m, a 0.3 m wide pole
// at x = 8 m, and a wall at x = 25 m.
std::vector<test::Rect> roadScene() {
  test::Rect road{Eigen::Vector3d(13, 0, -1.8), Y, X, 6.0, 11.0, 10.f};
  road.stripe_lo = 1.0;
  road.stripe_hi = 1.5;
  road.stripe_intensity = 90.f;
  const test::Rect pole{Eigen::Vector3d(8, -1, 0.5), Y, Z, 0.15, 2.3, 30.f};
  const test::Rect wall{Eigen::Vector3d(25, 0, 2), Y, Z, 20.0, 4.0, 40.f};
  return {road, pole, wall};
}

test::ScanSpec spinning() { return test::spinningScan(40, -20, 6); }

LidarEdgeOptions sphericalOnly() {
  LidarEdgeOptions o;
  o.depth_continuous.enabled = false;
  return o;
}

PointCloud withoutRingField(PointCloud c) {
  c.fields.clear();
  return c;
}

TEST(RingEdges, PaintEdgesLieOnTheStripeBordersAndRunAlongThem) {
  const PointCloud cloud = test::scan(roadScene(), spinning());
  const LidarEdgeResult res = extractLidarEdges(cloud, sphericalOnly());
  ASSERT_EQ(res.spherical.grid, ImageGrid::kRing);
  std::size_t lo = 0, hi = 0;
  for (const auto& e : res.edges.points) {
    if (e.type != EdgeType::kIntensity) continue;
    EXPECT_NEAR(e.point.z(), -1.8, 0.05);
    // Between the two points across the step: within one point spacing (0.2 deg) of the border.
    const double tol = 0.2 * M_PI / 180.0 * e.range + 0.02;
    const bool at_lo = std::abs(e.point.y() - 1.0) < tol, at_hi = std::abs(e.point.y() - 1.5) < tol;
    EXPECT_TRUE(at_lo || at_hi) << "paint edge off the stripe at y = " << e.point.y();
    lo += at_lo;
    hi += at_hi;
    if (e.direction.squaredNorm() > 0.5) {
      EXPECT_GT(std::abs(e.direction.dot(X)), 0.95);
    }
    if (e.normal.squaredNorm() > 0.5) {
      EXPECT_GT(e.normal.dot(Z), 0.95);
    }
  }
  // Rings reaching the road between x = 2 and 24 m, both borders seen by each.
  EXPECT_GE(lo, 15u);
  EXPECT_GE(hi, 15u);
}

TEST(RingEdges, DepthEdgesOnThePoleSidesPointAway) {
  const PointCloud cloud = test::scan(roadScene(), spinning());
  const LidarEdgeResult res = extractLidarEdges(cloud, sphericalOnly());
  std::size_t sides = 0;
  for (const auto& e : res.edges.points) {
    if (e.type != EdgeType::kDepthDiscontinuous) continue;
    if (e.bg_absent) {  // the wall's ends above the sensor, with no return beyond them
      EXPECT_NEAR(e.point.x(), 25.0, 0.1);
      EXPECT_NEAR(std::abs(e.point.y()), 20.0, 0.2 * M_PI / 180.0 * e.range);
      EXPECT_GE(e.point.z(), 0.0);
      continue;
    }
    // Only the pole jumps (to the wall, or to the road behind it): its front face at x = 7.85..8.
    EXPECT_NEAR(e.point.x(), 8.0, 0.1);
    const double tol = 0.2 * M_PI / 180.0 * e.range + 0.02;
    const double y = e.point.y();
    const bool right = std::abs(y - (-0.85)) < tol, left = std::abs(y - (-1.15)) < tol;
    EXPECT_TRUE(left || right) << "depth edge at y = " << y;
    if (left || right) {
      ++sides;
      EXPECT_GT(e.outward.dot(right ? Y : -Y), 0.9);
      if (e.direction.squaredNorm() > 0.5) {
        EXPECT_GT(std::abs(e.direction.dot(Z)), 0.95);
      }
    }
  }
  // The pole spans z = -1.8..2.8 m at 8 m: elevations -12.7..19 deg, rings -12.7..6 deg.
  EXPECT_GE(sides, 2u * 20u);
}

// Real sweeps drop the firing that straddles an edge (road-b: 16 % of its depth jumps in view lie
// across such a dropout). The pole's right side with the first firing past it removed on every ring:
// the edge stays half a column past the pole's last return, not midway to the wall's next one.
TEST(RingEdges, ADropoutPastTheForegroundDoesNotMoveTheEdgeOut) {
  const PointCloud full = test::scan(roadScene(), spinning());
  const auto& ring = full.fields.front().values;
  const auto onPole = [&](std::size_t i) {
    const Eigen::Vector3d p = full.points[i].cast<double>();
    return std::abs(p.x() - 8.0) < 0.2 && std::abs(p.y() + 1.0) < 0.2;
  };
  // Per ring: the bearing of the pole's last return toward +y; the next return of the ring is dropped.
  std::map<int, double> last_az;
  std::set<std::size_t> dropped;
  for (std::size_t i = 0; i + 1 < full.points.size(); ++i) {
    if (!onPole(i) || onPole(i + 1) || ring[i + 1] != ring[i]) continue;
    const double az = std::atan2(full.points[i].y(), full.points[i].x());
    if (std::atan2(full.points[i + 1].y(), full.points[i + 1].x()) <= az) continue;  // the left side: as it is
    last_az[static_cast<int>(ring[i])] = az;
    dropped.insert(i + 1);
  }
  ASSERT_GE(dropped.size(), 15u) << "premise: the pole's right side is seen by many rings";
  PointCloud cut;
  PointField f = full.fields.front();
  f.values.clear();
  for (std::size_t i = 0; i < full.points.size(); ++i) {
    if (dropped.count(i)) continue;
    cut.points.push_back(full.points[i]);
    cut.intensity.push_back(full.intensity[i]);
    f.values.push_back(ring[i]);
  }
  cut.fields.push_back(f);
  // The scan's ring elevations, to find each edge point's ring.
  const test::ScanSpec s = spinning();
  const double half_column = 0.1 * M_PI / 180.0;
  std::size_t checked = 0;
  EXPECT_EQ(extractLidarEdges(full, sphericalOnly()).spherical.depth_dropouts, 0u);
  const LidarEdgeResult res = extractLidarEdges(cut, sphericalOnly());
  // Only the dropped firings leave depth jumps across a gap, and most of them do (28 of 29).
  EXPECT_LE(res.spherical.depth_dropouts, dropped.size());
  EXPECT_GE(res.spherical.depth_dropouts, 15u);
  for (const auto& e : res.edges.points) {
    if (e.type != EdgeType::kDepthDiscontinuous || e.bg_absent || e.outward.dot(Y) < 0.9) continue;
    if (std::abs(e.point.x() - 8.0) > 0.2) continue;
    const double el = std::atan2(e.point.z(), std::hypot(e.point.x(), e.point.y())) * 180.0 / M_PI;
    const int r = static_cast<int>(std::lround((el - s.el_min_deg) / (s.el_max_deg - s.el_min_deg) * (s.rings - 1)));
    const auto it = last_az.find(r);
    if (it == last_az.end()) continue;
    ++checked;
    // Midway to the wall's return two columns on would be a whole column (0.2 deg) past the pole.
    EXPECT_NEAR(std::atan2(e.point.y(), e.point.x()) - it->second, half_column, 0.02 * M_PI / 180.0)
        << "ring " << r << ": the edge is not half a column past the pole's last return";
  }
  EXPECT_GE(checked, 15u);
}

// A pole rising above a low wall: above the sensor (elevation > 0) nothing lies behind it, so
// there is no range jump, only the last return before the sky.
TEST(RingEdges, SkyEdgesOutlineAPoleAboveTheSensor) {
  std::vector<test::Rect> scene = roadScene();
  scene[2] = test::Rect{Eigen::Vector3d(25, 0, -1.0), Y, Z, 20.0, 0.8, 40.f};  // wall top at z = -0.2 m
  const PointCloud cloud = test::scan(scene, spinning());
  LidarEdgeOptions o = sphericalOnly();
  const LidarEdgeResult res = extractLidarEdges(cloud, o);
  std::size_t left = 0, right = 0, sky = 0;
  for (const auto& e : res.edges.points) {
    if (e.type != EdgeType::kDepthDiscontinuous || !e.bg_absent) continue;
    ++sky;
    EXPECT_NEAR(e.point.x(), 8.0, 0.1);
    EXPECT_GE(e.point.z(), 0.0) << "a sky edge below the sensor";
    // Half a column beyond the pole's last return: within one point spacing of its side.
    const double tol = 0.2 * M_PI / 180.0 * e.range + 0.02;
    const double y = e.point.y();
    const bool r = std::abs(y - (-0.85)) < tol, l = std::abs(y - (-1.15)) < tol;
    EXPECT_TRUE(l || r) << "sky edge at y = " << y;
    if (l) {
      ++left;
      EXPECT_GT(e.outward.dot(-Y), 0.9);
    }
    if (r) {
      ++right;
      EXPECT_GT(e.outward.dot(Y), 0.9);
    }
    EXPECT_EQ(e.bg_range, 0.0);
  }
  // Rings 0..6 deg: the pole's top at 2.8 m is at 19 deg, so every ring above the horizon sees it.
  EXPECT_GE(left, 5u);
  EXPECT_GE(right, 5u);
  o.spherical.ring.sky_edges = false;
  for (const auto& e : extractLidarEdges(cloud, o).edges.points) EXPECT_FALSE(e.bg_absent);
  EXPECT_GT(sky, 0u);
}

// A post 5 cm wide at 8 m is 0.36 deg, under two 0.2 deg columns: the continuity test (two more
// foreground points past the jump) cannot see it, the thin-post rule does, above the sensor only.
TEST(RingEdges, ThinPostsAboveTheSensorHaveDepthEdges) {
  std::vector<test::Rect> scene = roadScene();
  scene[1] = test::Rect{Eigen::Vector3d(8, -1, 0.5), Y, Z, 0.025, 2.3, 30.f};
  const PointCloud cloud = test::scan(scene, spinning());
  auto postEdges = [&](bool thin, std::size_t* below) {
    LidarEdgeOptions o = sphericalOnly();
    o.spherical.ring.thin_posts = thin;
    std::size_t above = 0;
    *below = 0;
    for (const auto& e : extractLidarEdges(cloud, o).edges.points) {
      if (e.type != EdgeType::kDepthDiscontinuous || std::abs(e.point.x() - 8.0) > 0.3 || std::abs(e.point.y() + 1.0) > 0.2)
        continue;
      if (e.point.z() < 0.0) {
        ++*below;
        continue;
      }
      ++above;
      // Between the post's last return and the wall's first: within a column of its side.
      const double tol = 0.2 * M_PI / 180.0 * e.range + 0.02;
      EXPECT_LT(std::min(std::abs(e.point.y() + 0.975), std::abs(e.point.y() + 1.025)), tol) << e.point.transpose();
      EXPECT_NEAR(e.bg_range, 25.0 / std::cos(std::atan2(1.0, 25.0)), 1.0);
      EXPECT_FALSE(e.bg_absent);
      // The foreground's intensity is the post's (30), not averaged with the wall behind it (40).
      EXPECT_NEAR(e.fg_intensity, 30.0, 3.0) << e.point.transpose();
    }
    return above;
  };
  std::size_t below_off = 0, below_on = 0;
  EXPECT_EQ(postEdges(false, &below_off), 0u) << "premise: the continuity test alone finds no edge on the post";
  EXPECT_GE(postEdges(true, &below_on), 10u);  // about 9 rings above the horizon, both sides
  EXPECT_EQ(below_on, below_off) << "below the sensor the thin-post rule adds nothing";
}

TEST(RingEdges, RingsAreEstimatedFromElevationBandsWithoutARingField) {
  const PointCloud with = test::scan(roadScene(), spinning());
  const PointCloud without = withoutRingField(with);
  const LidarEdgeResult a = extractLidarEdges(with, sphericalOnly());
  const LidarEdgeResult b = extractLidarEdges(without, sphericalOnly());
  EXPECT_FALSE(a.spherical.rings_estimated);
  EXPECT_EQ(b.spherical.grid, ImageGrid::kRing);
  EXPECT_TRUE(b.spherical.rings_estimated);
  EXPECT_EQ(b.spherical.height, a.spherical.height);
  ASSERT_EQ(b.edges.points.size(), a.edges.points.size());
  for (std::size_t i = 0; i < a.edges.points.size(); ++i)
    EXPECT_EQ(b.edges.points[i].point, a.edges.points[i].point);
}

TEST(RingEdges, ANonRepetitiveScanKeepsTheSphericalGrid) {
  test::ScanSpec s = spinning();
  s.rings = 0;  // jittered (azimuth, elevation): no bands
  s.step_deg = 0.3;
  const PointCloud cloud = test::scan(roadScene(), s);
  EXPECT_EQ(extractLidarEdges(cloud, sphericalOnly()).spherical.grid, ImageGrid::kSpherical);
  LidarEdgeOptions forced = sphericalOnly();
  forced.spherical.image.grid = ImageGrid::kRing;
  try {
    extractLidarEdges(cloud, forced);
    FAIL() << "a ring grid without rings must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bands"), std::string::npos) << e.what();
  }
}

TEST(RingEdges, OptionsAreChecked) {
  RingEdgeOptions o;
  EXPECT_NO_THROW(o.check());
  o.paint_min_ratio = 0.5;
  EXPECT_THROW(o.check(), Error);
  o = {};
  o.jump_min = 0.0;
  EXPECT_THROW(o.check(), Error);
  o = {};
  o.min_chain = 0;
  EXPECT_THROW(o.check(), Error);
  o = {};
  o.sky_gap_px = o.max_gap_px;  // a run that short is a dropout
  EXPECT_THROW(o.check(), Error);
}

// The ring grid's rows follow the rings' mean elevations, not their numbers, and the edges do not
// depend on the thread count: the same edges, bit for bit, with the ring ids renumbered and with
// one thread or two, both paths on.
TEST(RingEdges, SameEdgesWhateverTheRingNumbersAndTheThreadCount) {
  const PointCloud cloud = test::scan(roadScene(), spinning());
  PointCloud renumbered = cloud;
  for (double& r : renumbered.fields.front().values) r = static_cast<double>((static_cast<int>(r) * 7 + 3) % 40 + 100);
  LidarEdgeResult one, two, other;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    one = extractLidarEdges(cloud, LidarEdgeOptions{});
  }
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
    two = extractLidarEdges(cloud, LidarEdgeOptions{});
    other = extractLidarEdges(renumbered, LidarEdgeOptions{});
  }
  EXPECT_EQ(one.spherical.grid, ImageGrid::kRing);
  EXPECT_EQ(one.spherical.height, 40);
  ASSERT_GT(one.count(EdgeType::kDepthDiscontinuous), 20u);
  for (const LidarEdgeResult* r : {&two, &other}) {
    EXPECT_EQ(r->spherical.width, one.spherical.width);
    EXPECT_EQ(r->spherical.height, one.spherical.height);
    ASSERT_EQ(r->edges.points.size(), one.edges.points.size());
    for (std::size_t i = 0; i < one.edges.points.size(); ++i) {
      EXPECT_EQ(r->edges.points[i].point, one.edges.points[i].point) << i;
      EXPECT_EQ(r->edges.points[i].direction, one.edges.points[i].direction) << i;
      EXPECT_EQ(r->edges.points[i].type, one.edges.points[i].type) << i;
      EXPECT_EQ(r->edges.points[i].outward, one.edges.points[i].outward) << i;
      EXPECT_EQ(r->edges.points[i].intensity, one.edges.points[i].intensity) << i;
    }
  }
}

}  // namespace
}  // namespace mfcalib::calib
