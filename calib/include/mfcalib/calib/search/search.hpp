#pragma once
// One search for the pose (Sec. III-D), from the coarse stage's result: the fine stage from several
// starts (the coarse stage's best poses and the guess), the probe step along the best run's weakest
// direction, the global step, the run choice (run_choice.hpp), the optional refinement with
// held-back points at the final match distance, the region jackknife and the verdict
// (verdict.hpp). The calibrator runs it once, or twice when the ground compensation's edges were
// held back (calibrator.cpp). It hands every stage its own options.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "mfcalib/calib/common/failure_reason.hpp"
#include "mfcalib/calib/common/progress.hpp"
#include "mfcalib/calib/registration/calibration_view.hpp"
#include "mfcalib/calib/registration/coarse_search.hpp"
#include "mfcalib/calib/registration/fine_stage.hpp"
#include "mfcalib/calib/search/calibrator_options.hpp"
#include "mfcalib/calib/search/jackknife.hpp"
#include "mfcalib/calib/search/run_choice.hpp"
#include "mfcalib/calib/search/verdict.hpp"

namespace mfcalib::calib {

/// What a search reads and does not change.
struct SearchContext {
  const std::vector<CalibrationView>& views;
  const std::vector<CameraModel>& cameras;
  const Isometry3d& T_initial;
  const CalibratorOptions& options;
  const ProgressFn& progress;  ///< may be empty
  std::size_t held_back = 0;   ///< intensity edges held back from the points (for the refinement's event)
};

struct SearchOutcome {
  FineOutcome run;            ///< the chosen run (refined with the held-back points when that worked)
  bool judged_with_all = false;  ///< the refinement replaced it: it was judged on every point
  /// How far the refinement with the held-back points moved the chosen run (refined minus chosen,
  /// camera frame: rotation deg, translation cm); zero without a refinement.
  Eigen::Vector3d refine_shift_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d refine_shift_translation_cm = Eigen::Vector3d::Zero();
  /// The same shift as the Eq. (7) tangent at the refined pose (chosen boxminus refined): what the
  /// verdict counts (VerdictOptions::count_refine_shift).
  Vector6d refine_shift_tangent = Vector6d::Zero();
  int runs = 0;               ///< fine-stage runs made (starts, probes, hypotheses)
  int chosen = 0;             ///< index of the chosen one (0: the coarse stage's best)
  RivalSpread spread;         ///< the other runs that fit about as well
  std::optional<JackknifeResult> jackknife;  ///< when it ran and computed
  std::optional<VerdictResult> verdict;      ///< when the chosen run ended without a hard failure
  Failure failure;            ///< kNone: converged
  /// Wall time; the search's runs overlap, so matching and solving split it by their thread-seconds.
  double match_s = 0.0, solve_s = 0.0, covariance_s = 0.0;
};

/// Searches on the points `pts`, refined with `refine_with` when given (null: no refinement),
/// from the coarse stage's result `coarse`.
SearchOutcome searchPose(const SearchContext& ctx, const CoarseResult& coarse, const std::vector<std::vector<MatchPoint>>& pts,
                         const std::vector<std::vector<MatchPoint>>* refine_with);

}  // namespace mfcalib::calib
