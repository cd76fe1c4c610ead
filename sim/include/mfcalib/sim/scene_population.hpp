#pragma once
// Scene populations: one integer seed -> one trial's whole capture (scene kind and layout, sensor
// rig, camera, LiDAR model, integration time), so a validation can draw as many fresh captures as
// it likes and any one of them can be rebuilt from its seed alone (docs/scenes.md, "Populations").
//
//   PopulationMember m = drawMember(PopulationOptions{}, 1234);
//   writeSceneGlb(generateMember(m), "m.glb");
//   SimulateOptions so = simulateOptionsFor(m);  so.scene = "m.glb";  so.output_dir = "cap";
//   simulateCapture(so);   // = `mfcalib simulate --population-seed 1234 -o cap`
//
// Distributions (each attribute from its own stream of (seed, attribute), so restricting the kinds
// or the models does not change the other draws of a seed):
//   kind, LiDAR model      uniform over PopulationOptions::kinds / lidar_models
//   scene seed             uniform in [0, 2^31); layout scale uniform in [0.8, 1.25]
//   variation              on: materials and the kind's fixed layout values drawn too (scene_generator.hpp)
//   rig height offset      uniform in [height_offset_min_m, height_offset_max_m]
//   rig tilt offset        uniform in [-max_tilt_offset_deg, +max_tilt_offset_deg]
//   baseline               length log-uniform in [baseline_min_m, baseline_max_m]; direction uniform
//                          on the sphere with its forward (LiDAR x) part scaled by 0.3 (cameras sit
//                          beside, above or below a LiDAR more than in front of it); each component
//                          then clipped to the kind's free space (SceneKindInfo::max_camera_*)
//   mounting rotation      direction uniform on the sphere, angle uniform in [0, max_mount_rotation_deg]
//   image size             uniform over the sensor sizes of kImageSizes, times image_scale
//   horizontal FOV         uniform in [hfov_min_deg, hfov_max_deg]: the true field of the image
//                          (distortion included), edge to edge through the principal point
//   distortion model       uniform over distortion_models; coefficients scaled to the field of view
//                          (populationLens), so the model stays monotonic past the image corners
//   exposure               log-uniform in [exposure_min, exposure_max] x the kind's exposure_scale
//   image noise            full well log-uniform in [4000, 40000] e-, read noise uniform in [2, 20] e-
//   integration time       IntegrationPolicy (Livox 30 s and one sweep for spinning models by default)
//   capture seed           uniform in [1, 2^31): the LiDAR's and the camera's noise
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mfcalib/sim/scene_generator.hpp"
#include "mfcalib/sim/simulate.hpp"

