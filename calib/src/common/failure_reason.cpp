// Stable names of the failure reasons (failure_reason.hpp).
#include "mfcalib/calib/common/failure_reason.hpp"

namespace mfcalib::calib {

std::string failureReasonName(FailureReason r) {
  switch (r) {
    case FailureReason::kNone: return "";
    case FailureReason::kTooFewEdges: return "too_few_edges";
    case FailureReason::kNotVisible: return "not_visible";
    case FailureReason::kTooFewMatches: return "too_few_matches";
    case FailureReason::kUnconstrained: return "unconstrained";
    case FailureReason::kDiverged: return "diverged";
    case FailureReason::kPoorFit: return "poor_fit";
    case FailureReason::kAmbiguous: return "ambiguous";
    case FailureReason::kMaxIterations: return "max_iterations";
    case FailureReason::kSolverFailed: return "solver_failed";
  }
  return "unknown";
}

}  // namespace mfcalib::calib
