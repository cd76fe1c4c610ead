#pragma once
// What a calibration run returns: the extrinsic with its verdict (converged, and why or why not),
// counts and residuals per edge type, the covariance and its 1-sigma, timings and the effective
// configuration. It is assembled once, at the end of calibrate() (calibrator.cpp), from the values
// the stages returned; io/result_json.hpp writes it.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "mfcalib/calib/common/edge_type_stats.hpp"
#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/common/failure_reason.hpp"
#include "mfcalib/calib/common/stage_timing.hpp"
#include "mfcalib/calib/registration/coarse_search.hpp"
#include "mfcalib/calib/registration/fine_stage.hpp"
#include "mfcalib/calib/search/verdict.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

struct CalibrationResult {
  bool converged = false;
  FailureReason failure = FailureReason::kNone;
  std::string reason;  ///< one sentence: why it converged, or why not (with the figures)

  Isometry3d T_camera_lidar = Isometry3d::Identity();  ///< the estimate (meaningful only when converged)
  Isometry3d T_initial = Isometry3d::Identity();       ///< the guess it started from
  Isometry3d T_coarse = Isometry3d::Identity();        ///< after the coarse stage
  CoarseResult coarse;

  int iterations = 0;          ///< outer match/solve rounds
  int solver_iterations = 0;   ///< Levenberg-Marquardt iterations, all rounds
  double final_cost = 0.0;     ///< Ceres cost of the last round (1/2 sum rho(z^2/sigma^2))
  std::size_t matches = 0;     ///< final matches, all types
  double match_fraction = 0.0;  ///< matched / visible used points, all types
  /// Of the final matches, the share in groups down-weighted under one half for an offset the pose
  /// cannot explain (registration/group_offsets.hpp).
  double offset_share = 0.0;
  int fine_starts = 1;          ///< fine stages run (distinct starts)
  int chosen_start = 0;         ///< which one gave the result (0: the coarse stage's best)
  std::array<EdgeTypeStats, kNumEdgeTypes> per_type{};
  std::vector<IterationRecord> history;

  Matrix6d covariance = Matrix6d::Zero();  ///< tangent (rotation rad, translation m) of the boxplus, Eq. (7)
  double residual_variance = 0.0;          ///< sum (z/sigma)^2 / (m - 6), the covariance's scale
  double covariance_inflation = 1.0;       ///< matches / independent image cells (correlated neighbours)
  Eigen::Vector3d sigma_rotation_deg = Eigen::Vector3d::Zero();     ///< 1-sigma about x, y, z
  Eigen::Vector3d sigma_translation_cm = Eigen::Vector3d::Zero();   ///< 1-sigma along x, y, z
  /// Spread of leave-one-region-group-out re-solves (jackknife.hpp): the dependence on which
  /// structures are in view, which the Hessian cannot see. The verdict bounds covariance + this.
  Matrix6d covariance_jackknife = Matrix6d::Zero();
  Eigen::Vector3d jackknife_sigma_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d jackknife_sigma_translation_cm = Eigen::Vector3d::Zero();
  /// Systematic edge shifts (search/edge_bias.hpp): the part neither the Hessian nor the jackknife sees.
  Matrix6d covariance_edge_bias = Matrix6d::Zero();
  Eigen::Vector3d edge_bias_sigma_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d edge_bias_sigma_translation_cm = Eigen::Vector3d::Zero();
  /// The uncertainty the result reports, per camera axis: Hessian, jackknife and edge-bias covariance
  /// (the verdict's bounds judge the first two only), of the rotation and of the translation's difference from the truth
  /// (t - t_true, which a rotation error also moves by w x t). A 1-sigma: about 95 % of results lie
  /// within twice it of the truth on each axis when the model holds (docs/validation.md measures it).
  Eigen::Vector3d reported_sigma_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d reported_sigma_translation_cm = Eigen::Vector3d::Zero();
  double worst_direction_ratio = 0.0;  ///< largest 1-sigma / bound over all pose directions (> 1: unconstrained)
  Vector6d worst_direction = Vector6d::Zero();  ///< that direction (unit, in bound-scaled tangent units)
  std::vector<WeakDirection> weakly_determined;  ///< accepted weak directions (converged runs only)
  /// Other fine-stage runs (starts and probes) that fit about as well as the result (run_choice.hpp,
  /// equallyGoodSpread): how many, and how far from it they lie at most (rotation; translation per
  /// camera axis). Reported whether or not the run converged: where it is large the capture does not
  /// determine the pose that well, whatever the Hessian says.
  int equally_good_runs = 0;
  double equally_good_rotation_deg = 0.0;
  Eigen::Vector3d equally_good_translation_cm = Eigen::Vector3d::Zero();
  /// How far the refinement with the held-back points (the ground compensation's intensity edges)
  /// moved the chosen run, per camera axis (refined minus chosen; rotation deg, translation cm);
  /// zero when there was none. Many sigma would mean the two sets of edges disagree.
  Eigen::Vector3d refine_shift_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d refine_shift_translation_cm = Eigen::Vector3d::Zero();

  std::vector<StageTiming> timings;  ///< wall time per stage
  double total_seconds = 0.0;
  std::string options_json;          ///< the effective configuration
  /// The verdict profile the run used (search/sweep_profile.hpp): "accumulated" or "single_sweep",
  /// whether it was chosen from the captures or forced by verdict_profile.choice, and why.
  std::string verdict_profile = "accumulated";
  bool verdict_profile_automatic = true;
  std::string verdict_profile_reason;
  std::vector<std::string> warnings;
  std::vector<std::string> captures; ///< names (folders) of the captures used

  std::optional<PoseError> error_initial;  ///< vs ground truth, when the capture has it
  std::optional<PoseError> error_final;
};

}  // namespace mfcalib::calib
