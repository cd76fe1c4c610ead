#pragma once
// The fine stage of the registration from one start (Sec. III-D): rounds of matching (kappa-NN
// lines) and Ceres optimisation while the match distance shrinks. The calibrator runs it from
// several starts (the coarse stage's best poses and the guess) and keeps the one that explains the
// most LiDAR edges; two different poses explaining about as many mean the scene is ambiguous.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "mfcalib/calib/calibrator.hpp"

namespace mfcalib::calib {

struct FineOutcome {
  Isometry3d start = Isometry3d::Identity();
  Isometry3d T = Isometry3d::Identity();  ///< the last pose
  std::string settle;                     ///< how it settled (the verdict's words); empty: it did not
  bool settled() const { return !settle.empty(); }
  FailureReason failure = FailureReason::kNone;  ///< a hard stop inside the rounds (too few matches, diverged, solver)
  std::string reason;
  SolverResult last;
  std::vector<LineResidual> residuals;    ///< of the last round
  std::vector<MatchResult> matches;       ///< per view, of the last round
  std::vector<IterationRecord> history;
  int iterations = 0, solver_iterations = 0;
  double final_cost = 0.0;
  double match_s = 0.0, solve_s = 0.0;    ///< wall time
  double match_fraction = 0.0;            ///< matched / visible points of the last round
  /// A global-step run that did not match significantly more than the pose it started around
  /// (run_choice.hpp): it never becomes the result, but it still counts as a rival (ambiguity,
  /// equally_good_runs).
  bool rival_only = false;
};

/// Matched / visible (projecting into the image) points over all views and types.
double matchFraction(const std::vector<MatchResult>& matches);
/// The same per edge type (0 for a type with no visible points).
std::array<double, kNumEdgeTypes> matchFractionPerType(const std::vector<MatchResult>& matches);
/// "matched fraction 0.735 (dc 0.80, dd 0.70, int 0.72)" for progress lines.
std::string describeMatchFraction(const std::vector<MatchResult>& matches);

/// The matches cycle when the pose T comes back to within rotation_deg / translation_cm of where it
/// was 2 to `longest` rounds before (`previous`: the poses of the earlier rounds, oldest first).
/// Returns that number of rounds (the period), or 0.
int cyclePeriod(const std::vector<Isometry3d, Eigen::aligned_allocator<Isometry3d>>& previous, const Isometry3d& T,
                int longest, double rotation_deg, double translation_cm);

FineOutcome fineStage(const std::vector<CalibrationView>& views, const std::vector<std::vector<MatchPoint>>& points,
                      const std::vector<CameraModel>& cameras, const Isometry3d& start, const Isometry3d& T_initial,
                      const CalibratorOptions& options, const std::function<void(const std::string&)>& say);

}  // namespace mfcalib::calib
