#pragma once
// Which LiDAR of the model table (core/lidar_model.hpp) recorded a cloud: from the message type
// (a Livox CustomMsg or a cloud with a Livox `line` field is a Risley scanner, a cloud with a
// `ring` field a spinning one), the number of channels (lines or rings), the point rate and the
// field of view the points span. Used by `mfcalib import` when --lidar-model is not given.
#include <string>

#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib::bag {

struct ModelGuess {
  std::string model;   ///< a key of the model table; empty when nothing fits
  std::string reason;  ///< what was measured and why this model (or why none)
};

/// `cloud` in the LiDAR frame with its `channel` (Livox line) or `ring` field; `seconds` the time
/// it was accumulated over (for the point rate).
ModelGuess guessLidarModel(const PointCloud& cloud, double seconds);

}  // namespace mfcalib::bag
