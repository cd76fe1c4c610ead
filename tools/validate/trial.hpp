#pragma once
// One validation trial: what was run (TrialSpec) and what came out (TrialRecord). A sweep is a
// deterministic list of specs; every spec is a pure function of the plan, so a sweep split into
// shards and merged gives the same records as a single run.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mfcalib::validate {

struct TrialSpec {
  std::string scene;            ///< bundled scene name (file stem) or capture folder
  std::string lidar_model = "avia";
  double integration_s = 10.0;  ///< simulated accumulation time, seconds
  std::string config;           ///< calibrator configuration name (see ConfigSpec)
  int trial = 0;                ///< index within (scene, config, perturbation)
  double perturb_deg = 5.0;     ///< exact initial rotation error, degrees
  double perturb_cm = 10.0;     ///< exact initial translation error, centimetres
  std::uint64_t seed = 0;       ///< perturbation seed (derived from the plan seed and the indices)
  std::string study;            ///< which comparison produced it: "table", "ablation", "beam", "basin", "time",
                                ///< "population" (a population member: population.hpp)
  std::string kind;             ///< population trials: the member's scene kind (empty otherwise)
  std::uint64_t member_seed = 0;  ///< population trials: the member's seed (`mfcalib scene --population-seed`)

  /// Stable key, e.g. "office|avia|10|all|5|10|3" (used to match shards and cached results).
  std::string key() const;
  /// File name of the trial's calibrator log (validate --trial-logs), unique within a plan, e.g.
  /// "office_avia_10s_all_5deg_10cm_t3_s1234.log": the scene's file stem (a path's last part), then
  /// every field that tells trials apart; characters other than [A-Za-z0-9.+-] become '_'.
  std::string logFileName() const;
};

struct TrialRecord {
  TrialSpec spec;
  bool ran = false;                 ///< false when the trial could not run (error in `reason`)
  bool calibrator_converged = false;
  bool converged = false;           ///< calibrator_converged AND errors under the plan's bounds
  std::string reason;               ///< calibrator's verdict or the error message
  /// The verdict profile chosen from the capture, as `mfcalib calibrate` chooses it
  /// (calib/search/sweep_profile.hpp): "accumulated" or "single_sweep"; empty when it did not run.
  std::string verdict_profile;
  double initial_rotation_deg = 0, initial_translation_cm = 0;
  double rotation_deg = 0, translation_cm = 0;  ///< final error against ground truth
  /// Final minus ground truth in the camera frame: rx ry rz (deg, small-angle tangent), tx ty tz (cm).
  std::array<double, 6> delta{};
  /// The calibrator's reported 1-sigma on the same axes (CalibrationResult::reported_sigma_*); zero
  /// when it reported none (a run that stopped before its verdict).
  std::array<double, 6> sigma{};
  /// The parts of the covariance in the pose's tangent (rx ry rz deg, tx ty tz cm): the Hessian's,
  /// the region jackknife's and the edge-bias term's 1-sigma (CalibrationResult::sigma_*,
  /// jackknife_sigma_*, edge_bias_sigma_*), and the verdict's largest 1-sigma over its bounds.
  std::array<double, 6> sigma_hessian{}, sigma_jackknife{}, sigma_edge_bias{};
  double worst_direction_ratio = 0;
  std::array<int, 3> edge_points{};  ///< per edge type: depth-continuous, depth-discontinuous, intensity
  std::array<int, 3> matches{};
  int iterations = 0;
  double offset_share = 0;  ///< CalibrationResult::offset_share
  /// Other runs that fit about as well and how far they lie (CalibrationResult::equally_good_*:
  /// rotation deg, translation cm per camera axis).
  int equally_good_runs = 0;
  double equally_good_rotation_deg = 0;
  std::array<double, 3> equally_good_translation_cm{};
  /// CalibrationResult::refine_shift_*: rx ry rz (deg), tx ty tz (cm); zero without a refinement.
  std::array<double, 6> refine_shift{};
  /// The fit at the result (CalibrationResult::match_fraction, residual_variance, and the RMS of
  /// all final residuals in px) and the result's warnings (a second, widened search, a search with
  /// every point, ...): what a rule on the fit's quality or on the retries would be judged by.
  double match_fraction = 0;
  double residual_variance = 0;
  double rms_px = 0;
  std::vector<std::string> warnings;
  double time_s = 0;
};

std::string csvHeader();
std::string toCsvRow(const TrialRecord& r);

/// JSON Lines (one record per line): the shard format and the merge input.
std::string toJsonLine(const TrialRecord& r);
TrialRecord fromJsonLine(const std::string& line, const std::filesystem::path& file, int line_number);
std::vector<TrialRecord> readJsonLines(const std::filesystem::path& file);

}  // namespace mfcalib::validate
