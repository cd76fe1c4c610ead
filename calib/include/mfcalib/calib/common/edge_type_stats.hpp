#pragma once
// Counts and residuals of one edge type in a finished run (CalibrationResult::per_type).
#include <cstddef>

namespace mfcalib::calib {

struct EdgeTypeStats {
  std::size_t edge_points = 0;     ///< extracted (all captures)
  std::size_t used_points = 0;     ///< after type selection and subsampling
  std::size_t matches = 0;         ///< matched at the final pose
  std::size_t visible_points = 0;  ///< used points that project into the image at the final pose
  double match_fraction = 0.0;     ///< matches / visible_points
  double residual_mean_px = 0.0;   ///< of z_i at the final pose (signed)
  double residual_rms_px = 0.0;
  double residual_median_abs_px = 0.0;
  double residual_p90_abs_px = 0.0;
};

}  // namespace mfcalib::calib
