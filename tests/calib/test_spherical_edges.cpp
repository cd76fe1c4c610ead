// Depth-discontinuous and intensity edges from the spherical image, against analytic scenes.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

#include "calib/synthetic_scan.hpp"
#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;
using mfcalib::test::Rect;

namespace {

const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                      Z = Eigen::Vector3d::UnitZ();
constexpr double kRes = 0.1 * M_PI / 180.0;  // default image resolution (rad)

// A board (x = 5, y in [-1, 1], z in [-0.5, 0.7]) floating 3 m in front of a wall (x = 8), both
// equally bright: only the depth test can see its outline.
std::vector<Rect> boardScene(float board_intensity = 60.f) {
  return {{{5.0, 0.0, 0.1}, Y, Z, 1.0, 0.6, board_intensity},
          {{8.0, 0.0, 0.0}, Y, Z, 8.0, 5.0, 60.f}};
}

test::ScanSpec boardSpec() {
  test::ScanSpec s;
  s.az_min_deg = -20;
  s.az_max_deg = 20;
  s.el_min_deg = -14;
  s.el_max_deg = 14;
  s.step_deg = 0.04;
  return s;
}

// In-plane distance of a board point (y, z) to the board outline, and the outline's outward
// normal and tangent there.
double outlineDistance(const Eigen::Vector3d& p, Eigen::Vector3d* outward, Eigen::Vector3d* tangent) {
  const double d[4] = {std::abs(p.y() + 1.0), std::abs(p.y() - 1.0), std::abs(p.z() + 0.5),
                       std::abs(p.z() - 0.7)};
  const Eigen::Vector3d o[4] = {-Y, Y, -Z, Z};
  const int k = static_cast<int>(std::min_element(d, d + 4) - d);
  if (outward) *outward = o[k];
  if (tangent) *tangent = k < 2 ? Z : Y;
  return d[k];
}

LidarEdgeOptions sphericalOnly() {
  LidarEdgeOptions o;
  o.depth_continuous.enabled = false;
  return o;
}

/// A fine, noisy scan 40 deg wide of Lambertian surfaces below the sensor, between two elevations:
/// the ground-compensation tests' view.
test::ScanSpec groundScan(double el_min_deg, double el_max_deg) {
  test::ScanSpec spec;
  spec.az_min_deg = -20;
  spec.az_max_deg = 20;
  spec.el_min_deg = el_min_deg;
  spec.el_max_deg = el_max_deg;
  spec.step_deg = 0.03;
  spec.intensity_sigma = 0.5;
  spec.lambertian = true;
  return spec;
}

}  // namespace

