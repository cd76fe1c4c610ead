#pragma once
// Private: the end of a run — residual statistics per edge type, the covariance from the final
// Hessian, and the decision whether the estimate can be trusted.
#include <string>
#include <vector>

#include "mfcalib/calib/calibrator.hpp"

namespace mfcalib::calib {

struct Verdict {
  FailureReason failure = FailureReason::kNone;
  std::string reason;
};

/// Fills r.per_type residual statistics, r.matches, r.covariance and its 1-sigma, and decides.
Verdict judge(const std::vector<CalibrationView>& views, const std::vector<std::vector<MatchPoint>>& points,
              const std::vector<MatchResult>& matches, const std::vector<LineResidual>& residuals,
              const SolverResult& last, const std::string& settle, const CalibratorOptions& o,
              CalibrationResult& r);

/// Covariance = s^2 (J^T W J)^-1 * inflation, via an eigen-decomposition (a null direction gives an
/// effectively infinite variance instead of a failed inverse).
Matrix6d covarianceFromHessian(const Matrix6d& JtJ, double scale);

}  // namespace mfcalib::calib
