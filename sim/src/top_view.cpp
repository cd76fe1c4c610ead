#include "mfcalib/sim/top_view.hpp"

#include <algorithm>
#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::sim {

void TopViewOptions::check() const {
  if (size_px < 64 || size_px > 8192) throw Error("top view: size_px must be in [64, 8192]");
  if (!(extent_m >= 0)) throw Error("top view: extent_m must be >= 0");
  if (max_points < 1) throw Error("top view: max_points must be positive");
}

namespace {

/// The picture of `points`; label(i) is point i's label (0 without labels), `labelled` whether
/// there are labels at all.
template <class Label>
Image8 render(const std::vector<Eigen::Vector3f>& points, bool labelled, Label label_of, const TopViewOptions& o) {
  o.check();
  if (points.empty()) throw Error("top view: the cloud is empty");
  // Shown: x in [0, 2 extent] (forward, up the picture), y in [-extent, extent].
  double extent = o.extent_m;
  if (extent <= 0) {
    std::vector<float> r;
    const size_t step = std::max<size_t>(1, points.size() / 100000);
    for (size_t i = 0; i < points.size(); i += step)
      r.push_back(std::max(0.5f * std::abs(points[i].x()), std::abs(points[i].y())));
    std::nth_element(r.begin(), r.begin() + static_cast<long>(0.98 * (r.size() - 1)), r.end());
    extent = std::max(1.0, 1.05 * r[static_cast<size_t>(0.98 * (r.size() - 1))]);
  }
  double zmin = 1e30, zmax = -1e30;
  for (const auto& p : points) {
    zmin = std::min<double>(zmin, p.z());
    zmax = std::max<double>(zmax, p.z());
  }
  const double zspan = std::max(1e-6, zmax - zmin);
  Image8 img;
  img.width = img.height = o.size_px;
  img.channels = 3;
  img.data.assign(static_cast<size_t>(o.size_px) * o.size_px * 3, 255);
  const double scale = o.size_px / (2.0 * extent);
  // The LiDAR sits at the bottom centre; x forward points up.
  auto plot = [&](const Eigen::Vector3f& p, const std::uint8_t* c) {
    const int u = static_cast<int>(std::lround(o.size_px / 2.0 - p.y() * scale));
    const int v = static_cast<int>(std::lround(o.size_px - 1 - p.x() * scale));
    if (u < 0 || v < 0 || u >= o.size_px || v >= o.size_px) return;
    std::uint8_t* d = &img.data[(static_cast<size_t>(v) * o.size_px + u) * 3];
    d[0] = c[0];
    d[1] = c[1];
    d[2] = c[2];
  };
  const size_t step = std::max<size_t>(1, points.size() / o.max_points);
  // True-surface points first, artefacts on top so they stay visible.
  for (size_t i = 0; i < points.size(); i += step) {
    if (labelled && label_of(i) != 0) continue;
    const auto g = static_cast<std::uint8_t>(40 + 150 * (1.0 - (points[i].z() - zmin) / zspan));
    const std::uint8_t c[3] = {g, g, g};
    plot(points[i], c);
  }
  if (labelled) {
    static const std::uint8_t colours[4][3] = {{0, 0, 0}, {220, 30, 30}, {230, 190, 0}, {30, 90, 220}};
    for (size_t i = 0; i < points.size(); ++i) {
      const int l = static_cast<int>(label_of(i));
      if (l >= 1 && l <= 3) plot(points[i], colours[l]);
    }
  }
  return img;
}

}  // namespace

Image8 renderTopView(const PointCloud& cloud, const TopViewOptions& o) {
  const PointField* label = cloud.field("label");
  return render(cloud.points, label != nullptr, [&](std::size_t i) { return label->values[i]; }, o);
}

Image8 renderTopView(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint8_t>& labels,
                     const TopViewOptions& o) {
  if (!labels.empty() && labels.size() != points.size())
    throw Error("top view: " + std::to_string(labels.size()) + " labels for " + std::to_string(points.size()) +
                " points");
  return render(points, !labels.empty(), [&](std::size_t i) { return labels[i]; }, o);
}

}  // namespace mfcalib::sim