TEST(SphericalEdges, BoardInFrontOfWallGivesForegroundOutline) {
  const PointCloud cloud = test::scan(boardScene(), boardSpec());
  const LidarEdgeResult res = extractLidarEdges(cloud, sphericalOnly());
  EXPECT_EQ(res.spherical.grid, ImageGrid::kSpherical);
  EXPECT_EQ(res.count(EdgeType::kIntensity), 0u);  // equally bright: no intensity edge
  ASSERT_GT(res.count(EdgeType::kDepthDiscontinuous), 400u);
  std::set<int> covered;
  std::size_t good_normal = 0, good_dir = 0, n = 0;
  for (const auto& e : res.edges.points) {
    if (e.type != EdgeType::kDepthDiscontinuous) continue;
    ++n;
    // On the board (foreground), never on the wall.
    ASSERT_NEAR(e.point.x(), 5.0, 0.02) << e.point.transpose();
    Eigen::Vector3d out_true, tan_true;
    const double dist = outlineDistance(e.point, &out_true, &tan_true);
    // Within one pixel (angular resolution x range) of the outline, and inside the board.
    EXPECT_LT(dist, kRes * e.range) << e.point.transpose();
    EXPECT_LE(std::abs(e.point.y()), 1.0 + 0.003);
    EXPECT_LE(e.point.z(), 0.7 + 0.003);
    EXPECT_GE(e.point.z(), -0.5 - 0.003);
    // Outward: unit, perpendicular to the ray, away from the board.
    const Eigen::Vector3d ray = e.point.normalized();
    EXPECT_NEAR(e.outward.norm(), 1.0, 1e-9);
    EXPECT_LT(std::abs(e.outward.dot(ray)), 1e-6);
    const bool corner = std::abs(std::abs(e.point.y()) - 1.0) < 0.05 &&
                        (std::abs(e.point.z() + 0.5) < 0.05 || std::abs(e.point.z() - 0.7) < 0.05);
    if (!corner) {
      EXPECT_GT(e.outward.dot(out_true), 0.7) << e.point.transpose();
      if (std::abs(e.direction.dot(tan_true)) > 0.95) ++good_dir;
    } else {
      ++good_dir;
    }
    if (e.normal.dot(-X) > 0.98) ++good_normal;
    // Perimeter position, for coverage (5 cm bins).
    const double s = tan_true == Z ? e.point.z() + (e.point.y() > 0 ? 10 : 20) : e.point.y() + (e.point.z() > 0 ? 30 : 40);
    covered.insert(static_cast<int>(std::floor(s / 0.05)));
  }
  EXPECT_GT(double(good_normal) / n, 0.8);
  EXPECT_GT(double(good_dir) / n, 0.9);
  EXPECT_GT(double(covered.size()) / (2 * 1.2 / 0.05 + 2 * 2.0 / 0.05), 0.9);
}

// A board whose outline wavers by +-6 mm from pulse to pulse (a detection near its threshold):
// the outermost foreground points are the far end of that spread, and only the boundary that
// best separates foreground from background points finds its middle, the mean outline.
TEST(SphericalEdges, WaveringOutlineIsFoundAtItsMiddle) {
  test::ScanSpec spec = boardSpec();  // denser, as 30 s of Avia accumulation (~20 points per pixel)
  spec.az_min_deg = -14;
  spec.az_max_deg = 14;
  spec.el_min_deg = -8;
  spec.el_max_deg = 10;
  spec.step_deg = 0.02;
  spec.edge_fuzz = 0.006;
  const PointCloud cloud = test::scan(boardScene(), spec);
  auto topEdgeOffset = [&](bool overlap_boundary) {
    LidarEdgeOptions o = sphericalOnly();
    o.spherical.depth.overlap_boundary = overlap_boundary;
    const LidarEdgeResult res = extractLidarEdges(cloud, o);
    double sum = 0.0;
    int n = 0;
    for (const auto& e : res.edges.points)
      if (e.type == EdgeType::kDepthDiscontinuous && std::abs(e.point.z() - 0.7) < 0.03 && std::abs(e.point.y()) < 0.8) {
        sum += e.point.z() - 0.7;  // + = beyond the outline
        ++n;
      }
    EXPECT_GT(n, 100);
    return n > 0 ? sum / n : NAN;
  };
  const double with = topEdgeOffset(true), without = topEdgeOffset(false);
  EXPECT_LT(std::abs(with), 0.002) << "mean offset of the top edge, m (midpoint rule alone: " << without << ")";
  EXPECT_GT(without, 0.0035) << "the midpoint rule alone should sit near the outer end of the spread";
}

