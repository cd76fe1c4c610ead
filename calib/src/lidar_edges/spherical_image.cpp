// The LiDAR's spherical (or ring x azimuth) image of the cloud (spherical_image.hpp).
#include "mfcalib/calib/lidar_edges/spherical_image.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/huge_pages.hpp"
#include "lidar_edges/spherical_grid.hpp"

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

struct Slots {
  std::vector<std::uint32_t> offsets, indices;
  std::vector<float> range;
};

// Step 3b. The points grouped by pixel, with their ranges (|point|, as spherical_grid.cpp measured
// them): a counting sort in a fixed number of chunks (parallel, yet stable: indices ascend within
// a pixel whatever the thread count).
Slots groupByPixel(const UninitVector<std::int32_t>& pix, const PointCloud& cloud, int npix, std::size_t mapped) {
  const std::size_t n = pix.size();
  constexpr std::size_t kChunks = 8;
  const std::size_t chunk = (n + kChunks - 1) / kChunks;
  std::vector<std::vector<std::uint32_t>> hist(kChunks);
  tbb::parallel_for(std::size_t{0}, kChunks, [&](std::size_t c) {
    hist[c].assign(static_cast<std::size_t>(npix), 0);
    for (std::size_t i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i)
      if (pix[i] >= 0) ++hist[c][static_cast<std::size_t>(pix[i])];
  });
  Slots s;
  s.offsets.assign(static_cast<std::size_t>(npix) + 1, 0);
  std::uint32_t run = 0;
  for (int p = 0; p < npix; ++p) {
    s.offsets[p] = run;
    for (std::size_t c = 0; c < kChunks; ++c) {  // hist becomes each chunk's start cursor
      const std::uint32_t h = hist[c][p];
      hist[c][p] = run;
      run += h;
    }
  }
  s.offsets[npix] = run;
  reserveHugePages(s.indices, mapped);
  reserveHugePages(s.range, mapped);
  s.indices.resize(mapped);
  s.range.resize(mapped);
  tbb::parallel_for(std::size_t{0}, kChunks, [&](std::size_t c) {
    auto& cur = hist[c];
    for (std::size_t i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i) {
      if (pix[i] < 0) continue;
      const std::uint32_t k = cur[static_cast<std::size_t>(pix[i])]++;
      s.indices[k] = static_cast<std::uint32_t>(i);
      s.range[k] = cloud.points[i].norm();
    }
  });
  return s;
}

struct PixelStats {
  std::vector<float> intensity, min_range, median_range;
  std::vector<Eigen::Vector3f> fg_centroid;
  std::vector<std::uint32_t> fg_count;
};

// Step 4. Per-pixel statistics (memory read in slot order); foreground: range within
// max(fg_abs, fg_rel * min_range) of the pixel's minimum.
PixelStats pixelStatistics(const SphericalImage& img, double fg_abs, double fg_rel) {
  const int npix = img.width * img.height;
  PixelStats st;
  st.intensity.assign(npix, 0.f);
  st.min_range.assign(npix, 0.f);
  st.median_range.assign(npix, 0.f);
  st.fg_centroid.assign(npix, Eigen::Vector3f::Zero());
  st.fg_count.assign(npix, 0);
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
          isum += img.slotIntensity(k);
        }
        buf.assign(img.slot_range.begin() + b, img.slot_range.begin() + e);
        st.intensity[p] = static_cast<float>(isum / double(e - b));
        st.min_range[p] = mn;
        const auto mid = buf.begin() + static_cast<std::ptrdiff_t>(buf.size() / 2);
        std::nth_element(buf.begin(), mid, buf.end());
        st.median_range[p] = *mid;
        const float lim = mn + static_cast<float>(std::max(fg_abs, fg_rel * mn));
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        std::uint32_t fc = 0;
        for (std::uint32_t k = b; k < e; ++k) {
          if (img.slot_range[k] <= lim) {
            c += img.slotPoint(k).cast<double>();
            ++fc;
          }
        }
        st.fg_centroid[p] = (c / double(fc)).cast<float>();
        st.fg_count[p] = fc;
      }
  });
  return st;
}

}  // namespace

SphericalImage buildSphericalImage(const PointCloud& cloud, const SphericalImageOptions& opt,
                                   double min_range, double max_range, double fg_abs,
                                   double fg_rel) {
  opt.check();
  if (cloud.size() >= std::numeric_limits<std::uint32_t>::max())
    throw Error("point cloud", "more than 4e9 points are not supported");
  // Steps 1-3a (spherical_grid.hpp): bearings, rings, the grid, the pixel of every point.
  PointPixels mapped = mapPointsToGrid(cloud, opt, min_range, max_range);
  SphericalImage img = std::move(mapped.grid);
  const int npix = img.width * img.height;

  Slots slots = groupByPixel(mapped.pixel, cloud, npix, img.points_mapped);
  mapped = {};  // released before the per-pixel work: a 30 s cloud has millions of points
  img.offsets = std::move(slots.offsets);
  img.indices = std::move(slots.indices);
  img.slot_range = std::move(slots.range);
  img.cloud = &cloud;

  PixelStats stats = pixelStatistics(img, fg_abs, fg_rel);
  img.intensity = std::move(stats.intensity);
  img.min_range = std::move(stats.min_range);
  img.median_range = std::move(stats.median_range);
  img.fg_centroid = std::move(stats.fg_centroid);
  img.fg_count = std::move(stats.fg_count);
  for (int p = 0; p < npix; ++p) img.filled_pixels += img.filled(p) ? 1 : 0;
  return img;
}

}  // namespace mfcalib::calib
