// Rings from the firing order (core/firing_order.hpp) and the ring field of KITTI .bin captures:
// synthetic sweeps laser by laser whose cones cross at short range (as an HDL-64's two blocks do),
// orders that are not firing orders, and the shared KITTI frame (skipped when absent).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>

#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/firing_order.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

struct SweepSpec {
  int lasers = 32;
  double seam_deg = 10.0;         // where every laser's sweep starts
  double step_deg = 0.18;
  bool ccw = true;
  double first_laser_late_deg = 0.0;  // the first laser's first returns missing (sky)
  double last_laser_short_deg = 0.0;  // the last laser's last returns missing
  double dropout = 0.05;          // fraction of returns missing anywhere
};

struct Sweep {
  PointCloud cloud;
  std::vector<int> laser;  // the truth, per point
};

// Lasers from +2 deg down to -24 deg; the upper half sits 0.2 m above the origin, the lower half
// 0.1 m (so that their cones cross at short range), over a ground 1.7 m below and a wavy wall.
Sweep sweepLaserByLaser(const SweepSpec& s) {
  Sweep out;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int steps = static_cast<int>(std::floor(360.0 / s.step_deg));
  for (int k = 0; k < s.lasers; ++k) {
    const double theta = (2.0 - 26.0 * k / (s.lasers - 1)) * kDeg;
    const double h = k < s.lasers / 2 ? 0.2 : 0.1;
    for (int j = 0; j < steps; ++j) {
      const double swept = j * s.step_deg;
      if (k == 0 && swept < s.first_laser_late_deg) continue;
      if (k == s.lasers - 1 && swept > 360.0 - s.last_laser_short_deg) continue;
      if (u(rng) < s.dropout) continue;
      const double a = (s.seam_deg + (s.ccw ? swept : -swept)) * kDeg;
      const double wall = 8.0 + 4.0 * std::sin(3.0 * a);
      double t = wall / std::cos(theta);
      if (theta < 0.0) t = std::min(t, (-1.7 - h) / std::sin(theta));
      const Eigen::Vector3d p(t * std::cos(theta) * std::cos(a), t * std::cos(theta) * std::sin(a), h + t * std::sin(theta));
      out.cloud.points.push_back(p.cast<float>());
      out.cloud.intensity.push_back(10.0f);
      out.laser.push_back(k);
    }
  }
  return out;
}

void expectExact(const Sweep& s, const FiringOrderRings& r, int lasers) {
  ASSERT_TRUE(r.ok) << r.problem;
  EXPECT_EQ(r.rings, lasers);
  ASSERT_EQ(r.ring.size(), s.laser.size());
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < s.laser.size(); ++i) wrong += r.ring[i] != s.laser[i];
  EXPECT_EQ(wrong, 0u);
  EXPECT_GT(r.consistent_fraction, 0.99);
}

TEST(FiringOrder, RingsOfASweepLaserByLaser) {
  const Sweep s = sweepLaserByLaser({});
  const FiringOrderRings r = ringsFromFiringOrder(s.cloud);
  expectExact(s, r, 32);
  EXPECT_TRUE(r.counter_clockwise);
  EXPECT_NEAR(r.seam_azimuth_deg, 10.0, 0.2);
}

// The synthetic lasers' elevations overlap: seen from the origin a laser 0.2 m above it looks up by
// 0.2 m / range, so a laser's near points reach above its upper neighbour's far ones, and
// elevation bands (what the calibrator estimates rings from) cannot tell them apart.
TEST(FiringOrder, ElevationBandsOverlapYetTheOrderGivesTheRings) {
  const Sweep s = sweepLaserByLaser({});
  float upper_min = INFINITY, lower_max = -INFINITY;
  for (std::size_t i = 0; i < s.laser.size(); ++i) {
    const Eigen::Vector3f& p = s.cloud.points[i];
    const float el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    if (s.laser[i] == 3) upper_min = std::min(upper_min, el);
    if (s.laser[i] == 4) lower_max = std::max(lower_max, el);
  }
  EXPECT_GT(lower_max, upper_min);
  expectExact(s, ringsFromFiringOrder(s.cloud), 32);
}

