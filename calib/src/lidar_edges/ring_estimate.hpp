#pragma once
// Rings of a spinning LiDAR estimated from the points' elevation angles, for clouds written
// without a ring field (an ASCII PCD of x y z intensity, as OpenCalib's road-b). Every laser of a
// spinning sensor sweeps a cone of nearly constant elevation, so the elevations of one sweep fall
// into narrow, well separated bands (64 of them for a Pandar64, 0.167 deg apart at the finest);
// a Livox rosette fills its field of view continuously and yields no such bands, so the estimate
// refuses it and the caller keeps the spherical grid.
#include <cstdint>
#include <optional>
#include <vector>

#include "mfcalib/core/uninit_vector.hpp"

namespace mfcalib::calib {

struct RingEstimateOptions {
  double bin_deg = 0.02;           ///< elevation histogram bin (deg); Pandar64 bands are 0.02-0.04 deg wide
  double max_band_deg = 0.3;       ///< a band wider than this is not a laser's cone (deg)
  int min_rings = 8, max_rings = 256;
  double min_fraction = 0.95;      ///< of the points that must fall into accepted bands
};

/// Per point: the band index, 0 = highest elevation, or -1 (not mapped: NaN elevation, or a point
/// between bands). std::nullopt when the elevations do not form laser bands.
/// `elevation_rad` holds NaN for the points to skip.
std::optional<std::vector<std::int32_t>> estimateRings(const UninitVector<float>& elevation_rad,
                                                       const RingEstimateOptions& options = {});

}  // namespace mfcalib::calib
