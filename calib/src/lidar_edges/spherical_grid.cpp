// The grid of the spherical image and the pixel of every point (spherical_grid.hpp).
#include "lidar_edges/spherical_grid.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/huge_pages.hpp"
#include "lidar_edges/ring_estimate.hpp"

namespace mfcalib::calib {

namespace {

const PointField* findField(const PointCloud& cloud, const std::string& name) {
  for (const auto& f : cloud.fields)
    if (f.name == name) return &f;
  return nullptr;
}

// The ring field the options ask for, or nullptr (spherical grid, or none in the cloud).
const PointField* ringField(const PointCloud& cloud, const SphericalImageOptions& opt) {
  if (opt.grid == ImageGrid::kSpherical) return nullptr;
  const PointField* ring = findField(cloud, opt.ring_field);
  if (!ring && opt.grid == ImageGrid::kRing && !opt.estimate_rings)
    throw Error("point cloud", "ring image requested but the cloud has no '" + opt.ring_field + "' field");
  if (ring && ring->values.size() != cloud.size())
    throw Error("point cloud", "field '" + opt.ring_field + "' has a wrong number of values");
  return ring;
}

struct Bearings {
  UninitVector<float> az, el;  // per point: azimuth, elevation (rad); el NaN: not mapped (az then unset)
};

// Step 1. Bearing of every valid point (NaN elevation: not mapped). The range is not kept: the
// grouping by pixel (spherical_image.cpp) takes it from the point again, which is the same value
// for 29 MB less of fresh memory on a 30 s capture.
Bearings bearingsOf(const PointCloud& cloud, double min_range, double max_range) {
  const std::size_t n = cloud.size();
  const float rmin = static_cast<float>(min_range);
  const float rmax = max_range > 0.0 ? static_cast<float>(max_range) : INFINITY;
  Bearings b;
  for (auto* v : {&b.az, &b.el}) reserveHugePages(*v, n);
  // Unwritten until the loop below: its threads touch the pages first, not a serial fill.
  b.az.resize(n);
  b.el.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Eigen::Vector3f& p = cloud.points[i];
      b.az[i] = 0.0f;
      b.el[i] = NAN;
      if (!p.allFinite()) continue;
      const float d = p.norm();
      if (!(d >= rmin && d <= rmax)) continue;
      b.az[i] = std::atan2(p.y(), p.x());
      b.el[i] = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    }
  });
  return b;
}

struct Rings {
  std::vector<std::int32_t> id;  // per point, -1: none; empty: the spherical grid
  bool estimated = false;
};

// The ring of every point: the ring field, else (spinning sensors written without one) the
// elevation bands of ring_estimate.hpp; neither: the spherical grid.
Rings ringsOf(const PointField* ring, const SphericalImageOptions& opt, const UninitVector<float>& el) {
  const std::size_t n = el.size();
  Rings rings;
  if (ring) {
    reserveHugePages(rings.id, n);
    rings.id.resize(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 16), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const double v = ring->values[i];
        rings.id[i] = std::isfinite(v) && v >= 0 && v < 65536 ? static_cast<std::int32_t>(v) : -1;
      }
    });
  } else if (opt.grid != ImageGrid::kSpherical && opt.estimate_rings) {
    if (auto est = estimateRings(el)) {
      rings.id = std::move(*est);
      rings.estimated = true;
    } else if (opt.grid == ImageGrid::kRing) {
      throw Error("point cloud", "ring image requested, the cloud has no '" + opt.ring_field +
                                     "' field and its elevations do not form the bands of a spinning LiDAR's rings");
    }
  }
  return rings;
}

struct Extent {
  float az_min = INFINITY, az_max = -INFINITY, el_min = INFINITY, el_max = -INFINITY;
  std::size_t mapped = 0;  // points with a range
};

// Minima, maxima and a count: exact in any order, so the parallel reduction is deterministic.
Extent extentOf(const Bearings& b) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, b.el.size(), 1 << 16), Extent{},
      [&](const tbb::blocked_range<std::size_t>& r, Extent x) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          if (std::isnan(b.el[i])) continue;
          ++x.mapped;
          x.az_min = std::min(x.az_min, b.az[i]);
          x.az_max = std::max(x.az_max, b.az[i]);
          x.el_min = std::min(x.el_min, b.el[i]);
          x.el_max = std::max(x.el_max, b.el[i]);
        }
        return x;
      },
      [](Extent a, const Extent& c) {
        a.mapped += c.mapped;
        a.az_min = std::min(a.az_min, c.az_min);
        a.az_max = std::max(a.az_max, c.az_max);
        a.el_min = std::min(a.el_min, c.el_min);
        a.el_max = std::max(a.el_max, c.el_max);
        return a;
      });
}

