#pragma once
// The LiDAR edge extractor's options in a configuration file, under `lidar_edges:` (the block
// applyCalibratorConfigFile hands back), and in result.json's "options.lidar_edges". Keys are the
// option names of lidar_edges.hpp grouped as there, e.g.
//   lidar_edges:
//     depth_continuous: {voxel_size: 0.5, plane: {thickness: 0.02}, flatness: {min_width: 0.09}}
//     spherical: {image: {resolution_deg: 0.1}, depth: {jump_min: 0.15}, ring: {paint_min_step: 8}}
// Unknown keys and wrongly typed values throw mfcalib::Error naming the file and the key.
#include <string>

#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"

namespace mfcalib::calib {

/// Applies the JSON text of a `lidar_edges:` block; `source` names the file in messages. Checks.
void applyLidarEdgeConfig(const std::string& json_text, const std::string& source, LidarEdgeOptions* options);

/// Every scalar option as JSON text (the same keys).
std::string lidarEdgeOptionsToJson(const LidarEdgeOptions& options);

}  // namespace mfcalib::calib
