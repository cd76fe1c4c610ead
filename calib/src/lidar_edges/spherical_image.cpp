// The LiDAR's spherical (or ring x azimuth) image of the cloud (spherical_image.hpp).
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "mfcalib/core/error.hpp"
#include "lidar_edges/ring_estimate.hpp"

namespace mfcalib::calib {

std::string imageGridName(ImageGrid g) {
  switch (g) {
    case ImageGrid::kAuto: return "auto";
    case ImageGrid::kSpherical: return "spherical";
    case ImageGrid::kRing: return "ring";
  }
  return "unknown";
}

void SphericalImageOptions::check() const {
  const char* who = "SphericalImageOptions";
  if (!(resolution_deg > 0.0 && resolution_deg <= 10.0))
    throw Error(who, "resolution_deg must be in (0, 10] degrees");
  if (!(ring_azimuth_resolution_deg > 0.0 && ring_azimuth_resolution_deg <= 10.0))
    throw Error(who, "ring_azimuth_resolution_deg must be in (0, 10] degrees");
  if (grid != ImageGrid::kSpherical && ring_field.empty())
    throw Error(who, "ring_field must not be empty");
  if (max_pixels < 1) throw Error(who, "max_pixels must be >= 1");
}

bool hasField(const PointCloud& cloud, const std::string& name) {
  for (const auto& f : cloud.fields)
    if (f.name == name) return true;
  return false;
}

namespace {
const PointField* findField(const PointCloud& cloud, const std::string& name) {
  for (const auto& f : cloud.fields)
    if (f.name == name) return &f;
  return nullptr;
}
}  // namespace

SphericalImage buildSphericalImage(const PointCloud& cloud, const SphericalImageOptions& opt,
                                   double min_range, double max_range, double fg_abs,
                                   double fg_rel) {
  opt.check();
  const std::size_t n = cloud.size();
  if (n >= std::numeric_limits<std::uint32_t>::max())
    throw Error("point cloud", "more than 4e9 points are not supported");
  SphericalImage img;
  const PointField* ring = nullptr;
  if (opt.grid != ImageGrid::kSpherical) {
    ring = findField(cloud, opt.ring_field);
    if (!ring && opt.grid == ImageGrid::kRing && !opt.estimate_rings)
      throw Error("point cloud", "ring image requested but the cloud has no '" + opt.ring_field + "' field");
  }
  if (ring && ring->values.size() != n)
    throw Error("point cloud", "field '" + opt.ring_field + "' has a wrong number of values");

  // 1. Bearing and range of every valid point (NaN range: not mapped).
  const float rmin = static_cast<float>(min_range);
  const float rmax = max_range > 0.0 ? static_cast<float>(max_range) : INFINITY;
  std::vector<float> rho(n, NAN), az(n), el(n, NAN);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Eigen::Vector3f& p = cloud.points[i];
      if (!p.allFinite()) continue;
      const float d = p.norm();
      if (!(d >= rmin && d <= rmax)) continue;
      rho[i] = d;
      az[i] = std::atan2(p.y(), p.x());
      el[i] = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    }
  });

  // The ring of every point: the ring field, else (spinning sensors written without one) the
  // elevation bands of ring_estimate.hpp; neither: the spherical grid.
  std::vector<std::int32_t> ring_id;
  if (ring) {
    ring_id.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = ring->values[i];
      if (std::isfinite(v) && v >= 0 && v < 65536) ring_id[i] = static_cast<std::int32_t>(v);
    }
  } else if (opt.grid != ImageGrid::kSpherical && opt.estimate_rings) {
    if (auto est = estimateRings(el)) {
      ring_id = std::move(*est);
      img.rings_estimated = true;
    } else if (opt.grid == ImageGrid::kRing) {
      throw Error("point cloud", "ring image requested, the cloud has no '" + opt.ring_field +
                                     "' field and its elevations do not form the bands of a spinning LiDAR's rings");
    }
  }
  img.grid = ring_id.empty() ? ImageGrid::kSpherical : ImageGrid::kRing;
  if (!ring_id.empty())
    for (std::size_t i = 0; i < n; ++i)
      if (ring_id[i] < 0) rho[i] = NAN;
  float az_min = INFINITY, az_max = -INFINITY, el_min = INFINITY, el_max = -INFINITY;
  std::size_t mapped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(rho[i])) continue;
    ++mapped;
    az_min = std::min(az_min, az[i]);
    az_max = std::max(az_max, az[i]);
    el_min = std::min(el_min, el[i]);
    el_max = std::max(el_max, el[i]);
  }
  img.points_mapped = mapped;
  if (mapped == 0) throw Error("point cloud", "no point within the range limits for the spherical image");

  // 2. The grid.
  const double d2r = M_PI / 180.0;
  img.az0 = az_min;
  if (img.grid == ImageGrid::kSpherical) {
    img.res_az = img.res_el = opt.resolution_deg * d2r;
    img.el_top = el_max;
    img.width = static_cast<int>(std::floor((az_max - az_min) / img.res_az)) + 1;
    img.height = static_cast<int>(std::floor((el_max - el_min) / img.res_el)) + 1;
  } else {
    // Rows: the rings sorted by their mean elevation, highest first.
    std::map<int, std::pair<double, std::size_t>> ring_el;  // ring -> (sum el, count)
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isnan(rho[i])) continue;
      auto& e = ring_el[ring_id[i]];
      e.first += el[i];
      ++e.second;
    }
    std::vector<std::pair<double, int>> order;
    for (const auto& [r, e] : ring_el) order.push_back({-e.first / double(e.second), r});
    std::sort(order.begin(), order.end());
    img.ring_row.assign(static_cast<std::size_t>(ring_el.rbegin()->first) + 1, -1);
    for (std::size_t k = 0; k < order.size(); ++k) img.ring_row[order[k].second] = static_cast<int>(k);
    img.res_az = opt.ring_azimuth_resolution_deg * d2r;
    img.res_el = 0.0;
    img.width = static_cast<int>(std::floor((az_max - az_min) / img.res_az)) + 1;
    img.height = static_cast<int>(order.size());
  }
  if (static_cast<double>(img.width) * img.height > opt.max_pixels)
    throw Error("SphericalImageOptions", "the spherical image would have " +
                                             std::to_string(double(img.width) * img.height) +
                                             " pixels (> max_pixels): coarser resolution needed");
  const int npix = img.width * img.height;

  // 3. Pixel of every point, then a counting sort in a fixed number of chunks (parallel, yet
  //    stable: indices ascend within a pixel whatever the thread count).
  std::vector<std::int32_t> pix(n, -1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (std::isnan(rho[i])) continue;
      const int col = std::min(img.width - 1, static_cast<int>((az[i] - img.az0) / img.res_az));
      const int row = img.grid == ImageGrid::kSpherical
                          ? std::min(img.height - 1, static_cast<int>((img.el_top - el[i]) / img.res_el))
                          : img.ring_row[static_cast<std::size_t>(ring_id[i])];
      pix[i] = row * img.width + col;
    }
  });
  az = {};
  el = {};
  ring_id = {};
  constexpr std::size_t kChunks = 8;
  const std::size_t chunk = (n + kChunks - 1) / kChunks;
  std::vector<std::vector<std::uint32_t>> hist(kChunks);
  tbb::parallel_for(std::size_t{0}, kChunks, [&](std::size_t c) {
    hist[c].assign(static_cast<std::size_t>(npix), 0);
    for (std::size_t i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i)
      if (pix[i] >= 0) ++hist[c][static_cast<std::size_t>(pix[i])];
  });
  img.offsets.assign(static_cast<std::size_t>(npix) + 1, 0);
  {
    std::uint32_t run = 0;
    for (int p = 0; p < npix; ++p) {
      img.offsets[p] = run;
      for (std::size_t c = 0; c < kChunks; ++c) {  // hist becomes each chunk's start cursor
        const std::uint32_t h = hist[c][p];
        hist[c][p] = run;
        run += h;
      }
    }
    img.offsets[npix] = run;
  }
  img.indices.resize(mapped);
  img.slot_point.resize(mapped);
  img.slot_range.resize(mapped);
  img.slot_intensity.assign(mapped, 0.f);
  const bool has_i = cloud.hasIntensity();
  tbb::parallel_for(std::size_t{0}, kChunks, [&](std::size_t c) {
    auto& cur = hist[c];
    for (std::size_t i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i) {
      if (pix[i] < 0) continue;
      const std::uint32_t s = cur[static_cast<std::size_t>(pix[i])]++;
      img.indices[s] = static_cast<std::uint32_t>(i);
      img.slot_point[s] = cloud.points[i];
      img.slot_range[s] = rho[i];
      if (has_i) img.slot_intensity[s] = cloud.intensity[i];
    }
  });
  hist = {};
  pix = {};
  rho = {};

  // 4. Per-pixel statistics (memory read in slot order).
  img.intensity.assign(npix, 0.f);
  img.min_range.assign(npix, 0.f);
  img.median_range.assign(npix, 0.f);
  img.fg_centroid.assign(npix, Eigen::Vector3f::Zero());
  img.fg_count.assign(npix, 0);
  tbb::enumerable_thread_specific<std::vector<float>> buffers;
  tbb::parallel_for(tbb::blocked_range<int>(0, img.height), [&](const auto& r) {
    auto& buf = buffers.local();
    for (int row = r.begin(); row != r.end(); ++row)
      for (int p = row * img.width; p < (row + 1) * img.width; ++p) {
        const std::uint32_t b = img.offsets[p], e = img.offsets[p + 1];
        if (b == e) continue;
        double isum = 0.0;
        float mn = INFINITY;
        for (std::uint32_t k = b; k < e; ++k) {
          mn = std::min(mn, img.slot_range[k]);
          isum += img.slot_intensity[k];
        }
        buf.assign(img.slot_range.begin() + b, img.slot_range.begin() + e);
        img.intensity[p] = static_cast<float>(isum / double(e - b));
        img.min_range[p] = mn;
        const auto mid = buf.begin() + static_cast<std::ptrdiff_t>(buf.size() / 2);
        std::nth_element(buf.begin(), mid, buf.end());
        img.median_range[p] = *mid;
        const float lim = mn + static_cast<float>(std::max(fg_abs, fg_rel * mn));
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        std::uint32_t fc = 0;
        for (std::uint32_t k = b; k < e; ++k) {
          if (img.slot_range[k] <= lim) {
            c += img.slot_point[k].cast<double>();
            ++fc;
          }
        }
        img.fg_centroid[p] = (c / double(fc)).cast<float>();
        img.fg_count[p] = fc;
      }
  });
  for (int p = 0; p < npix; ++p) img.filled_pixels += img.filled(p) ? 1 : 0;
  return img;
}

}  // namespace mfcalib::calib
