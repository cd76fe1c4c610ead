#pragma once
// One search for the pose (Sec. III-D), from the coarse stage's result in r: the fine stage from
// several starts (the coarse stage's best poses and the guess), the probe step along the best run's
// weakest direction, the run choice (run_choice.hpp), the optional refinement with held-back points
// at the final match distance, and the verdict (verdict.hpp). The calibrator runs it once, or twice
// when the ground compensation's edges were held back (calibrator.cpp).
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "mfcalib/calib/calibrator.hpp"

namespace mfcalib::calib {

/// What a search reads and does not change.
struct SearchContext {
  const std::vector<CalibrationView>& views;
  const std::vector<CameraModel>& cameras;
  const Isometry3d& T_initial;
  const CalibratorOptions& options;
  const ProgressFn& say;  ///< progress lines (may be empty)
  std::size_t held_back = 0;  ///< intensity edges held back from `pts` (for the refinement's message)
};

/// Searches on the points `pts`, refined with `refine_with` when given (null: no refinement). Writes
/// the pose, history, iterations, cost, timings, covariance and the verdict's statistics into r, and
/// returns the failure and its reason (kNone: converged).
std::pair<FailureReason, std::string> searchPose(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& pts,
                                                 const std::vector<std::vector<MatchPoint>>* refine_with,
                                                 CalibrationResult& r);

}  // namespace mfcalib::calib
