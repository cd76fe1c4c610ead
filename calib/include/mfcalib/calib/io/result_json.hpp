#pragma once
// result.json and the extrinsic files of a calibration run. result.json is written always; the
// extrinsic files only when the run converged (and stale ones from an earlier run are removed
// otherwise), so a failed run can never be mistaken for a result. Atomic writes.
#include <filesystem>
#include <optional>
#include <string>

#include "mfcalib/calib/calibration_result.hpp"

namespace mfcalib::calib {

/// The result as JSON text (pretty-printed).
std::string resultToJson(const CalibrationResult& result);

struct WrittenOutputs {
  std::filesystem::path result_json;
  std::optional<std::filesystem::path> extrinsic;  ///< only when converged
  std::optional<std::filesystem::path> exports;    ///< ROS 2 / URDF / KITTI lines, only when converged
};

/// Writes OUT/result.json always; OUT/extrinsic.yaml and OUT/extrinsic_exports.txt only when converged.
WrittenOutputs writeCalibrationOutputs(const std::filesystem::path& out_dir, const CalibrationResult& result);

}  // namespace mfcalib::calib
