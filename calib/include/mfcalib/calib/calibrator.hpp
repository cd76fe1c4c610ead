#pragma once
// The registration stage of MFCalib on prepared edges: bias correction (Sec. III-C), coarse stage,
// then rounds of matching (Sec. III-D-1) and Ceres optimisation (Sec. III-D-3) while the match distance
// shrinks, the covariance from the final Hessian, and the verdict. Several captures of one rig are
// calibrated jointly: every view adds its residuals to one shared T_camera_lidar.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/calib/calibration_result.hpp"
#include "mfcalib/calib/registration/coarse_search.hpp"
#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/image_edges/image_edges.hpp"
#include "mfcalib/calib/registration/matcher.hpp"
#include "mfcalib/calib/registration/noise_model.hpp"
#include "mfcalib/calib/registration/solver.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::calib {

struct CalibratorOptions {
  ImageEdgeOptions image_edges;
  BeamCorrectionOptions beam;
  NoiseModelOptions noise;
  MatcherOptions matcher;
  SolverOptions solver;
  CoarseOptions coarse;
  /// Edge types used for registration, indexed by EdgeType (depth-continuous, depth-discontinuous, intensity).
  std::array<bool, kNumEdgeTypes> use_types{true, true, true};

  int max_iterations = 30;                 ///< match/solve rounds at most
  double initial_max_distance_px = 20.0;   ///< match distance of the first round, pixels
  double final_max_distance_px = 4.0;      ///< it shrinks to this, pixels
  double distance_shrink = 0.7;            ///< factor per round
  double converge_rotation_deg = 1e-3;     ///< converged when a round at the final distance moves less...
  double converge_translation_cm = 1e-2;   ///< ...than both of these,
  /// or (0: off) by less than this fraction of its own 1-sigma in every direction (the Mahalanobis
  /// length of the step under the round's Hessian covariance, Sec. III-D). Along a weakly held
  /// direction the matches change a little every round and the pose creeps by hundredths of its
  /// uncertainty without ever meeting the absolute bounds.
  double converge_sigma_fraction = 0.05;
  /// A pose that comes back (within the absolute bounds) to where it was 2 to converge_cycle_rounds
  /// rounds before, by steps under this many of its 1-sigma, has settled too: the matches cycle.
  /// 0: off. Measured periods: 2-3 rounds on the simulated street, 5 on road-b (docs/real-data.md).
  double converge_cycle_sigma = 0.5;
  int converge_cycle_rounds = 6;
  std::size_t max_points_per_type = 15000; ///< per capture, evenly subsampled for matching and solving

