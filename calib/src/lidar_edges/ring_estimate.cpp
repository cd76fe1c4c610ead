// Rings from elevation bands (ring_estimate.hpp).
#include "lidar_edges/ring_estimate.hpp"

#include <algorithm>
#include <cmath>

namespace mfcalib::calib {

std::optional<std::vector<std::int32_t>> estimateRings(const std::vector<float>& el,
                                                       const RingEstimateOptions& o) {
  const double bin = o.bin_deg * M_PI / 180.0;
  float lo = INFINITY, hi = -INFINITY;
  std::size_t valid = 0;
  for (float e : el) {
    if (std::isnan(e)) continue;
    lo = std::min(lo, e);
    hi = std::max(hi, e);
    ++valid;
  }
  if (valid == 0) return std::nullopt;
  const std::size_t nbins = static_cast<std::size_t>(std::floor((hi - lo) / bin)) + 1;
  if (nbins > 1'000'000) return std::nullopt;  // elevations spanning more than 20000 deg: not angles
  std::vector<std::uint32_t> hist(nbins, 0);
  auto binOf = [&](float e) { return std::min(nbins - 1, static_cast<std::size_t>((e - lo) / bin)); };
  for (float e : el)
    if (!std::isnan(e)) ++hist[binOf(e)];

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
  for (std::size_t i = 0; i < el.size(); ++i)
    if (!std::isnan(el[i])) ring[i] = band_of_bin[binOf(el[i])];
  return ring;
}

}  // namespace mfcalib::calib
