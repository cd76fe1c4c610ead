#pragma once
// Tiny ray-cast scenes for the LiDAR edge tests: rectangles seen from the origin, one point per
// ray, rays uniform in (azimuth, elevation) with a random jitter as a non-repetitive scanner
// gives them, so that the spherical image fills like it does on real data.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::test {

struct Rect {
  Eigen::Vector3d center;
  Eigen::Vector3d u, v;     ///< orthonormal in-plane axes
  double hu = 1.0, hv = 1.0;  ///< half sizes (m)
  float intensity = 60.f;
  // Optional stripe: points with (p - center) . u in [stripe_lo, stripe_hi] get stripe_intensity.
  double stripe_lo = 1.0, stripe_hi = -1.0;
  float stripe_intensity = 0.f;
};

struct ScanSpec {
  double az_min_deg = -30, az_max_deg = 30, el_min_deg = -20, el_max_deg = 20;
  double step_deg = 0.05;   ///< ray spacing (before jitter)
  double range_sigma = 0.003;  ///< m
  double intensity_sigma = 2.0;
  std::uint32_t seed = 7;
  bool with_intensity = true;
  int rings = 0;            ///< > 0: a spinning LiDAR: that many rings between el_min and el_max
  bool lambertian = false;  ///< intensity times cos(incidence), as a real echo (and the simulator's)
  double edge_fuzz = 0.0;   ///< m: each ray sees every rectangle grown by U(-fuzz, fuzz) on all sides,
                            ///< as a detection near its threshold wins on one pulse and loses on the next
};

/// Hit of the ray `dir` (unit) with the nearest rectangle; false if none.
inline bool castRay(const std::vector<Rect>& scene, const Eigen::Vector3d& dir, double& t_hit,
                    float& intensity, double grow = 0.0, double* cos_incidence = nullptr) {
  t_hit = std::numeric_limits<double>::infinity();
  for (const Rect& r : scene) {
    const Eigen::Vector3d n = r.u.cross(r.v);
    const double den = n.dot(dir);
    if (std::abs(den) < 1e-9) continue;
    const double t = n.dot(r.center) / den;
    if (!(t > 0.0) || t >= t_hit) continue;
    const Eigen::Vector3d d = t * dir - r.center;
    const double a = d.dot(r.u), b = d.dot(r.v);
    if (std::abs(a) > r.hu + grow || std::abs(b) > r.hv + grow) continue;
    t_hit = t;
    intensity = (a >= r.stripe_lo && a <= r.stripe_hi) ? r.stripe_intensity : r.intensity;
    if (cos_incidence) *cos_incidence = std::abs(den);
  }
  return std::isfinite(t_hit);
}

/// A spinning LiDAR over +-40 deg of azimuth at 0.2 deg steps, `rings` rings between el_min_deg
/// and el_max_deg, 1 cm range noise.
inline ScanSpec spinningScan(int rings, double el_min_deg, double el_max_deg) {
  ScanSpec s;
  s.rings = rings;
  s.el_min_deg = el_min_deg;
  s.el_max_deg = el_max_deg;
  s.az_min_deg = -40;
  s.az_max_deg = 40;
  s.step_deg = 0.2;
  s.range_sigma = 0.01;
  s.intensity_sigma = 1.0;
  return s;
}

inline PointCloud scan(const std::vector<Rect>& scene, const ScanSpec& s) {
  PointCloud cloud;
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double d2r = M_PI / 180.0;
  std::vector<double> ring_values;
  auto shoot = [&](double az, double el, int ring) {
    const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    double t = 0.0;
    float inten = 0.f;
    const double grow = s.edge_fuzz > 0.0 ? s.edge_fuzz * 2.0 * jitter(rng) : 0.0;  // no draw when off
    double cos_i = 1.0;
    if (!castRay(scene, dir, t, inten, grow, &cos_i)) return;
    if (s.lambertian) inten *= static_cast<float>(cos_i);
    t += s.range_sigma * noise(rng);
    cloud.points.push_back((t * dir).cast<float>());
    if (s.with_intensity)
      cloud.intensity.push_back(static_cast<float>(inten + s.intensity_sigma * noise(rng)));
    if (ring >= 0) ring_values.push_back(ring);
  };
  if (s.rings > 0) {
    for (int r = 0; r < s.rings; ++r) {
      const double el = (s.el_min_deg + (s.el_max_deg - s.el_min_deg) * r / (s.rings - 1)) * d2r;
      for (double az = s.az_min_deg; az <= s.az_max_deg; az += s.step_deg)
        shoot(az * d2r, el, r);
    }
    PointField f;
    f.name = "ring";
    f.type = FieldType::kU16;
    f.values = ring_values;
    cloud.fields.push_back(std::move(f));
  } else {
    for (double el = s.el_min_deg; el <= s.el_max_deg; el += s.step_deg)
      for (double az = s.az_min_deg; az <= s.az_max_deg; az += s.step_deg)
        shoot((az + s.step_deg * jitter(rng)) * d2r, (el + s.step_deg * jitter(rng)) * d2r, -1);
  }
  return cloud;
}

/// Distance from p to the infinite line (a, unit d).
inline double lineDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& d) {
  const Eigen::Vector3d w = p - a;
  return (w - w.dot(d) * d).norm();
}

}  // namespace mfcalib::test