  std::size_t min_edge_points = 100;       ///< fewer LiDAR edge points (all used types): kTooFewEdges
  std::size_t min_image_edge_pixels = 200; ///< fewer image edge pixels in a capture: kTooFewEdges
  std::size_t min_matches = 100;           ///< fewer final matches: kTooFewMatches
  double max_sigma_rotation_deg = 0.1;     ///< any direction's 1-sigma above this: kUnconstrained
  double max_sigma_translation_cm = 1.0;   ///< (rotation and translation scaled by their bounds)
  /// cm, 0: off. A direction over the bounds above that is mostly translation, whose rotation part
  /// stays within max_sigma_rotation_deg and whose translation 1-sigma stays under this, does not
  /// fail the run: it is reported as weakly determined, with its 1-sigma (result.json
  /// `weakly_determined`, and the summary). For single sweeps of a spinning LiDAR, whose forward
  /// translation one sweep barely observes (scenes/real/single-sweep.yaml sets 2).
  double weak_sigma_translation_cm = 0.0;
  double max_jump_rotation_deg = 15.0;     ///< farther from the initial guess: kDiverged
  /// A CAD guess is rarely more than 10-20 cm off; a result farther than this from the guess means
  /// the scene did not pin the translation (measured: corridor runs drifting 40-55 cm along the
  /// corridor while reporting small 1-sigma), so it is reported as diverged rather than returned.
  double max_jump_translation_cm = 30.0;
  /// A result farther from the guess than this fraction of either jump bound is refused (kDiverged):
  /// the search around it was cut off by the bounds (its probes and other starts cross them and
  /// stop), so nothing checked that a better pose lies beyond. Basin sweep: a corridor start
  /// 15 deg / 30 cm off was accepted 0.41 deg / 6.9 cm from the truth, 14.6 deg from the guess, with
  /// all four probes and two starts stopped at the bounds. 1: off.
  double search_margin_fraction = 0.8;
  double max_rms_residual_px = 3.0;        ///< larger final RMS residual: kPoorFit
  double min_match_fraction = 0.6;         ///< fewer of the visible used points matched at the end: kPoorFit
  int fine_starts = 3;                     ///< fine stage from this many distinct starts (coarse best poses, the guess)
  /// The probe step (probe.hpp): the fine stage again from the best pose moved both ways along its
  /// weakest direction, this far in translation or rotation, whichever comes first (0: off).
  /// 25 cm, not 15: a beam-scene start whose coarse stage left it 0.41 deg / 16.8 cm off (the
  /// forward translation, weak) came back to that basin from 15 and 17 cm probes and reached the
  /// truth from 25 cm; on the shared real sweeps the relaxed profile's two accepts over 2 deg went.
  double probe_translation_cm = 25.0;
  double probe_rotation_deg = 2.0;
  /// The global step (probe.hpp): the fine stage again from the best pose turned this far, and a
  /// third as far, about each camera axis, both ways (degrees, 0: off); repeated from a better
  /// pose when one is found, global_rounds times at most. Only when the best run so far matched
  /// under global_below_fraction of the visible edge points: the right pose of most 30 s Livox
  /// captures matches more (0.78-0.87) and skips it; each restart costs a fine-stage run, about
  /// 0.1-0.2 s there (open, which matches 0.74: 6.8 s end to end instead of 5.2 s).
  double global_rotation_deg = 1.5;
  int global_rounds = 2;
  double global_below_fraction = 0.75;
  /// A restart of the global step replaces the best pose only when it matches more points by this
  /// paired z (run_choice.hpp, pairedMatchZ); otherwise it is kept as a rival only.
  double global_min_z = 2.0;
  double ambiguity_rotation_deg = 0.3;     ///< starts/results closer than this (and the next) count as one pose
  double ambiguity_translation_cm = 3.0;
  double ambiguity_margin = 0.03;          ///< another pose within this matched fraction of the best: kAmbiguous ...
  /// ... unless its robust cost per residual is more than this many times the best's (an alias fits
  /// as many points, worse). Among poses within the margin, one whose cost per residual is this many
  /// times lower than the most-matched one's is chosen instead (run_choice.hpp). A huge value
  /// restores the matched-fraction-only rule.
  double ambiguity_cost_ratio = 1.5;
  int jackknife_groups = 4;                ///< leave-one-region-group-out re-solves for the verdict (0: off)
  double jackknife_cell_px = 160.0;        ///< size of the image regions dealt to the groups, pixels
  double independence_cell_px = 4.0;       ///< matches in one image cell share kappa-neighbours: counted once for the covariance
  void check() const;
};

/// One capture, prepared: its camera, its LiDAR edges, its image edges and its beam.
struct CalibrationView {
  std::string name;
  CameraModel camera;
  LidarEdges lidar_edges;
  ImageEdges image_edges;
  BeamModel beam;               ///< for the bias correction (options.beam.beam overrides it)
  double range_sigma_m = 0.02;  ///< the LiDAR's range noise (options.noise.range_sigma_m >= 0 overrides it)
};

/// Progress messages for a terminal; the library never prints.
using ProgressFn = std::function<void(const std::string&)>;

/// What the pictures and the coloured cloud need from a finished run (per view).
struct ViewDiagnostics {
  std::vector<MatchPoint> points;  ///< the used, bias-corrected points
  MatchResult matches;             ///< at the final pose
};

/// Runs the registration. Data problems a user must fix (no views, a camera that does not check)
/// throw mfcalib::Error; everything else ends in result.converged with its reason.
CalibrationResult calibrate(const std::vector<CalibrationView>& views, const Isometry3d& T_initial,
                            const CalibratorOptions& options, const ProgressFn& progress = {},
                            std::vector<ViewDiagnostics>* diagnostics = nullptr);

/// The effective options as JSON text; and back from YAML/JSON text (unknown keys throw mfcalib::Error).
std::string optionsToJson(const CalibratorOptions& options);

}  // namespace mfcalib::calib