// A first laser that starts late (no return in the first 40 deg) must not move the seam: the next
// lasers' first 40 deg would otherwise land in the laser before them.
TEST(FiringOrder, ALateFirstLaserDoesNotMoveTheSeam) {
  SweepSpec spec;
  spec.first_laser_late_deg = 40.0;
  spec.last_laser_short_deg = 15.0;
  const Sweep s = sweepLaserByLaser(spec);
  const FiringOrderRings r = ringsFromFiringOrder(s.cloud);
  expectExact(s, r, 32);
  EXPECT_NEAR(r.seam_azimuth_deg, 10.0, 0.2);
}

TEST(FiringOrder, ClockwiseSweepsAcrossTheBackOfTheSensor) {
  SweepSpec spec;
  spec.ccw = false;
  spec.seam_deg = 178.0;  // every laser crosses atan2's +-180 deg early in its sweep
  spec.lasers = 64;
  const Sweep s = sweepLaserByLaser(spec);
  const FiringOrderRings r = ringsFromFiringOrder(s.cloud);
  expectExact(s, r, 64);
  EXPECT_FALSE(r.counter_clockwise);
}

// Stored firing by firing (every laser at one azimuth, then the next azimuth), as road-b's PCD is:
// the points sweep one turn, not one per laser.
TEST(FiringOrder, FiringByFiringIsRefused) {
  const Sweep s = sweepLaserByLaser({});
  std::vector<std::size_t> order(s.laser.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto swept = [&](std::size_t i) {
    const Eigen::Vector3f& p = s.cloud.points[i];
    double a = std::atan2(p.y(), p.x()) / kDeg - 10.0;
    return a < 0 ? a + 360.0 : a;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return swept(a) < swept(b); });
  const FiringOrderRings r = ringsFromFiringOrder(s.cloud.select(order));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.ring.empty());
  EXPECT_NE(r.problem.find("turns"), std::string::npos) << r.problem;
}

TEST(FiringOrder, AShuffledCloudIsRefused) {
  const Sweep s = sweepLaserByLaser({});
  std::vector<std::size_t> order(s.laser.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(3));
  const FiringOrderRings r = ringsFromFiringOrder(s.cloud.select(order));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.problem.find("both ways"), std::string::npos) << r.problem;
}

// Laser by laser, but each "laser" wanders in elevation: not cones, refused.
TEST(FiringOrder, TurnsThatAreNotConesAreRefused) {
  Sweep s = sweepLaserByLaser({});
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> z(-3.0f, 3.0f);
  for (auto& p : s.cloud.points) p.z() = z(rng);
  const FiringOrderRings r = ringsFromFiringOrder(s.cloud);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.problem.find("cones"), std::string::npos) << r.problem;
}

TEST(FiringOrder, TooFewPointsOrTurnsAreRefused) {
  SweepSpec spec;
  spec.lasers = 4;
  const Sweep s = sweepLaserByLaser(spec);
  const FiringOrderRings r = ringsFromFiringOrder(s.cloud);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.problem.find("4.00 turns"), std::string::npos) << r.problem;
  EXPECT_FALSE(ringsFromFiringOrder(PointCloud{}).ok);
}

// A temporary capture folder with a KITTI .bin.
struct BinCapture {
  fs::path dir;
  explicit BinCapture(const PointCloud& cloud) {
    dir = fs::temp_directory_path() / ("mfcalib_firing_order_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream bin(dir / "scan.bin", std::ios::binary);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const float v[4] = {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(), cloud.intensity[i]};
      bin.write(reinterpret_cast<const char*>(v), sizeof(v));
    }
    CameraModel cam;
    cam.width = 640;
    cam.height = 480;
    cam.fx = cam.fy = 500;
    cam.cx = 320;
    cam.cy = 240;
    writeCameraYaml(dir / "camera.yaml", cam);
    std::ofstream(dir / "capture.yaml") << "format: mfcalib-capture/1\nlidar_model: spin64\ncloud: scan.bin\ncamera: camera.yaml\n";
  }
  ~BinCapture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

bool mentions(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines)
    if (l.find(part) != std::string::npos) return true;
  return false;
}

