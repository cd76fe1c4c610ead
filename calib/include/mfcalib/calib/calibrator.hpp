#pragma once
// The registration of MFCalib on prepared views: bias correction (Sec. III-C), coarse stage, then
// the search (search/search.hpp): rounds of matching (Sec. III-D-1) and Ceres optimisation
// (Sec. III-D-3) from several starts, the probe and global steps, the run choice and the verdict.
// Several captures of one rig are calibrated jointly: every view adds its residuals to one shared
// T_camera_lidar.
//
// CalibratorOptions holds every stage's options, each under its own key; every stage receives only
// its own (the search hands them out).
#include <array>
#include <string>
#include <vector>

#include "mfcalib/calib/calibration_result.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/common/progress.hpp"
#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/calib/registration/calibration_view.hpp"
#include "mfcalib/calib/registration/coarse_search.hpp"
#include "mfcalib/calib/registration/fine_stage.hpp"
#include "mfcalib/calib/registration/matcher.hpp"
#include "mfcalib/calib/registration/noise_model.hpp"
#include "mfcalib/calib/registration/solver.hpp"
#include "mfcalib/calib/search/global_step.hpp"
#include "mfcalib/calib/search/jackknife.hpp"
#include "mfcalib/calib/search/probe.hpp"
#include "mfcalib/calib/search/run_choice.hpp"
#include "mfcalib/calib/search/verdict.hpp"

namespace mfcalib::calib {

inline constexpr ChoiceNames<kNumEdgeTypes> kEdgeTypeNames{"depth_continuous|dc", "depth_discontinuous|dd",
                                                           "intensity|int"};

struct CalibratorOptions {
  BeamCorrectionOptions beam;
  NoiseModelOptions noise;
  MatcherOptions matcher;
  SolverOptions solver;
  CoarseOptions coarse;
  FineStageOptions fine;
  ProbeOptions probe;
  GlobalStepOptions global_step;
  RunChoiceOptions choice;
  VerdictOptions verdict;
  JackknifeOptions jackknife;
  /// Indexed by EdgeType.
  std::array<bool, kNumEdgeTypes> use_types{true, true, true};
  std::size_t max_points_per_type = 15000;
  std::size_t min_edge_points = 100;
  std::size_t min_image_edge_pixels = 200;
  int fine_starts = 3;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.flags("edge_types", use_types, kEdgeTypeNames, "edge types used for registration");
    v.option("max_points_per_type", max_points_per_type, "points", "per capture and edge type, evenly subsampled for matching and solving");
    v.option("min_edge_points", min_edge_points, "points", "fewer LiDAR edge points of the used types: too_few_edges");
    v.option("min_image_edge_pixels", min_image_edge_pixels, "pixels", "fewer image edge pixels in a capture: too_few_edges");
    v.option("fine_starts", fine_starts, "runs", "fine-stage runs from distinct starts: the coarse stage's best poses, then the guess");
    v.group("beam", beam, "the beam-divergence model that removes the inflation bias of depth-discontinuous edges (Sec. III-C)");
    v.group("noise", noise, "the noise model that weights each residual (Sec. III-D-2)");
    v.group("matcher", matcher, "kappa-nearest image-edge pixels and point-to-line pairs (Sec. III-D-1)");
    v.group("solver", solver, "Ceres on SE(3) (Sec. III-D-3)");
    v.group("coarse", coarse, "the coarse stage: rotation grid and pattern search on a distance-transform score");
    v.group("fine", fine, "one fine-stage run: match/solve rounds while the match distance shrinks");
    v.group("probe", probe, "the probe step: restarts along the best pose's weakest direction");
    v.group("global_step", global_step, "the global step: restarts from the best pose turned about each camera axis");
    v.group("choice", choice, "which run becomes the result, and which rival makes it ambiguous");
    v.group("verdict", verdict, "the bounds a result must meet to be reported as converged");
    v.group("jackknife", jackknife, "the region jackknife whose spread the verdict adds to the Hessian covariance");
  }
};

/// Runs the registration. Data problems a user must fix (no views, a camera whose size disagrees
/// with the image) throw mfcalib::Error; everything else ends in result.converged with its reason.
/// `diagnostics` (optional) receives the used points and final matches per view, for the pictures.
CalibrationResult calibrate(const std::vector<CalibrationView>& views, const Isometry3d& T_initial,
                            const CalibratorOptions& options, const ProgressFn& progress = {},
                            std::vector<ViewDiagnostics>* diagnostics = nullptr);

}  // namespace mfcalib::calib
