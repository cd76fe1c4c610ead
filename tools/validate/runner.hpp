#pragma once
// Runs validation trials: simulates each (scene, LiDAR model, integration time) once into a cache of
// capture folders, prepares each capture's edges once (they do not depend on the initial guess),
// then runs every trial's registration from its exactly perturbed guess, in parallel over trials.
// Results are stored by trial index, so they do not depend on the number of threads.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mfcalib/calib/pipeline.hpp"
#include "validate/plan.hpp"
#include "validate/trial.hpp"

#include "mfcalib/sim/lidar_sim.hpp"

namespace mfcalib::validate {

/// How captures are simulated (the same for every scene of a run).
struct SimSettings {
  int sub_rays = 32;                ///< per LiDAR pulse
  int edge_sub_rays = 256;          ///< per pulse across an edge (lidar_sim.hpp); 0 = no refinement
  sim::EdgeRefinement edge_refinement = sim::LidarSimOptions{}.edge_refinement;  ///< which of them it traces
  int camera_width = 1280, camera_height = 1024;
  int samples_per_pixel = 4;        ///< camera supersampling
  std::string distortion = "plumb_bob";
  std::uint64_t seed = 1;           ///< simulation seed (not the perturbation seeds)
  void check() const;
  /// Short stable hash of the settings, part of the cache folder name.
  std::string tag() const;
};

struct RunnerOptions {
  std::filesystem::path scenes_dir;   ///< where bundled scenes NAME.glb live
  std::filesystem::path cache_dir;    ///< simulated captures (reused when present)
  SimSettings sim;
  calib::PipelineOptions pipeline;    ///< base calibrator options; each configuration switches edges/beam
  int threads = 0;                    ///< 0 = all cores
  /// Non-empty: each trial's stage-by-stage calibrator log goes to DIR/TrialSpec::logFileName(),
  /// so a surprising row of trials.csv can be read without re-running it by hand.
  std::filesystem::path trial_log_dir;
  std::function<void(const std::string&)> progress;  ///< one line per event; may be empty
  void check() const;
};

/// The scene file for a plan entry: an existing .glb/.gltf path, or scenes_dir/NAME.glb. A folder with
/// capture.yaml is a capture (returned empty: nothing to simulate). Throws mfcalib::Error when neither.
std::filesystem::path resolveScene(const std::string& scene, const std::filesystem::path& scenes_dir);

/// Simulates (or reuses) the capture of `scene` with `model` and `integration_s`; returns its folder.
/// A cached capture is reused only when it was simulated from the same scene bytes (a fingerprint
/// stored in the capture): an edited or regenerated scene of the same name is simulated again.
std::filesystem::path ensureCapture(const std::string& scene, const std::string& model, double integration_s,
                                    const RunnerOptions& options);

/// Simulates (or reuses) a population member's capture: the member's scene (written beside the
/// capture as NAME.glb), LiDAR, integration time, camera and noise, with `options.sim`'s sub-rays and
/// samples per pixel (its camera size, distortion and seed are the member's own). The folder name
/// holds the member's kind, seed and model and a hash of its parameters and the simulation settings.
std::filesystem::path ensureMemberCapture(const sim::PopulationMember& member, const RunnerOptions& options);

/// Calibrator options for a configuration name (parseConfig) on top of `base`.
calib::PipelineOptions optionsForConfig(const std::string& config, const calib::PipelineOptions& base);

/// Runs the trials; a trial that throws becomes a record with ran = false and the message.
std::vector<TrialRecord> runTrials(const std::vector<TrialSpec>& trials, const ValidationPlan& plan,
                                   const RunnerOptions& options);

/// Fills a record's error fields from an estimate and the ground truth.
void fillErrors(const Isometry3d& T_initial, const Isometry3d& T_final, const Isometry3d& T_gt, TrialRecord* r);

}  // namespace mfcalib::validate