TEST(FiringOrder, AKittiBinCaptureGetsItsRingField) {
  const Sweep s = sweepLaserByLaser({});
  BinCapture cap(s.cloud);
  const CaptureManifest m = readCaptureManifest(cap.dir);
  Capture c;
  try {
    c = loadCapture(m);
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  const PointField* ring = c.cloud.field("ring");
  ASSERT_NE(ring, nullptr);
  EXPECT_EQ(ring->type, FieldType::kU16);
  for (std::size_t i = 0; i < s.laser.size(); ++i) ASSERT_EQ(ring->values[i], s.laser[i]) << i;
  EXPECT_TRUE(mentions(c.notes, "ring field derived from the firing order: 32 lasers")) << c.notes.size();

  // Asked only for intensity: no ring field is made.
  CaptureLoadOptions only_intensity;
  only_intensity.cloud_fields = std::vector<std::string>{"intensity"};
  EXPECT_EQ(loadCapture(m, only_intensity).cloud.field("ring"), nullptr);
}

TEST(FiringOrder, AKittiBinOutOfFiringOrderIsSaidSo) {
  const Sweep s = sweepLaserByLaser({});
  std::vector<std::size_t> order(s.laser.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(3));
  BinCapture cap(s.cloud.select(order));
  const Capture c = loadCapture(readCaptureManifest(cap.dir));
  EXPECT_EQ(c.cloud.field("ring"), nullptr);
  EXPECT_TRUE(mentions(c.warnings, "not in the firing order")) << c.warnings.size();
}

// The shared KITTI frame (an HDL-64E): 64 lasers, each with about as many points as the others,
// in order of elevation from the top.
TEST(FiringOrder, TheSharedKittiFrameHas64RingsInElevationOrder) {
  const fs::path file = fs::path(MFCALIB_SHARED_DIR) / "data/real/kitti-object-000001/velodyne.bin";
  if (!fs::exists(file)) GTEST_SKIP() << "real capture not found: " << file;
  const PointCloud cloud = readPointCloud(file);
  const FiringOrderRings r = ringsFromFiringOrder(cloud);
  ASSERT_TRUE(r.ok) << r.problem;
  std::cout << "KITTI frame: " << r.rings << " lasers, seam at " << r.seam_azimuth_deg << " deg, "
            << 100.0 * r.consistent_fraction << " % of the far points on their laser's cone\n";
  EXPECT_EQ(r.rings, 64);
  EXPECT_TRUE(r.counter_clockwise);
  EXPECT_NEAR(r.seam_azimuth_deg, 0.0, 1.0);  // KITTI cuts its scans straight ahead
  EXPECT_GT(r.consistent_fraction, 0.95);
  std::vector<std::vector<float>> el(64);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    el[r.ring[i]].push_back(std::atan2(p.z(), std::hypot(p.x(), p.y())) / static_cast<float>(kDeg));
  }
  const double mean = double(cloud.size()) / 64.0;
  std::vector<double> med(64);
  for (int k = 0; k < 64; ++k) {
    auto& e = el[static_cast<std::size_t>(k)];
    EXPECT_GT(double(e.size()), 0.5 * mean) << "laser " << k;
    EXPECT_LT(double(e.size()), 1.5 * mean) << "laser " << k;
    std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
    med[static_cast<std::size_t>(k)] = e[e.size() / 2];
  }
  EXPECT_NEAR(med.front(), 2.0, 1.0);    // the HDL-64E looks from about +2 deg ...
  EXPECT_NEAR(med.back(), -24.0, 1.5);   // ... down to about -24.8 deg
  for (int k = 1; k < 64; ++k) EXPECT_LT(med[static_cast<std::size_t>(k)], med[static_cast<std::size_t>(k - 1)]) << "laser " << k;
}

}  // namespace
}  // namespace mfcalib
