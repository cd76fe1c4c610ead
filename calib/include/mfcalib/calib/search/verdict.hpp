#pragma once
// The end of a search: residual statistics per edge type, the covariance from the final Hessian
// (Sec. III-D's maximum-likelihood problem), and the decision whether the estimate can be trusted.
// A false "converged" is the worst outcome a calibrator can have, so every bound here refuses.
#include <array>
#include <string>
#include <vector>

#include "mfcalib/calib/common/edge_type_stats.hpp"
#include "mfcalib/calib/common/failure_reason.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/registration/calibration_view.hpp"
#include "mfcalib/calib/registration/fine_stage.hpp"
#include "mfcalib/calib/search/edge_bias.hpp"
#include "mfcalib/calib/search/sigma_bounds.hpp"

namespace mfcalib::calib {

struct VerdictOptions {
  double max_sigma_rotation_deg = 0.1;
  double max_sigma_translation_cm = 1.0;
  /// A tier above max_sigma_translation_cm for a translation one capture barely observes. Nothing
  /// sets it by default: the single_sweep profile raises the bounds themselves instead, and leaves
  /// them at these defaults when a configuration sets this (search/sweep_profile.hpp).
  double weak_sigma_translation_cm = 0.0;
  double max_rms_residual_px = 3.0;
  /// A pose that explains under a quarter of the edges in view is not held by the data, whatever
  /// its 1-sigma: one sweep of road-a, judged with the single-sweep bounds, was accepted 3.7 deg /
  /// 24 cm off its reference at 17-20 % matched with a 1-sigma of 0.07 deg / 3 cm. Right poses
  /// match more (37-39 % where vegetation gives LiDAR edges the image does not resolve).
  double min_match_fraction = 0.25;
  double independence_cell_px = 4.0;
  /// The search around a pose near the bounds was cut off by them (its probes and other starts
  /// cross them and stop), so nothing checked that a better pose lies beyond (basin sweep: a
  /// corridor start 15 deg / 30 cm off was accepted 0.41 deg / 6.9 cm from the truth, 14.6 deg
  /// from the guess, with all four probes and two starts stopped at the bounds).
  double search_margin_fraction = 0.8;
  /// The systematic part of the uncertainty (edge_bias.hpp): added to the other covariances in the
  /// 1-sigma the result reports. The bounds above judge what the data determine (Hessian, jackknife
  /// and the refinement's shift): a shift every edge of a scene may share is no reason to call the
  /// data unable to hold the pose, it is a limit on how close the answer can be.
  EdgeBiasOptions edge_bias;
  /// The refinement with the held-back points moved the pose by d: count d d^T with the jackknife,
  /// as what the data's two subsets disagree by. A pose the held-back edges pull several of its
  /// 1-sigmas away is not one the data hold (development populations: three runs accepted 13-30 cm
  /// off whose refinement had moved them 0.25 deg or 3.4-4.8 cm, against a Hessian + jackknife
  /// 1-sigma of 0.03 deg / 0.2-0.5 cm; docs/calibrator.md).
  bool count_refine_shift = true;
  void check() const;
  SigmaBounds sigmaBounds() const { return {max_sigma_rotation_deg, max_sigma_translation_cm}; }
  template <class V>
  void visit(V& v) {
    v.option("max_sigma_rotation_deg", max_sigma_rotation_deg, "deg",
             "a pose direction whose 1-sigma exceeds this or max_sigma_translation_cm (scaled by both) is unconstrained");
    v.option("max_sigma_translation_cm", max_sigma_translation_cm, "cm", "(with max_sigma_rotation_deg)");
    v.option("weak_sigma_translation_cm", weak_sigma_translation_cm, "cm",
             "a direction over the bounds that is mostly translation under this 1-sigma is accepted as weakly determined (0: off)");
    v.option("max_rms_residual_px", max_rms_residual_px, "px", "a larger final RMS residual is a poor fit");
    v.option("min_match_fraction", min_match_fraction, "", "fewer of the visible used points matched at the end is a poor fit");
    v.option("independence_cell_px", independence_cell_px, "px",
             "matches in one image cell share their kappa neighbours: counted once for the covariance (0: every match)");
    v.option("search_margin_fraction", search_margin_fraction, "",
             "a result farther from the guess than this fraction of fine.max_jump_* is refused as diverged (1: off)");
    v.option("count_refine_shift", count_refine_shift, "",
             "add the held-back refinement's shift d as d d^T to the covariance the bounds judge (false: ignore it)");
    v.group("edge_bias", edge_bias, "systematic edge shifts: the part of the pose's uncertainty the Hessian cannot see");
  }
};

/// A pose direction the data determine less well than the bounds ask, accepted as weak
/// (VerdictOptions::weak_sigma_translation_cm).
struct WeakDirection {
  Eigen::Vector3d translation_direction = Eigen::Vector3d::UnitZ();  ///< unit, camera frame
  double sigma_translation_cm = 0.0;  ///< 1-sigma along it (Hessian + jackknife)
  double sigma_rotation_deg = 0.0;    ///< the rotation that moves with it (within the bound)
};

/// What the verdict judges: the chosen run at its final pose, on the points it was judged with.
struct VerdictInput {
  const std::vector<CalibrationView>& views;
  const std::vector<std::vector<MatchPoint>>& points;
  const FineOutcome& run;
  const Matrix6d& covariance_jackknife;  ///< zero when the jackknife did not run
  /// The held-back refinement's shift d (the pose before it boxminus after, the same tangent):
  /// counted as d d^T. Zero without a refinement.
  const Vector6d& refine_shift;
};

struct VerdictResult {
  std::array<EdgeTypeStats, kNumEdgeTypes> per_type{};  ///< matches, visible points, residuals (not the counts)
  std::size_t matches = 0;
  double match_fraction = 0.0;
  double residual_variance = 0.0;     ///< sum (z/sigma)^2 / (m - 6), the covariance's scale
  double covariance_inflation = 1.0;  ///< matches / independent image cells
  Matrix6d covariance = Matrix6d::Zero();
  Matrix6d covariance_edge_bias = Matrix6d::Zero();  ///< edge_bias.hpp, same tangent
  /// The 1-sigma a result reports (perAxisSigma of the Hessian's, the jackknife's, the refinement
  /// shift's and the edge-bias covariance).
  Eigen::Vector3d reported_sigma_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d reported_sigma_translation_cm = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_translation_cm = Eigen::Vector3d::Zero();
  double worst_direction_ratio = 0.0;
  Vector6d worst_direction = Vector6d::Zero();
  /// Unconstrained only because of the held-back refinement's shift (count_refine_shift): the
  /// data's two subsets disagree (the failure says so). The calibrator still searches once more
  /// with every point from the start: there the held-back edges may be the ones that hold the pose
  /// (a tuning street member whose primary edges ended 0.7 deg / 5 cm off, refined to the truth).
  bool subsets_disagree = false;
  std::vector<WeakDirection> weakly_determined;  ///< only when it converged with weak directions
  Failure failure;  ///< kNone: converged (why: the sentence that says how)
};

VerdictResult judge(const VerdictInput& input, const VerdictOptions& options, const SolverOptions& solver);

/// Square roots of a tangent covariance's diagonal: rotation about (deg) and tangent translation
/// along (cm) each camera axis.
void tangentSigma(const Matrix6d& covariance, Eigen::Vector3d* rotation_deg, Eigen::Vector3d* translation_cm);

/// 1-sigma per camera axis of the rotation (deg) and of t - t_true (cm) for a tangent covariance at
/// T. The tangent is a left perturbation (se3Exp(xi) T, Eq. 7): t' = t + rho + w x t for small xi,
/// so t - t_true = rho - [t]x w.
void perAxisSigma(const Matrix6d& covariance, const Isometry3d& T, Eigen::Vector3d* rotation_deg,
                  Eigen::Vector3d* translation_cm);

/// Covariance = s^2 (J^T W J)^-1 * inflation, via an eigen-decomposition (a null direction gives an
/// effectively infinite variance instead of a failed inverse).
Matrix6d covarianceFromHessian(const Matrix6d& JtJ, double scale);

}  // namespace mfcalib::calib
