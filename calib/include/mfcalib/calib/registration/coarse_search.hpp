#pragma once
// The coarse stage: brings an initial guess several degrees off into the fine stage's basin. The
// score of a pose is the mean, over (a deterministic subsample of) the projected LiDAR edge points, of
// the image edges' distance transform truncated at tau pixels (points off the image count tau), so it
// is robust to unmatched points and does not reward pushing points out of view. A rotation grid around
// the guess picks the best poses; a 6-DoF pattern search (rotation and translation steps, halved when
// no neighbour improves, with tau shrinking alongside) polishes them briefly, they are re-ranked at the
// final truncation, and the best few are polished to the end; the best pose wins.
#include <cstddef>
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/image_edges/image_edges.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

struct CoarseOptions {
  bool enabled = true;
  double rotation_range_deg = 6.0;
  double rotation_step_deg = 2.0;
  int starts = 4;
  /// At most `starts` switches the screening off.
  int screen_starts = 12;
  double screen_rotation_step_deg = 0.25;
  /// Steps along the rotation-translation valley, not across it: a lateral translation step turns
  /// the camera so the points at the median depth keep their image.
  bool parallax_steps = true;
  /// Points the search cannot bring into the image (outside the field of view widened by the
  /// rotation range and 5 degrees, at the guess) would only add tau to every score.
  bool view_cone_only = true;
  double translation_step_m = 0.04;
  /// A CAD or tape-measure guess is good to ~10 cm, while along a corridor the edge score is nearly
  /// flat in translation and would otherwise wander half a metre (measured).
  double max_translation_m = 0.2;
  double min_rotation_step_deg = 0.05;
  double tau_px = 40.0;
  double min_tau_px = 8.0;
  bool direction_check = true;
  std::size_t max_points = 4000;
  int max_evaluations = 20000;
  /// On sparse or cluttered scenes a flat score would otherwise move a good guess by noise.
  double min_improvement = 0.05;
  /// A guess 10 deg / 30 cm off lies beyond the grid and the translation cap: when the search is
  /// refused, it runs once more with the coarse stage widened to these (0: no second try). Widened
  /// always, wrong basins won from 5 deg / 10 cm starts (docs/validation.md); as a second try it
  /// changes only runs that were refused.
  double fallback_rotation_range_deg = 12.0;
  double fallback_max_translation_m = 0.4;
  /// Also run the widened search after an accepted one whose coarse stage stopped at its
  /// translation cap (its region cut it off), and keep the better fit of the two, or refuse as
  /// ambiguous when they fit about as well (search/attempt_choice.hpp). Starts 5 deg / 10 cm off
  /// never reach the cap on the populations measured, so they are unaffected.
  bool widen_when_capped = true;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("enabled", enabled, "", "run the coarse stage (false: the fine stage starts at the initial guess)");
    v.option("rotation_range_deg", rotation_range_deg, "deg", "half-width of the rotation grid about each axis");
    v.option("rotation_step_deg", rotation_step_deg, "deg", "step of the rotation grid");
    v.option("starts", starts, "poses", "best grid poses refined to the end by the pattern search");
    v.option("screen_starts", screen_starts, "poses",
             "grid poses polished briefly and re-ranked at min_tau_px before the best `starts` are refined");
    v.option("screen_rotation_step_deg", screen_rotation_step_deg, "deg", "rotation step at which the screening polish stops");
    v.option("parallax_steps", parallax_steps, "", "lateral translation steps turn the camera to keep the median-depth points in place");
    v.option("view_cone_only", view_cone_only, "", "score only the points the search can bring into the image");
    v.option("translation_step_m", translation_step_m, "m", "first translation step of the pattern search");
    v.option("max_translation_m", max_translation_m, "m", "the search never moves the translation farther than this from the guess");
    v.option("min_rotation_step_deg", min_rotation_step_deg, "deg", "the pattern search stops below this rotation step");
    v.option("tau_px", tau_px, "px", "initial truncation of the distance-transform score");
    v.option("min_tau_px", min_tau_px, "px", "truncation reached when the steps are smallest");
    v.option("direction_check", direction_check, "",
             "a point scores only near image edges running its way (within matcher.max_angle_deg)");
    v.option("max_points", max_points, "points", "LiDAR edge points used for the score (evenly subsampled)");
    v.option("max_evaluations", max_evaluations, "evaluations", "hard budget on score evaluations");
    v.option("min_improvement", min_improvement, "", "leave the initial guess only for a score at least this much (relative) better");
    v.option("fallback_rotation_range_deg", fallback_rotation_range_deg, "deg",
             "a refused search runs once more with the rotation grid this wide (0: no second try)");
    v.option("fallback_max_translation_m", fallback_max_translation_m, "m", "and the translation cap this far");
    v.option("widen_when_capped", widen_when_capped, "",
             "also run the widened search when an accepted search's coarse stage stopped at max_translation_m, and keep the better fit");
  }
};

/// One view of the scene for the score: the points (bias-corrected, LiDAR frame) and what they project onto.
struct CoarseView {
  const std::vector<Eigen::Vector3d>* points = nullptr;
  /// Unit 3D edge tangents aligned with `points` (zero: unknown), or nullptr. With them and the image
  /// edges' normals, a point only scores near an image edge that runs its way (within
  /// max_angle_deg): in clutter (trees, fences, textured ground) some edge is near any projection,
  /// and without the test a sparse sweep scores better at a wrong rotation than at the right one.
  const std::vector<Eigen::Vector3d>* directions = nullptr;
  double max_angle_deg = 0.0;  ///< 0: no direction test
  const CameraModel* camera = nullptr;
  const ImageEdges* edges = nullptr;
};

struct CoarseResult {
  Isometry3d T_camera_lidar = Isometry3d::Identity();
  double initial_score = 0.0;  ///< mean truncated distance at the initial guess (min_tau_px truncation), px
  double final_score = 0.0;    ///< same at the result, px
  std::size_t points_used = 0;
  std::size_t visible_initial = 0;  ///< of those, projecting into the image at the initial guess
  /// Every refined start, best score first (T_camera_lidar is the first unless the guess won): the
  /// fine stage tries more than one basin when the score cannot tell them apart.
  std::vector<Isometry3d> candidates;
  int evaluations = 0;
  double time_ms = 0.0;
};

/// Mean truncated distance (px) of the views' points at T; also counts the points in the image.
double alignmentScore(const std::vector<CoarseView>& views, const Isometry3d& T, double tau_px,
                      std::size_t* visible = nullptr);

CoarseResult coarseSearch(const std::vector<CoarseView>& views, const Isometry3d& T0, const CoarseOptions& options);

}  // namespace mfcalib::calib
