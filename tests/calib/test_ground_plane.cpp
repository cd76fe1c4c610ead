// The RANSAC ground plane of the spherical image, against analytic scans (tests/calib/synthetic_scan.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "calib/synthetic_scan.hpp"
#include "mfcalib/calib/lidar_edges/ground_plane.hpp"
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;
using mfcalib::test::Rect;

namespace {

const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();

SphericalImage image(const std::vector<Rect>& scene, double el_min, double el_max, double az = 25.0, double step = 0.05) {
  test::ScanSpec s;
  s.az_min_deg = -az;
  s.az_max_deg = az;
  s.el_min_deg = el_min;
  s.el_max_deg = el_max;
  s.step_deg = step;
  // The image reads its points from the cloud: the clouds live as long as the test.
  static std::deque<PointCloud> clouds;
  clouds.push_back(test::scan(scene, s));
  return buildSphericalImage(clouds.back(), SphericalImageOptions{}, 0.1, 0.0, 0.15, 0.01);
}

}  // namespace

// A floor 1.6 m below the sensor, tilted 5 degrees about y, and a wall: the floor is found, with its
// tilt, and the wall's pixels are not on it.
TEST(GroundPlane, TiltedFloorUnderAWall) {
  const Eigen::Vector3d u = Eigen::AngleAxisd(5.0 * M_PI / 180.0, Y) * X;  // floor direction away from the sensor
  const Eigen::Vector3d floor_centre(10.0, 0.0, -1.6);
  const std::vector<Rect> scene = {{floor_centre, u, Y, 8.0, 8.0, 40.f}, {{14.0, 0.0, 1.0}, Y, Z, 8.0, 3.0, 60.f}};
  const SphericalImage img = image(scene, -25, 15);
  GroundPlaneOptions o;
  const GroundPlane g = findGroundPlane(img, o);
  ASSERT_TRUE(g.found);
  const Eigen::Vector3d n_true = u.cross(Y).normalized() * (u.cross(Y).z() > 0 ? 1.0 : -1.0);
  EXPECT_GT(g.normal.dot(n_true), std::cos(0.2 * M_PI / 180.0)) << g.normal.transpose();
  EXPECT_NEAR(g.offset, n_true.dot(floor_centre), 0.01);
  EXPECT_GT(g.inlier_fraction, 0.3);
  EXPECT_LT(g.inlier_fraction, 0.9);  // the wall is not ground
  EXPECT_TRUE(g.contains(floor_centre + 2.0 * u, o));
  EXPECT_FALSE(g.contains(Eigen::Vector3d(14.0, 0.0, 1.0), o));
  // Deterministic: the same image gives the same plane.
  const GroundPlane again = findGroundPlane(img, o);
  EXPECT_EQ(again.normal, g.normal);
  EXPECT_EQ(again.offset, g.offset);
}

// Walls only, or a "floor" above the sensor (a ceiling): no ground.
TEST(GroundPlane, NoFloorNoGround) {
  const SphericalImage walls = image({{{8.0, 0.0, 0.0}, Y, Z, 8.0, 6.0, 60.f}}, -20, 20);
  EXPECT_FALSE(findGroundPlane(walls, GroundPlaneOptions{}).found);
  const SphericalImage ceiling = image({{{6.0, 0.0, 1.5}, X, Y, 5.0, 6.0, 60.f}}, 5, 40);
  EXPECT_FALSE(findGroundPlane(ceiling, GroundPlaneOptions{}).found);
}

// A board in front of a wall, no floor: three points at about one height on the two define a
// near-horizontal plane whose band across them holds about 5% of the pixels (enough to pass the
// inlier fraction), but the rows above and below those pixels leave it: no ground.
TEST(GroundPlane, ABandAcrossABoardAndAWallIsNotAGround) {
  const std::vector<Rect> scene = {{{5.0, 0.0, 0.1}, Y, Z, 1.0, 0.6, 60.f}, {{8.0, 0.0, 0.0}, Y, Z, 8.0, 5.0, 60.f}};
  const SphericalImage img = image(scene, -14, 14, 20.0, 0.04);  // test_spherical_edges' board scan
  EXPECT_FALSE(findGroundPlane(img, GroundPlaneOptions{}).found);
  GroundPlaneOptions o;
  o.neighbour_deg = 0.05;  // the neighbour one row away: still inside the band
  EXPECT_TRUE(findGroundPlane(img, o).found);
}

// On the ground, the intensity is divided by the cosine of the incidence; elsewhere it is kept.
TEST(GroundPlane, DividesOnlyGroundPixelsByTheirIncidence) {
  const std::vector<Rect> scene = {{{10.0, 0.0, -1.6}, X, Y, 8.0, 8.0, 40.f}, {{14.0, 0.0, 1.0}, Y, Z, 8.0, 3.0, 60.f}};
  const SphericalImage img = image(scene, -25, 15);
  GroundPlaneOptions o;
  const GroundPlane g = findGroundPlane(img, o);
  ASSERT_TRUE(g.found);
  std::vector<float> inten(img.intensity);
  const double min_cos = 0.1;
  divideByGroundIncidence(img, g, groundPixels(img, g, o), min_cos, inten.data());
  int ground = 0, wall = 0;
  for (int p = 0; p < img.width * img.height; ++p) {
    if (!img.filled(p)) continue;
    const Eigen::Vector3d P = img.fg_centroid[p].cast<double>();
    if (std::abs(P.z() + 1.6) < 0.02) {
      // Exactly the fitted plane's cosine; and that is the true one (the floor lies 1.6 m below
      // the sensor) to sin(0.2 deg), the normal bound TiltedFloorUnderAWall asserts.
      const double c = std::max(min_cos, std::abs(g.normal.dot(P.normalized())));
      EXPECT_NEAR(inten[p], img.intensity[p] / c, 1e-5 * inten[p]);
      EXPECT_NEAR(c, std::max(min_cos, 1.6 / P.norm()), std::sin(0.2 * M_PI / 180.0));
      ++ground;
    } else if (std::abs(P.x() - 14.0) < 0.02 && P.z() > 0.0) {
      EXPECT_EQ(inten[p], img.intensity[p]);
      ++wall;
    }
  }
  EXPECT_GT(ground, 1000);
  EXPECT_GT(wall, 1000);
}