// Step 2. The grid: an image without pixels yet (grid, size, angles, ring rows).
SphericalImage layOutGrid(const SphericalImageOptions& opt, const Bearings& b, const Rings& rings, const Extent& x) {
  const double d2r = M_PI / 180.0;
  SphericalImage img;
  img.grid = rings.id.empty() ? ImageGrid::kSpherical : ImageGrid::kRing;
  img.rings_estimated = rings.estimated;
  img.points_mapped = x.mapped;
  img.az0 = x.az_min;
  if (img.grid == ImageGrid::kSpherical) {
    img.res_az = img.res_el = opt.resolution_deg * d2r;
    img.el_top = x.el_max;
    img.width = static_cast<int>(std::floor((x.az_max - x.az_min) / img.res_az)) + 1;
    img.height = static_cast<int>(std::floor((x.el_max - x.el_min) / img.res_el)) + 1;
  } else {
    // Rows: the rings sorted by their mean elevation, highest first. Summed in point order (one
    // pass, a table indexed by ring: ids are below 65536).
    std::vector<std::pair<double, std::size_t>> ring_el;  // ring -> (sum el, count)
    for (std::size_t i = 0; i < b.el.size(); ++i) {
      if (std::isnan(b.el[i])) continue;
      const auto r = static_cast<std::size_t>(rings.id[i]);
      if (r >= ring_el.size()) ring_el.resize(r + 1, {0.0, 0});
      auto& e = ring_el[r];
      e.first += b.el[i];
      ++e.second;
    }
    std::vector<std::pair<double, int>> order;
    for (std::size_t r = 0; r < ring_el.size(); ++r)
      if (ring_el[r].second > 0) order.push_back({-ring_el[r].first / double(ring_el[r].second), static_cast<int>(r)});
    std::sort(order.begin(), order.end());
    img.ring_row.assign(ring_el.size(), -1);
    for (std::size_t k = 0; k < order.size(); ++k) img.ring_row[order[k].second] = static_cast<int>(k);
    img.res_az = opt.ring_azimuth_resolution_deg * d2r;
    img.res_el = 0.0;
    img.width = static_cast<int>(std::floor((x.az_max - x.az_min) / img.res_az)) + 1;
    img.height = static_cast<int>(order.size());
  }
  if (static_cast<double>(img.width) * img.height > opt.max_pixels)
    throw Error("SphericalImageOptions", "the spherical image would have " +
                                             std::to_string(double(img.width) * img.height) +
                                             " pixels (> max_pixels): coarser resolution needed");
  return img;
}

// Step 3a. The pixel of every mapped point (-1: none).
UninitVector<std::int32_t> pixelOfPoints(const SphericalImage& img, const Bearings& b, const Rings& rings) {
  const std::size_t n = b.el.size();
  UninitVector<std::int32_t> pix;
  reserveHugePages(pix, n);
  pix.resize(n);  // every element written below
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      pix[i] = -1;
      if (std::isnan(b.el[i])) continue;
      const int col = std::min(img.width - 1, static_cast<int>((b.az[i] - img.az0) / img.res_az));
      const int row = img.grid == ImageGrid::kSpherical
                          ? std::min(img.height - 1, static_cast<int>((img.el_top - b.el[i]) / img.res_el))
                          : img.ring_row[static_cast<std::size_t>(rings.id[i])];
      pix[i] = row * img.width + col;
    }
  });
  return pix;
}

}  // namespace

PointPixels mapPointsToGrid(const PointCloud& cloud, const SphericalImageOptions& opt, double min_range,
                            double max_range) {
  const PointField* ring = ringField(cloud, opt);
  Bearings bearings = bearingsOf(cloud, min_range, max_range);
  const Rings rings = ringsOf(ring, opt, bearings.el);
  if (!rings.id.empty())
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rings.id.size(), 1 << 16), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        if (rings.id[i] < 0) bearings.el[i] = NAN;
    });
  const Extent extent = extentOf(bearings);
  if (extent.mapped == 0) throw Error("point cloud", "no point within the range limits for the spherical image");
  PointPixels out;
  out.grid = layOutGrid(opt, bearings, rings, extent);
  out.pixel = pixelOfPoints(out.grid, bearings, rings);
  return out;
}

}  // namespace mfcalib::calib