TEST(SphericalEdges, PaintedStripeGivesIntensityEdges) {
  Rect wall{{6.0, 0.0, 0.0}, Y, Z, 6.0, 4.0, 40.f};
  wall.stripe_lo = -0.3;
  wall.stripe_hi = 0.3;
  wall.stripe_intensity = 120.f;
  test::ScanSpec s = boardSpec();
  const PointCloud cloud = test::scan({wall}, s);
  const LidarEdgeResult res = extractLidarEdges(cloud, sphericalOnly());
  EXPECT_EQ(res.count(EdgeType::kDepthDiscontinuous), 0u);
  ASSERT_GT(res.count(EdgeType::kIntensity), 200u);
  std::set<int> covered[2];
  for (const auto& e : res.edges.points) {
    ASSERT_EQ(e.type, EdgeType::kIntensity);
    EXPECT_NEAR(e.point.x(), 6.0, 0.01);
    // On one of the stripe's two borders, at pixel precision.
    EXPECT_LT(std::abs(std::abs(e.point.y()) - 0.3), 1.5 * kRes * e.range) << e.point.transpose();
    EXPECT_GT(e.normal.dot(-X), 0.98);
    EXPECT_GT(std::abs(e.direction.dot(Z)), 0.95);
    EXPECT_EQ(e.outward, Eigen::Vector3d::Zero());
    covered[e.point.y() > 0].insert(static_cast<int>(std::floor(e.point.z() / 0.05)));
  }
  // The borders span the vertical field of view at x = 6: |z| < 6 tan(14 deg) = 1.50 m.
  for (const auto& c : covered) EXPECT_GT(double(c.size()) / (2 * 1.45 / 0.05), 0.85);
}

// A paint line (reflectivity 0.65 against 0.3) across a plaza 12 m ahead, seen from 1.6 m: the
// echo falls with cos(incidence) = 0.13, so the line steps 7 grey levels, under Canny's
// thresholds. On the ground plane the compensation divides by that cosine and finds both sides.
TEST(SphericalEdges, GroundIncidenceCompensationFindsFarPaint) {
  const test::ScanSpec spec = groundScan(-12, -4);
  Rect plaza{{15.0, 0.0, -1.6}, X, Y, 10.0, 10.0, 45.f};
  plaza.stripe_lo = -3.0;  // x in [12, 12.5]
  plaza.stripe_hi = -2.5;
  plaza.stripe_intensity = 97.f;
  const PointCloud cloud = test::scan({plaza}, spec);
  auto paintEdges = [&](bool compensate) {
    LidarEdgeOptions o = sphericalOnly();
    o.spherical.intensity.incidence_compensation = compensate;
    const LidarEdgeResult res = extractLidarEdges(cloud, o);
    if (compensate) {
      EXPECT_TRUE(res.spherical.ground_found);
      EXPECT_GT(res.spherical.ground_inlier_fraction, 0.9);
    }
    std::size_t near = 0, far = 0, primary = 0, n = 0;
    for (const auto& e : res.edges.points) {
      if (e.type != EdgeType::kIntensity) continue;
      EXPECT_NEAR(e.point.z(), -1.6, 0.05);
      if (std::abs(e.point.x() - 12.0) < 0.25) ++near;
      if (std::abs(e.point.x() - 12.5) < 0.25) ++far;
      primary += e.primary ? 1 : 0;
      ++n;
    }
    if (!compensate) {
      EXPECT_EQ(primary, n);  // without the division every edge is primary
    }
    return std::make_tuple(near, far, primary);
  };
  const auto without = paintEdges(false), with = paintEdges(true);
  EXPECT_LT(std::get<0>(without) + std::get<1>(without), 20u) << "the raw step should be under Canny's thresholds";
  EXPECT_GT(std::get<0>(with), 100u);
  EXPECT_GT(std::get<1>(with), 100u);
  // Edges the division reveals are not primary (the calibrator refines with them, calibrator.hpp);
  // at most those near the few the raw image had are.
  EXPECT_LE(std::get<2>(with), 3 * (std::get<0>(without) + std::get<1>(without)) + 10u);
}

