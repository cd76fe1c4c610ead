// Benchmark of the LiDAR edge extraction (calib/lidar_edges.hpp) on a large synthetic cloud:
// an Avia-like scan (70.4 x 77.2 degrees, directions uniform in angle, 7.2 M points = 30 s at
// 240 k points/s) of a room with boxes and painted stripes. Prints the time per stage.
//   bench_lidar_edges [points=7200000] [repeats=1] [all|dc|sph] [threads=0]
// (dc/sph: one path only; threads > 0 caps TBB, e.g. 1 to measure the CPU cost on a busy machine)
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <tbb/global_control.h>
#include <string>
#include <vector>

#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"
#include "mfcalib/core/error.hpp"

namespace {

struct Box {  // axis-aligned; intensity per box
  Eigen::Vector3d lo, hi;
  float intensity;
};

// Nearest hit of the ray with the inside of the room (a box seen from within) or a box (from outside).
bool cast(const std::vector<Box>& boxes, const Box& room, const Eigen::Vector3d& d, double& t_hit,
          float& inten) {
  t_hit = INFINITY;
  for (const Box& b : boxes) {  // slab test
    double t0 = 0.0, t1 = INFINITY;
    for (int k = 0; k < 3; ++k) {
      const double inv = 1.0 / d(k);
      double a = b.lo(k) * inv, c = b.hi(k) * inv;
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
    }
    if (t0 < t1 && t0 > 0.0 && t0 < t_hit) {
      t_hit = t0;
      inten = b.intensity;
    }
  }
  double t_room = INFINITY;
  for (int k = 0; k < 3; ++k) {
    const double wall = d(k) > 0 ? room.hi(k) : room.lo(k);
    if (std::abs(d(k)) > 1e-12) t_room = std::min(t_room, wall / d(k));
  }
  if (t_room < t_hit) {
    t_hit = t_room;
    const Eigen::Vector3d p = t_room * d;
    // Painted stripes (0.5 m wide, every 2 m) on the walls; floor darker.
    const bool stripe = std::fmod(std::abs(p.y() + p.z() + 100.0), 2.0) < 0.5;
    inten = p.z() < room.lo(2) + 1e-6 ? 25.f : stripe ? 110.f : 50.f;
  }
  return std::isfinite(t_hit);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mfcalib;
  const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 7'200'000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 1;
  const std::string which = argc > 3 ? argv[3] : "all";
  const int threads = argc > 4 ? std::atoi(argv[4]) : 0;
  std::unique_ptr<tbb::global_control> cap;
  if (threads > 0)
    cap = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  calib::LidarEdgeOptions options;
  if (which == "dc") options.spherical.depth.enabled = options.spherical.intensity.enabled = false;
  if (which == "sph") options.depth_continuous.enabled = false;
  const Box room{{-2.0, -9.0, -1.3}, {16.0, 9.0, 3.5}, 0.f};
  std::vector<Box> boxes;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(4.0, 13.0), uy(-7.0, 7.0), us(0.4, 1.6), ui(20, 140);
  for (int i = 0; i < 24; ++i) {
    const Eigen::Vector3d c(ux(rng), uy(rng), 0.0), h(us(rng) / 2, us(rng) / 2, us(rng));
    const Eigen::Vector3d lo(c.x() - h.x(), c.y() - h.y(), room.lo(2) + (i % 3 == 0 ? 0.8 : 0.0));
    boxes.push_back({lo, lo + Eigen::Vector3d(2 * h.x(), 2 * h.y(), h.z()), float(ui(rng))});
  }
  PointCloud cloud;
  cloud.points.reserve(n);
  cloud.intensity.reserve(n);
  std::uniform_real_distribution<double> az(-35.2, 35.2), el(-38.6, 38.6);
  std::normal_distribution<double> noise(0.0, 1.0);
  const auto tg = std::chrono::steady_clock::now();
  while (cloud.points.size() < n) {
    const double a = az(rng) * M_PI / 180, e = el(rng) * M_PI / 180;
    const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    double t;
    float inten = 0.f;
    if (!cast(boxes, room, d, t, inten)) continue;
    t += 0.01 * noise(rng);  // 1 cm range noise
    cloud.points.push_back((t * d).cast<float>());
    cloud.intensity.push_back(static_cast<float>(inten + 3.0 * noise(rng)));
  }
  std::printf("synthetic cloud: %zu points (%.1f s to generate)\n", cloud.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - tg).count());
  try {
    for (int r = 0; r < repeats; ++r) {
      const calib::LidarEdgeResult res = calib::extractLidarEdges(cloud, options);
      const auto& t = res.timings;
      std::printf("edges: %zu depth-continuous, %zu depth-discontinuous, %zu intensity; %zu planes\n",
                  res.count(calib::EdgeType::kDepthContinuous),
                  res.count(calib::EdgeType::kDepthDiscontinuous),
                  res.count(calib::EdgeType::kIntensity), res.planes_found);
      std::printf("image %dx%d (%s), %zu filled pixels\n", res.spherical.width, res.spherical.height,
                  calib::imageGridName(res.spherical.grid).c_str(), res.spherical.filled_pixels);
      std::printf(
          "time [s]: total %.3f | depth-continuous %.3f (voxelize %.3f, planes %.3f, lines %.3f) | "
          "spherical %.3f (image %.3f, depth %.3f, intensity %.3f, points %.3f)\n",
          t.total_s, t.depth_continuous_s, t.voxelize_s, t.planes_s, t.lines_s, t.spherical_s,
          t.image_s, t.depth_discontinuous_s, t.intensity_s, t.points_s);
      for (const auto& w : res.warnings) std::printf("warning: %s\n", w.c_str());
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