namespace mfcalib::sim {

/// Seeds 1-1000 are the tuning range: development, the bundled Table 1 and anything fitted to
/// results may use them. Evaluation seeds lie outside it (a range above it, or seedFromString).
constexpr std::uint64_t kTuningSeedFirst = 1, kTuningSeedLast = 1000;
inline bool isTuningSeed(std::uint64_t seed) { return seed >= kTuningSeedFirst && seed <= kTuningSeedLast; }

/// A stable 64-bit seed from a string (a commit hash, "evaluation-2027"): FNV-1a over its bytes, then
/// splitmix64's finaliser; a result inside the tuning range is moved above it, so a string never
/// names a tuning seed. The same string gives the same seed on every platform.
std::uint64_t seedFromString(const std::string& text);

/// Image sizes a member draws from (width, height): common machine-vision and automotive sensors.
extern const std::array<std::array<int, 2>, 8> kImageSizes;

enum class IntegrationPolicy {
  kDefault,  ///< Livox (Risley) models livox_integration_s, spinning models one sweep
  kFixed,    ///< every model fixed_integration_s
  kRange,    ///< log-uniform in [integration_min_s, integration_max_s]; spinning: whole sweeps, at least one
};
std::string integrationPolicyName(IntegrationPolicy p);             ///< "default", "fixed", "range"
IntegrationPolicy parseIntegrationPolicy(const std::string& name);  ///< throws mfcalib::Error (usage)

struct PopulationOptions {
  /// Kinds to draw from; empty = every kind but the hopeless ones (degenerate: a calibrator must say
  /// "not converged" there, so it belongs in a set of its own, not in an accuracy population).
  std::vector<std::string> kinds;
  std::vector<std::string> lidar_models;  ///< empty = every model of the core's table
  IntegrationPolicy integration = IntegrationPolicy::kDefault;
  double livox_integration_s = 30.0;      ///< kDefault, Risley models (the paper accumulates 30 s)
  double fixed_integration_s = 10.0;      ///< kFixed
  double integration_min_s = 0.1, integration_max_s = 30.0;  ///< kRange
  // Rig
  double height_offset_min_m = -0.3, height_offset_max_m = 0.4;
  double max_tilt_offset_deg = 4.0;
  double baseline_min_m = 0.03, baseline_max_m = 1.5;
  double max_mount_rotation_deg = 10.0;
  // Camera
  double hfov_min_deg = 40.0, hfov_max_deg = 120.0;
  std::vector<std::string> distortion_models = {"none", "plumb_bob", "rational_polynomial", "equidistant"};
  double image_scale = 1.0;               ///< multiplies the drawn image size (0.25-1: cheaper CI images)
  double exposure_min = 0.3, exposure_max = 1.2;  ///< the renderer's default is 0.6
  int texture_size = 256;                 ///< SceneGeneratorOptions::texture_size
  void check() const;                     ///< throws mfcalib::Error naming the bad option
  /// The kinds and models actually drawn from (the defaults filled in).
  std::vector<std::string> effectiveKinds() const;
  std::vector<std::string> effectiveModels() const;
};

/// Everything that defines one trial's capture. Units in the names; JSON keys are the field names.
struct PopulationMember {
  std::uint64_t seed = 0;        ///< the member's seed (drawMember's argument)
  /// The scene: kind, scene seed, layout scale, texture size, vary = true, and the rig (height and
  /// tilt offsets, camera offset = the baseline, mounting rotation, image size, pinhole focal of the FOV).
  SceneGeneratorOptions scene;
  double hfov_deg = 0.0;         ///< true horizontal field of view of the image
  std::string distortion = "none";
  std::vector<double> coefficients;  ///< OpenCV order (camera_model.hpp)
  double focal_px = 0.0;         ///< focal length of the lens model (fx = fy), pixels
  double exposure = 0.6;         ///< CameraRenderOptions::exposure
  double full_well_e = 10000.0, read_noise_e = 5.0;
  std::string lidar_model;
  double integration_time_s = 0.0;
  std::uint64_t capture_seed = 1;  ///< LiDAR and camera noise (SimulateOptions lidar.seed, render.seed)

  double baselineM() const { return scene.rig.camera_in_lidar_m.norm(); }
  std::string toJson() const;    ///< one object, keys as the fields (rig fields flattened), 2-space indent
  /// Reads toJson()'s output back. Throws mfcalib::Error naming `source` and the bad key.
  static PopulationMember fromJson(const std::string& json, const std::string& source = "member JSON");
};

/// Draws one member. Deterministic: the same options and seed give the same member everywhere.
PopulationMember drawMember(const PopulationOptions& options, std::uint64_t seed);

/// The lens for a field of view: focal length and coefficients of `model` for an image of
/// width x height whose horizontal field (edge to edge) is hfov_deg, with distortion drawn from
/// `strength_draws` (six numbers in [0, 1)). Radial terms are scaled by powers of the image corner's
/// radius, so the same draws give a comparable image-edge distortion at 40 and at 120 degrees; a
/// draw whose model would fold over inside the image (not invertible up to 10 % past the corners)
/// is halved until it does not. Exposed for the tests.
CameraModel populationLens(const std::string& model, int width, int height, double hfov_deg,
                           const std::array<double, 6>& strength_draws);

/// The member's scene, rig included (generateScene(member.scene)).
GeneratedScene generateMember(const PopulationMember& member);

/// SimulateOptions for the member's capture on top of `base` (scene file, output folder, sub-rays,
/// spp... stay the caller's): LiDAR model, integration time, capture seed, camera size, focal,
/// distortion model and coefficients, exposure and noise. sim::simulateCapture of the member's
/// scene with these options is the member's capture.
SimulateOptions simulateOptionsFor(const PopulationMember& member, const SimulateOptions& base = {});

}  // namespace mfcalib::sim
