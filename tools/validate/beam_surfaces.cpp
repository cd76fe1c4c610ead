// Footprint-averaged foreground and background at an edge (beam_surfaces.hpp).
#include "validate/beam_surfaces.hpp"

#include <cmath>
#include <vector>

#include "mfcalib/core/error.hpp"

namespace mfcalib::validate {

void FootprintSamplingOptions::check() const {
  if (half_steps < 1 || half_steps > 50) throw Error("beam study: footprint half_steps must be in [1, 50]");
  if (!(extent_sigmas > 0.0 && extent_sigmas <= 6.0)) throw Error("beam study: footprint extent_sigmas must be in (0, 6]");
  if (!(retro_gain >= 1.0)) throw Error("beam study: retro_gain must be >= 1");
  if (!(fg_tolerance_m >= 0.0)) throw Error("beam study: fg_tolerance_m must be >= 0");
}

bool footprintSurfaces(const sim::RayCaster& caster, const Isometry3d& T_world_lidar, const Eigen::Vector3d& edge_dir,
                       std::uint32_t fg_object, const BeamModel& beam, const FootprintSamplingOptions& options,
                       calib::EdgeSurfaces* surfaces, double* fg_range_m) {
  // Footprint axes as the simulator builds them (sim/src/beam.cpp): vertical in the plane of the
  // ray and z, turned by the beam's orientation about the ray.
  const Eigen::Vector3d d = edge_dir.normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - d.z() * d;
  if (up.squaredNorm() < 1e-12) up = Eigen::Vector3d::UnitX() - d.x() * d;
  up.normalize();
  const Eigen::Vector3d side = up.cross(d);
  const double o = beam.orientation_deg * M_PI / 180.0;
  const Eigen::Vector3d v = std::cos(o) * up + std::sin(o) * side, h = -std::sin(o) * up + std::cos(o) * side;
  const double sv = beam.sigmaVerticalRad(), sh = beam.sigmaHorizontalRad();

  const int n = options.half_steps;
  const double step = options.extent_sigmas / n;  // in sigmas
  std::vector<sim::Ray> rays;
  std::vector<double> weights;
  const Eigen::Matrix3d R = T_world_lidar.linear();
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const double a = i * step, b = j * step;
      if (a * a + b * b > options.extent_sigmas * options.extent_sigmas) continue;  // an elliptical footprint
      sim::Ray ray;
      ray.origin = T_world_lidar.translation().cast<float>();
      ray.direction = (R * (d + std::tan(a * sv) * v + std::tan(b * sh) * h)).normalized().cast<float>();
      rays.push_back(ray);
      weights.push_back(std::exp(-0.5 * (a * a + b * b)));
    }
  std::vector<sim::Hit> hits(rays.size());
  caster.intersect(rays.data(), hits.data(), rays.size());
  // The foreground's range at the edge: the central sub-ray's hit on it, else the nearest fg hit.
  double r_edge = 0.0;
  for (const sim::Hit& hit : hits)
    if (hit.hit && hit.object_id == fg_object && (r_edge == 0.0 || hit.distance < r_edge)) r_edge = hit.distance;
  if (!(r_edge > 0.0)) return false;

  double wf = 0, af = 0, rf = 0, wb = 0, ab = 0, rb = 0;
  for (std::size_t k = 0; k < hits.size(); ++k) {
    const sim::Hit& hit = hits[k];
    if (!hit.hit) continue;
    bool retro = false;
    const double rho = caster.reflectivity(hit, &retro);
    const double cos_i = std::abs(static_cast<double>(hit.normal.dot(rays[k].direction)));
    const double r = hit.distance;
    const double amp = (retro ? rho * options.retro_gain : rho * cos_i) / (r * r);
    const double w = weights[k];
    if (hit.object_id == fg_object || r < r_edge + options.fg_tolerance_m) {
      wf += w, af += w * amp, rf += w * r;
    } else {
      wb += w, ab += w * amp, rb += w * r;
    }
  }
  if (!(wf > 0)) return false;
  *surfaces = {};
  *fg_range_m = rf / wf;
  surfaces->fg_reflectivity = af / wf * (*fg_range_m) * (*fg_range_m);
  if (!(wb > 0)) {
    surfaces->bg_absent = true;
  } else {
    surfaces->bg_range = rb / wb;
    surfaces->bg_reflectivity = ab / wb * surfaces->bg_range * surfaces->bg_range;
  }
  return true;
}

}  // namespace mfcalib::validate
