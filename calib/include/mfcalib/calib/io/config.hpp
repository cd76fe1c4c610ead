#pragma once
// The calibrator's options as a configuration file (`mfcalib calibrate --config FILE.yaml`) and as
// the "options" block of result.json. Keys are the registry's (common/options.hpp): every option
// of every stage under its stage's name, e.g.
//   lidar_edges: {depth_continuous: {voxel_size: 0.5}, spherical: {ring: {paint_min_step: 8}}}
//   image_edges: {texture_factor: 1.5}
//   beam: {model: echo, divergence_vertical_deg: 0.28}
//   fine: {min_matches: 40}
//   verdict: {min_match_fraction: 0.2}
//   edge_types: [depth_continuous, intensity]
// `mfcalib options --yaml` prints every key with its default, unit and meaning.
// Unknown keys, wrongly typed or non-finite values, and values that fail check() throw
// mfcalib::Error naming the file and the key.
#include <array>
#include <filesystem>
#include <string>

#include "mfcalib/calib/pipeline.hpp"

namespace mfcalib::calib {

/// Applies a YAML (or JSON) text to `options`; `source` names the file in error messages. All or
/// nothing: on an error `options` is unchanged.
void applyConfigText(const std::string& text, const std::string& source, PipelineOptions* options);
/// The same for the registration's keys alone (no lidar_edges, no image_edges), and for the LiDAR
/// edge extractor's keys alone (the text is the `lidar_edges:` block's content).
void applyConfigText(const std::string& text, const std::string& source, CalibratorOptions* options);
void applyConfigText(const std::string& text, const std::string& source, LidarEdgeOptions* options);
/// Reads FILE (a regular file, at most 1 MB) and applies it.
void applyConfigFile(const std::filesystem::path& file, PipelineOptions* options);

/// The effective configuration as JSON text: every option, the keys a configuration file uses.
std::string optionsToJson(const PipelineOptions& options);
std::string optionsToJson(const CalibratorOptions& options);
std::string optionsToJson(const LidarEdgeOptions& options);

/// "dc,dd,int" or full names, comma separated -> use_types (the CLI's --edges). Throws
/// mfcalib::Error on unknown names or an empty selection.
std::array<bool, kNumEdgeTypes> parseEdgeTypeList(const std::string& list);

}  // namespace mfcalib::calib