// A wall standing on a floor 1.6 m below the sensor, both of one reflectivity. The wall's foot
// lies within the ground plane's inlier tolerance (5 cm), so the compensation divides it by the
// floor's grazing cosine too: a bright band whose top, 5 cm up the wall, is no edge of the scene.
// It must not become an intensity edge; the crease itself (a raw step, primary) may.
TEST(SphericalEdges, TheCompensationMakesNoEdgeAtTheTopOfTheWallsFoot) {
  const test::ScanSpec spec = groundScan(-22, -8);
  const std::vector<Rect> scene{{{4.0, 0.0, -1.6}, X, Y, 4.0, 6.0, 60.f},   // floor, x in [0, 8]
                                {{6.0, 0.0, 0.4}, Y, Z, 6.0, 2.0, 60.f}};  // wall at x = 6, z in [-1.6, 2.4]
  const PointCloud cloud = test::scan(scene, spec);
  auto footEdges = [&](int clearance) {
    LidarEdgeOptions o = sphericalOnly();
    o.spherical.depth.enabled = false;
    o.spherical.intensity.ground_border_clearance_px = clearance;
    const LidarEdgeResult res = extractLidarEdges(cloud, o);
    EXPECT_TRUE(res.spherical.ground_found);
    std::size_t band_top = 0;
    for (const auto& e : res.edges.points)
      if (e.type == EdgeType::kIntensity && std::abs(e.point.x() - 6.0) < 0.05 && e.point.z() > -1.6 + 0.025 &&
          e.point.z() < -1.6 + 0.12)
        ++band_top;
    return std::make_pair(band_top, res.spherical.intensity_rejected_ground_border);
  };
  const auto [off, off_rejected] = footEdges(-1);
  const auto [on, on_rejected] = footEdges(2);
  EXPECT_GT(off, 100u) << "premise: without the clearance the band's top is an edge";
  EXPECT_EQ(off_rejected, 0u);
  EXPECT_LT(on, off / 20 + 1) << "with it, the band's top is not";
  EXPECT_GT(on_rejected, 100u);
}

TEST(SphericalEdges, RingFieldSelectsRingImage) {
  test::ScanSpec s = boardSpec();
  s.rings = 48;
  s.az_min_deg = -40;
  s.az_max_deg = 40;
  s.step_deg = 0.1;
  const PointCloud cloud = test::scan(boardScene(), s);
  LidarEdgeOptions opt = sphericalOnly();
  opt.spherical.image.ring_azimuth_resolution_deg = 0.1;
  const LidarEdgeResult res = extractLidarEdges(cloud, opt);
  EXPECT_EQ(res.spherical.grid, ImageGrid::kRing);
  EXPECT_EQ(res.spherical.height, 48);
  EXPECT_NEAR(res.spherical.width, 800, 1);  // 80 degrees at 0.1
  // The board's vertical sides, seen by every ring that crosses it.
  std::size_t sides = 0;
  for (const auto& e : res.edges.points) {
    if (e.type != EdgeType::kDepthDiscontinuous) continue;
    ASSERT_NEAR(e.point.x(), 5.0, 0.02);
    const double dy = std::abs(std::abs(e.point.y()) - 1.0);
    if (dy < 0.1 * M_PI / 180.0 * e.range) {
      ++sides;
      EXPECT_GT(e.outward.dot(e.point.y() > 0 ? Y : -Y), 0.9);
    }
  }
  // Rings crossing the board: elevations within [atan(-0.5/5), atan(0.7/5)] ~ 13.6 deg of 28.
  EXPECT_GT(sides, 2u * 18u);
  opt.spherical.image.grid = ImageGrid::kSpherical;  // forced
  EXPECT_EQ(extractLidarEdges(cloud, opt).spherical.grid, ImageGrid::kSpherical);
}

