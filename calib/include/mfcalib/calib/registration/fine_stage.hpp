#pragma once
// The fine stage of the registration from one start (Sec. III-D): rounds of matching (kappa-NN
// lines) and Ceres optimisation while the match distance shrinks. The calibrator runs it from
// several starts (the coarse stage's best poses and the guess) and keeps the one that explains the
// most LiDAR edges; two different poses explaining about as many mean the scene is ambiguous.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "mfcalib/calib/common/failure_reason.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/common/progress.hpp"
#include "mfcalib/calib/registration/calibration_view.hpp"
#include "mfcalib/calib/registration/group_offsets.hpp"
#include "mfcalib/calib/registration/matcher.hpp"
#include "mfcalib/calib/registration/noise_model.hpp"
#include "mfcalib/calib/registration/solver.hpp"

namespace mfcalib::calib {

struct FineStageOptions {
  int max_iterations = 30;
  double initial_max_distance_px = 20.0;
  double final_max_distance_px = 4.0;
  double distance_shrink = 0.7;
  double converge_rotation_deg = 1e-3;
  double converge_translation_cm = 1e-2;
  /// Along a weakly held direction the matches change a little every round and the pose creeps by
  /// hundredths of its uncertainty without ever meeting the absolute bounds: the Mahalanobis length
  /// of the step under the round's Hessian covariance (Sec. III-D) tells that it has settled.
  double converge_sigma_fraction = 0.05;
  /// The matches cycle between a few sets: measured periods are 2-3 rounds on the simulated street
  /// and 5 on road-b (docs/real-data.md).
  double converge_cycle_sigma = 0.5;
  int converge_cycle_rounds = 6;
  std::size_t min_matches = 100;
  /// The divergence bounds stop a run that wanders off. With verdict.search_margin_fraction they
  /// decide how far a start may be from the truth: at 15 deg / 30 cm a start 10 deg / 30 cm off
  /// is refused at the truth (it lies at the bound; 0 of 80 bundled-scene starts), at 30 deg /
  /// 60 cm 62 of those 80 converged. The one false accept these bounds made on the populations was
  /// a single spinning sweep wandering to a pose 3.8 deg / 26 cm off, so the single-sweep verdict
  /// profile keeps 15 deg / 30 cm (sweep_profile.hpp). Corridor runs drifting 40-55 cm along a
  /// corridor with small 1-sigma are refused by the verdict's rival and jackknife checks, not by these.
  double max_jump_rotation_deg = 30.0;
  double max_jump_translation_cm = 60.0;
  GroupOffsetOptions group_offsets;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("max_iterations", max_iterations, "rounds", "match/solve rounds of one run at most");
    v.option("initial_max_distance_px", initial_max_distance_px, "px", "match distance of the first round");
    v.option("final_max_distance_px", final_max_distance_px, "px", "the match distance shrinks to this");
    v.option("distance_shrink", distance_shrink, "", "factor on the match distance per round");
    v.option("converge_rotation_deg", converge_rotation_deg, "deg",
             "settled when a round at the final distance moves the pose less than this and converge_translation_cm");
    v.option("converge_translation_cm", converge_translation_cm, "cm", "(with converge_rotation_deg)");
    v.option("converge_sigma_fraction", converge_sigma_fraction, "",
             "or when the step is under this fraction of its own 1-sigma in every direction (0: off)");
    v.option("converge_cycle_sigma", converge_cycle_sigma, "sigma",
             "or when the pose comes back to where it was 2 to converge_cycle_rounds rounds before, by steps under this (0: off)");
    v.option("converge_cycle_rounds", converge_cycle_rounds, "rounds", "longest cycle looked for");
    v.option("min_matches", min_matches, "matches", "fewer matches in a round end the run (too_few_matches)");
    v.option("max_jump_rotation_deg", max_jump_rotation_deg, "deg", "a run whose pose moves farther from the initial guess diverged");
    v.option("max_jump_translation_cm", max_jump_translation_cm, "cm", "(with max_jump_rotation_deg)");
    v.group("group_offsets", group_offsets, "down-weight groups of neighbouring matches that share an offset the pose cannot explain");
  }
};

/// One match/solve round of a run.
struct IterationRecord {
  int iteration = 0;
  double max_distance_px = 0.0;
  std::size_t matches = 0;
  double initial_cost = 0.0, final_cost = 0.0;  ///< Ceres cost of this round
  int solver_iterations = 0;
  double rotation_change_deg = 0.0, translation_change_cm = 0.0;  ///< pose change this round
};

/// The sub-stages a fine-stage run drives, with their own options.
struct FineStageParts {
  const MatcherOptions& matcher;
  const SolverOptions& solver;
  const NoiseModelOptions& noise;
};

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
  /// Of the last round's residuals, the share in groups weighted under one half (group_offsets.hpp).
  double offset_share = 0.0;
  /// Per residual of the last round, the group weight its sigma_px was divided by the root of (1: none).
  std::vector<double> group_weights;
  /// A global-step run that did not match significantly more than the pose it started around
  /// (run_choice.hpp): it never becomes the result, but it still counts as a rival (ambiguity,
  /// equally_good_runs).
  bool rival_only = false;
};

/// The run as the verdict judges it: its residuals with the noise model's sigma_i, without the group
/// weights (and sum_sq_whitened recomputed). The weights keep a few offset lines from pulling the
/// pose; they must not also hide, from the jackknife and the covariance, that the edges disagree:
/// a camera model without its distortion leaves offsets in many groups at once, and judged with its
/// weights a run was accepted 0.21 deg / 5.5 cm off (Hopeless.WrongCameraModelIsNotConverged).
FineOutcome withoutGroupWeights(const FineOutcome& run, const std::vector<CameraModel>& cameras);

/// Matched / visible (projecting into the image) points over all views and types.
double matchFraction(const std::vector<MatchResult>& matches);
/// The same per edge type (0 for a type with no visible points).
std::array<double, kNumEdgeTypes> matchFractionPerType(const std::vector<MatchResult>& matches);
/// Both, for progress events.
progress::MatchFractions matchFractions(const std::vector<MatchResult>& matches);

/// The matches cycle when the pose T comes back to within rotation_deg / translation_cm of where it
/// was 2 to `longest` rounds before (`previous`: the poses of the earlier rounds, oldest first).
/// Returns that number of rounds (the period), or 0.
int cyclePeriod(const std::vector<Isometry3d, Eigen::aligned_allocator<Isometry3d>>& previous, const Isometry3d& T,
                int longest, double rotation_deg, double translation_cm);

/// One run from `start`. `run` names it in the progress events of its rounds (empty `progress`: not
/// narrated).
FineOutcome fineStage(const std::vector<CalibrationView>& views, const std::vector<std::vector<MatchPoint>>& points,
                      const std::vector<CameraModel>& cameras, const Isometry3d& start, const Isometry3d& T_initial,
                      const FineStageOptions& options, const FineStageParts& parts, const std::string& run = "",
                      const ProgressFn& progress = {});

}  // namespace mfcalib::calib
