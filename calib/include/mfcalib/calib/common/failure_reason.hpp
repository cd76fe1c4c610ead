#pragma once
// Why a calibration run did not converge. Every stage that can end a run says which of these it
// was; the names are stable strings for scripts (result.json "failure").
#include <string>

namespace mfcalib::calib {

enum class FailureReason {
  kNone,
  kTooFewEdges,      ///< too few LiDAR or image edges to start
  kNotVisible,       ///< no LiDAR edge projects into the image with the initial guess
  kTooFewMatches,    ///< matching found too few pairs
  kUnconstrained,    ///< a direction of the pose is not determined (covariance above the bound)
  kDiverged,         ///< the pose ran away from the initial guess
  kPoorFit,          ///< residuals too large at the end
  kMaxIterations,    ///< the pose still moved when the iteration budget ran out
  kSolverFailed,     ///< Ceres returned no usable solution
  kAmbiguous,        ///< fine stages from different starts end at different poses that fit about equally well
};
std::string failureReasonName(FailureReason r);  ///< "", "too_few_edges", "not_visible", ...

/// A stage's verdict on a run: kNone, or the failure with one sentence saying why (with figures).
struct Failure {
  FailureReason reason = FailureReason::kNone;
  std::string why;
  bool ok() const { return reason == FailureReason::kNone; }
};

}  // namespace mfcalib::calib