TEST(SphericalEdges, NoIntensityWarnsAndKeepsDepthEdges) {
  test::ScanSpec s = boardSpec();
  s.with_intensity = false;
  const PointCloud cloud = test::scan(boardScene(), s);
  ASSERT_FALSE(cloud.hasIntensity());
  const LidarEdgeResult res = extractLidarEdges(cloud, LidarEdgeOptions{});
  EXPECT_FALSE(res.intensity_available);
  EXPECT_FALSE(res.intensity_used);
  EXPECT_EQ(res.count(EdgeType::kIntensity), 0u);
  EXPECT_GT(res.count(EdgeType::kDepthDiscontinuous), 400u);
  bool warned = false;
  for (const auto& w : res.warnings) warned |= w.find("no intensity") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(SphericalEdges, BrightBoardIsStillADepthEdgeNotAnIntensityEdge) {
  const PointCloud cloud = test::scan(boardScene(150.f), boardSpec());
  const LidarEdgeResult res = extractLidarEdges(cloud, sphericalOnly());
  EXPECT_GT(res.count(EdgeType::kDepthDiscontinuous), 400u);
  EXPECT_GT(res.spherical.canny_pixels, 400u);  // Canny sees the outline ...
  EXPECT_EQ(res.count(EdgeType::kIntensity), 0u);  // ... but it is the depth test's
}

TEST(SphericalEdges, DeterministicWhateverTheThreadCount) {
  const PointCloud cloud = test::scan(boardScene(150.f), boardSpec());
  LidarEdgeResult one;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    one = extractLidarEdges(cloud, LidarEdgeOptions{});
  }
  const LidarEdgeResult many = extractLidarEdges(cloud, LidarEdgeOptions{});
  ASSERT_EQ(one.edges.points.size(), many.edges.points.size());
  for (std::size_t i = 0; i < one.edges.points.size(); ++i) {
    EXPECT_EQ(one.edges.points[i].point, many.edges.points[i].point);
    EXPECT_EQ(one.edges.points[i].type, many.edges.points[i].type);
  }
}

TEST(SphericalEdges, BadInput) {
  EXPECT_THROW(extractLidarEdges(PointCloud{}, LidarEdgeOptions{}), Error);
  PointCloud nan;
  nan.points.assign(5000, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  try {
    extractLidarEdges(nan, LidarEdgeOptions{});
    FAIL() << "all-NaN cloud accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("valid points"), std::string::npos) << e.what();
  }
  PointCloud few;
  few.points.assign(50, Eigen::Vector3f(3, 0, 0));
  EXPECT_THROW(extractLidarEdges(few, LidarEdgeOptions{}), Error);
  PointCloud zeros;  // Livox no-returns: all at the origin
  zeros.points.assign(5000, Eigen::Vector3f::Zero());
  EXPECT_THROW(extractLidarEdges(zeros, LidarEdgeOptions{}), Error);

  // NaN points mixed into a good cloud are ignored: same edges as without them.
  PointCloud cloud = test::scan(boardScene(), boardSpec());
  const LidarEdgeResult clean = extractLidarEdges(cloud, sphericalOnly());
  PointCloud dirty = cloud;
  for (std::size_t i = 0; i < dirty.size(); i += 97) {
    dirty.points.insert(dirty.points.begin() + static_cast<std::ptrdiff_t>(i),
                        Eigen::Vector3f(NAN, 1.f, 2.f));
    dirty.intensity.insert(dirty.intensity.begin() + static_cast<std::ptrdiff_t>(i), 10.f);
  }
  const LidarEdgeResult r = extractLidarEdges(dirty, sphericalOnly());
  EXPECT_GT(r.nonfinite_points, 100u);
  EXPECT_EQ(r.count(EdgeType::kDepthDiscontinuous), clean.count(EdgeType::kDepthDiscontinuous));

  PointCloud bad_i = cloud;
  bad_i.intensity.pop_back();
  EXPECT_THROW(extractLidarEdges(bad_i, LidarEdgeOptions{}), Error);

  LidarEdgeOptions ring = sphericalOnly();
  ring.spherical.image.grid = ImageGrid::kRing;
  EXPECT_THROW(extractLidarEdges(cloud, ring), Error);  // no ring field

  LidarEdgeOptions o;
  o.spherical.image.resolution_deg = 0.0;
  EXPECT_THROW(o.check(), Error);
  o = {};
  o.spherical.intensity.canny_low = 100;
  o.spherical.intensity.canny_high = 50;
  EXPECT_THROW(o.check(), Error);
  o = {};
  o.max_range = 0.05;
  EXPECT_THROW(o.check(), Error);
}
