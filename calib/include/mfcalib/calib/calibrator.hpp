#pragma once
// The registration of MFCalib on prepared views: bias correction (Sec. III-C), coarse stage, then
// the search (search/search.hpp): rounds of matching (Sec. III-D-1) and Ceres optimisation
// (Sec. III-D-3) from several starts, the probe and global steps, the run choice and the verdict.
// Several captures of one rig are calibrated jointly: every view adds its residuals to one shared
// T_camera_lidar.
#include <vector>

#include "mfcalib/calib/calibration_result.hpp"
#include "mfcalib/calib/common/progress.hpp"
#include "mfcalib/calib/registration/calibration_view.hpp"
#include "mfcalib/calib/search/calibrator_options.hpp"

namespace mfcalib::calib {

/// Runs the registration. Data problems a user must fix (no views, a camera whose size disagrees
/// with the image) throw mfcalib::Error; everything else ends in result.converged with its reason.
/// `diagnostics` (optional) receives the used points and final matches per view, for the pictures.
CalibrationResult calibrate(const std::vector<CalibrationView>& views, const Isometry3d& T_initial,
                            const CalibratorOptions& options, const ProgressFn& progress = {},
                            std::vector<ViewDiagnostics>* diagnostics = nullptr);

}  // namespace mfcalib::calib
