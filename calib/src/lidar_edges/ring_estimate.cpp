// Rings from elevation bands (ring_estimate.hpp).
#include "lidar_edges/ring_estimate.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

namespace mfcalib::calib {

namespace {

struct Span {
  float lo = INFINITY, hi = -INFINITY;
  std::size_t valid = 0;
};

}  // namespace

// The passes over the points are parallel; minima, maxima and counts are exact in any order, so
// the bands are the same whatever the thread count.
std::optional<std::vector<std::int32_t>> estimateRings(const UninitVector<float>& el, const RingEstimateOptions& o) {
  const double bin = o.bin_deg * M_PI / 180.0;
  const Span span = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, el.size(), 1 << 16), Span{},
      [&](const tbb::blocked_range<std::size_t>& r, Span x) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const float e = el[i];
          if (std::isnan(e)) continue;
          x.lo = std::min(x.lo, e);
          x.hi = std::max(x.hi, e);
          ++x.valid;
        }
        return x;
      },
      [](Span a, const Span& b) {
        return Span{std::min(a.lo, b.lo), std::max(a.hi, b.hi), a.valid + b.valid};
      });
  const float lo = span.lo, hi = span.hi;
  const std::size_t valid = span.valid;
  if (valid == 0) return std::nullopt;
  const std::size_t nbins = static_cast<std::size_t>(std::floor((hi - lo) / bin)) + 1;
  if (nbins > 1'000'000) return std::nullopt;  // elevations spanning more than 20000 deg: not angles
  auto binOf = [&](float e) { return std::min(nbins - 1, static_cast<std::size_t>((e - lo) / bin)); };
  // A histogram per chunk (a fixed number of them), then their sum.
  constexpr std::size_t kChunks = 8;
  const std::size_t chunk = (el.size() + kChunks - 1) / kChunks;
  std::vector<std::vector<std::uint32_t>> part(kChunks);
  tbb::parallel_for(std::size_t{0}, kChunks, [&](std::size_t c) {
    part[c].assign(nbins, 0);
    for (std::size_t i = c * chunk; i < std::min(el.size(), (c + 1) * chunk); ++i)
      if (!std::isnan(el[i])) ++part[c][binOf(el[i])];
  });
  std::vector<std::uint32_t> hist(nbins, 0);
  for (const auto& h : part)
    for (std::size_t b = 0; b < nbins; ++b) hist[b] += h[b];

  // A bin is part of a band when it holds more than a stray point or two (points at very short
  // range, where the lasers' offsets from the optical centre bend the cone, fall between bands).
  const std::uint32_t occupied = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(valid / 20000));
  std::vector<std::int32_t> band_of_bin(nbins, -1);
  struct Band { std::size_t first, last; std::size_t count; };
  std::vector<Band> bands;
  for (std::size_t b = 0; b < nbins;) {
    if (hist[b] <= occupied) { ++b; continue; }
    Band band{b, b, 0};
    while (b < nbins && hist[b] > occupied) band.count += hist[b], band.last = b++;
    bands.push_back(band);
  }
  const int max_width_bins = static_cast<int>(std::ceil(o.max_band_deg / o.bin_deg));
  std::size_t in_bands = 0;
  for (const Band& band : bands) {
    if (static_cast<int>(band.last - band.first + 1) > max_width_bins) return std::nullopt;
    in_bands += band.count;
  }
  const int n = static_cast<int>(bands.size());
  if (n < o.min_rings || n > o.max_rings) return std::nullopt;
  if (static_cast<double>(in_bands) < o.min_fraction * static_cast<double>(valid)) return std::nullopt;

  // Band index 0 = highest elevation (the ring grid's top row).
  for (int k = 0; k < n; ++k)
    for (std::size_t b = bands[k].first; b <= bands[k].last; ++b) band_of_bin[b] = n - 1 - k;
  std::vector<std::int32_t> ring(el.size(), -1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, el.size(), 1 << 16), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      if (!std::isnan(el[i])) ring[i] = band_of_bin[binOf(el[i])];
  });
  return ring;
}

}  // namespace mfcalib::calib
