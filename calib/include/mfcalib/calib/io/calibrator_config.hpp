#pragma once
// The calibrator's options as a configuration file (`mfcalib calibrate --config FILE.yaml`) and as the
// "options" block of result.json. Keys are the option names grouped by component, e.g.
//   image_edges: {canny_low: 40, canny_high: 100}
//   beam: {enabled: true, model: threshold, detection_fraction: 0.1, divergence_vertical_deg: 0.28}
//   matcher: {kappa: 6}
//   edge_types: [depth_continuous, depth_discontinuous, intensity]
// Unknown keys and wrongly typed values throw mfcalib::Error naming the file and the key.
#include <filesystem>
#include <string>

#include "mfcalib/calib/calibrator.hpp"

namespace mfcalib::calib {

/// Applies a YAML (or JSON) text to `options`; `source` names the file in error messages.
void applyCalibratorConfig(const std::string& text, const std::string& source, CalibratorOptions* options);
/// Reads FILE and applies it; lidar-edge options under `lidar_edges:` are returned as JSON text
/// (their owner parses them) — empty when absent.
std::string applyCalibratorConfigFile(const std::filesystem::path& file, CalibratorOptions* options);
/// The same for a text already read (`source` names it in error messages).
std::string applyCalibratorConfigText(const std::string& text, const std::string& source, CalibratorOptions* options);

/// "dc,dd,int" or full names, comma separated -> use_types. Throws mfcalib::Error on unknown names.
std::array<bool, kNumEdgeTypes> parseEdgeTypeList(const std::string& list);

}  // namespace mfcalib::calib
