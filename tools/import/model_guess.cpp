#include "import/model_guess.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::bag {

namespace {

// Full angles (deg) spanned by 98% of the points in azimuth and elevation (1st to 99th percentile),
// so that a few stray returns do not widen the field.
void fieldOfView(const PointCloud& cloud, double* h_deg, double* v_deg) {
  std::vector<double> az, el;
  const std::size_t step = std::max<std::size_t>(1, cloud.size() / 200000);
  for (std::size_t i = 0; i < cloud.size(); i += step) {
    const Eigen::Vector3f& p = cloud.points[i];
    az.push_back(std::atan2(p.y(), p.x()) * 180.0 / M_PI);
    el.push_back(std::atan2(p.z(), std::hypot(p.x(), p.y())) * 180.0 / M_PI);
  }
  const auto span = [](std::vector<double>& v) {
    if (v.size() < 2) return 0.0;
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) { return v[static_cast<std::size_t>(q * (v.size() - 1))]; };
    return at(0.99) - at(0.01);
  };
  *h_deg = span(az);
  *v_deg = span(el);
}

}  // namespace

ModelGuess guessLidarModel(const PointCloud& cloud, double seconds) {
  ModelGuess g;
  const PointField* channel = cloud.field("channel");
  const PointField* ring = cloud.field("ring");
  if (cloud.empty()) {
    g.reason = "no points";
    return g;
  }
  if (!channel && !ring) {
    g.reason = "the cloud has neither a Livox line nor a ring field";
    return g;
  }
  const PointField* f = channel ? channel : ring;
  const std::set<double> ids(f->values.begin(), f->values.end());
  const int channels = static_cast<int>(ids.size());
  const LidarModel::Kind kind = channel ? LidarModel::Kind::kRisley : LidarModel::Kind::kSpinning;
  double h = 0, v = 0;
  fieldOfView(cloud, &h, &v);
  const double rate = seconds > 0 ? static_cast<double>(cloud.size()) / seconds : 0.0;
  char measured[160];
  std::snprintf(measured, sizeof(measured), "%d %s, %.0fk points/s, %.0f x %.0f deg", channels, channel ? "lines" : "rings",
                rate / 1000.0, h, v);
  // Among the models of this kind and channel count, the one whose field of view fits best. A
  // spinning LiDAR's azimuth is its whole turn, so only its vertical field counts.
  double best = INFINITY;
  for (const auto& name : lidarModelNames()) {
    const LidarModel& m = lidarModel(name);
    if (m.kind != kind || m.channels() != channels) continue;
    double cost = std::abs(std::log(std::max(v, 1e-3) / m.fov_vertical_deg));
    if (kind == LidarModel::Kind::kRisley) cost += std::abs(std::log(std::max(h, 1e-3) / m.fov_horizontal_deg));
    if (cost < best) {
      best = cost;
      g.model = name;
    }
  }
  if (g.model.empty()) {
    g.reason = std::string(measured) + ": no " + (channel ? "Livox" : "spinning") + " model of the table has " +
               std::to_string(channels) + (channel ? " lines" : " rings");
    return g;
  }
  const LidarModel& m = lidarModel(g.model);
  char fits[200];
  std::snprintf(fits, sizeof(fits), " (%s: %d channels, %.0fk points/s, %.0f x %.0f deg)", g.model.c_str(), m.channels(),
                m.points_per_second / 1000.0, m.fov_horizontal_deg, m.fov_vertical_deg);
  g.reason = std::string(measured) + fits;
  return g;
}

}  // namespace mfcalib::bag
