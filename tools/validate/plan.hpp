#pragma once
// A validation sweep: which scenes, LiDAR models, calibrator configurations, trials and studies.
// expandPlan() turns it into a deterministic list of trials; shards take every n-th trial, so
// `--shard i/n` jobs plus `merge` reproduce a single run exactly.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "validate/population.hpp"
#include "validate/trial.hpp"

namespace mfcalib::validate {

/// A calibrator configuration to compare: which edge types, and the beam correction.
struct ConfigSpec {
  std::string name = "all";
  bool depth_continuous = true;
  bool depth_discontinuous = true;
  bool intensity = true;
  bool beam_correction = true;
};
/// "all", "dc", "dd", "int", "dc+dd", "dc+int", "dd+int", "all-nobeam"; throws mfcalib::Error otherwise.
ConfigSpec parseConfig(const std::string& name);

struct ValidationPlan {
  std::vector<std::string> scenes;              ///< bundled scene names or capture folders (may be empty with a population)
  std::vector<std::string> lidar_models{"avia"};
  /// Scenes that are capture folders -> the LiDAR model their manifest names: such a scene's trials
  /// carry that model, not `lidar_models` (which says what to simulate).
  std::map<std::string, std::string> capture_lidar_models;
  std::vector<std::string> configs{"all"};      ///< the main table's configurations
  int trials = 10;                              ///< starts per (scene, configuration)
  double perturb_deg = 5.0;                     ///< exact initial rotation error, degrees
  double perturb_cm = 10.0;                     ///< exact initial translation error, centimetres
  std::uint64_t seed = 1;
  double integration_s = 10.0;                  ///< simulated accumulation, seconds
  /// Calibrator options applied under every configuration (the YAML text of `--config`, as in
  /// `mfcalib calibrate --config`); empty: the defaults. Kept in the plan so shards and the report
  /// carry the exact options.
  std::string calibrator_config;

  // Standard comparisons, one flag each.
  bool ablation = false;    ///< all edges vs each type alone vs pairs
  bool beam_study = false;  ///< beam correction on vs off (and the offset study)
  bool basin = false;       ///< initial perturbation sweep
  bool time_sweep = false;  ///< integration-time sweep
  std::vector<std::pair<double, double>> basin_steps{{1, 10}, {2, 10}, {5, 10}, {10, 20}, {15, 30}};  ///< deg, cm
  std::vector<double> integration_steps{1, 2, 5, 10, 30};  ///< seconds

  /// Fresh population members, each calibrated from `trials` starts (study "population"); they
  /// carry their own LiDAR model and integration time, and their own bounds (PopulationPlan).
  PopulationPlan population;

  // A run counts as converged only when the calibrator says so AND the error is under these
  // (population trials: falseAcceptBounds of their LiDAR model).
  double max_rotation_deg = 0.5;
  double max_translation_cm = 3.0;

  void check() const;
};

/// The bounds a trial's error must stay under to count as converged.
ErrorBounds convergedBounds(const ValidationPlan& plan, const TrialSpec& spec);

/// Deterministic order: study, scene, lidar model, step, configuration, trial (population trials
/// last: member, configuration, trial). Trial seeds depend on
/// (plan seed, scene, step, trial) but not on the configuration: configurations start from the same guesses.
std::vector<TrialSpec> expandPlan(const ValidationPlan& plan);

/// Trials of shard i of n (every n-th, starting at i). Throws on i >= n or n < 1.
std::vector<TrialSpec> selectShard(const std::vector<TrialSpec>& all, int i, int n);
/// Parses "i/n".
std::pair<int, int> parseShard(const std::string& text);

}  // namespace mfcalib::validate

namespace mfcalib::validate {
/// The plan as JSON (written beside every shard, so `merge` can check the shards belong together).
std::string planToJson(const ValidationPlan& plan);
ValidationPlan planFromJson(const std::string& text, const std::string& source);
}  // namespace mfcalib::validate
