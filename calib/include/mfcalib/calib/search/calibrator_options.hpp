#pragma once
// The registration's options: every stage's, each under its own key. Every stage receives only its
// own; the search (search.hpp) hands them out. The keys a configuration file uses are these groups
// at its top level (io/config.hpp).
#include <array>
#include <cstddef>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/registration/beam_correction.hpp"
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

}  // namespace mfcalib::calib
