#pragma once
// Progress of a calibration run, as events. The stages report what happened as data; they never
// format text. io/progress_text.hpp turns an event into the line the CLI prints, and the validation
// suite's trial logs use the same words, so wording lives in one place and tests can assert on the
// numbers. The library never prints.
#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <variant>

namespace mfcalib::calib {

namespace progress {

/// Matched fraction of a run, all types and per edge type (depth-continuous, -discontinuous, intensity).
struct MatchFractions {
  double all = 0.0;
  std::array<double, 3> per_type{};
};

/// The verdict profile a run uses (search/sweep_profile.hpp), chosen from its captures or forced.
struct VerdictProfileChosen {
  std::string profile;  ///< "accumulated" or "single_sweep"
  bool automatic = true;
  std::string reason;
};
struct CaptureStarted {
  std::string capture;
};
struct LidarEdgesFound {
  std::size_t total = 0;
  std::array<std::size_t, 3> per_type{};
  std::size_t cloud_points = 0;
  double seconds = 0.0;
};
struct LidarImageBuilt {
  std::string grid;  ///< "spherical" or "ring"
  int width = 0, height = 0;
  bool rings_estimated = false;
  bool compensation = false;  ///< the ground's incidence compensation was asked for
  bool ground_found = false;
  double ground_inlier_fraction = 0.0;
};
struct PlanePairsJudged {
  std::size_t pairs = 0, curved = 0, edge_on = 0;
  double min_width_m = 0.0, min_apparent_width_deg = 0.0;
  std::size_t unrefitted = 0;  ///< pairs whose planes could not be refitted away from their line
  bool unrefitted_dropped = false;
};
struct ImageEdgesFound {
  std::size_t pixels = 0;
  std::size_t components = 0, kept_components = 0;
  double noise_sigma = 0.0, canny_low = 0.0, canny_high = 0.0;
  double seconds = 0.0;
};
struct PointsSelected {
  std::size_t used = 0;
  std::array<std::size_t, 3> per_type{};
  bool beam_correction = false;
};
struct CoarseFinished {
  double initial_score_px = 0.0, final_score_px = 0.0;
  int evaluations = 0;
  std::size_t points = 0;
  double moved_deg = 0.0, moved_cm = 0.0;  ///< from the initial guess
};
/// One match/solve round of a narrated fine-stage run (`run`: "", "start 1", "refine").
struct RoundFinished {
  std::string run;
  int round = 0;
  std::size_t matches = 0;
  double max_distance_px = 0.0, initial_cost = 0.0, final_cost = 0.0;
  double moved_deg = 0.0, moved_cm = 0.0;  ///< this round's pose change
};
/// A fine-stage run ended. `kind`: a start of the search, a probe along the weakest direction, or a
/// rotation hypothesis of the global step.
struct RunFinished {
  enum class Kind { kStart, kProbe, kHypothesis };
  Kind kind = Kind::kStart;
  int index = 0;     ///< 1-based within its kind
  int round = 0;     ///< global-step round (hypotheses)
  char axis = 'x';   ///< camera axis the hypothesis turned about
  double start_offset_deg = 0.0, start_offset_cm = 0.0;  ///< the start's distance from the pose it was made around
  bool failed = false;
  std::string failure;  ///< the run's failure sentence when it failed
  int rounds = 0;
  MatchFractions matched;
  double end_offset_deg = 0.0, end_offset_cm = 0.0;  ///< hypotheses: where the run ended, from that pose
  double paired_z = 0.0;  ///< hypotheses that did not fail: paired z against that pose
  bool better = false;    ///< hypotheses: significantly better (a candidate for the result)
};
struct RefineStarted {
  std::size_t held_back = 0;
};
struct RefineKept {
  std::string failure;  ///< why the refined run failed: the pose without the held-back edges stands
};
/// The search without the held-back edges failed (`failure`: the failure's name): searching again
/// with them.
struct SearchRepeated {
  std::size_t held_back = 0;
  std::string failure;
};
/// The search with them failed too: the first search's result stands.
struct SecondSearchFailed {
  std::string why;
};
/// The search was refused (`reason`: the failure's name), or accepted with its coarse stage at
/// its translation cap (`accepted`; `reason` says so): once more with the coarse stage widened.
struct WideSearchStarted {
  std::string reason;
  double rotation_range_deg = 0.0, max_translation_m = 0.0;
  bool accepted = false;
};
/// Both searches passed and the widened one does not fit clearly better: the first result stands.
/// How far apart the two poses lie and how much of every point each matches (one fine-stage round
/// from each at the final match distance, search/attempt_choice.hpp).
struct WideSearchCompared {
  double apart_deg = 0.0, apart_cm = 0.0;
  bool fitted = false;  ///< false: the poses agree (within choice.ambiguity_*), nothing was refitted
  double first_fraction = 0.0, second_fraction = 0.0;
};
/// The widened search was refused (`why`): the first result stands (accepted or refused).
struct WideSearchFailed {
  std::string why;
  bool first_accepted = false;
};

}  // namespace progress

using ProgressEvent =
    std::variant<progress::VerdictProfileChosen, progress::CaptureStarted, progress::LidarEdgesFound, progress::LidarImageBuilt, progress::PlanePairsJudged,
                 progress::ImageEdgesFound, progress::PointsSelected, progress::CoarseFinished, progress::RoundFinished,
                 progress::RunFinished, progress::RefineStarted, progress::RefineKept, progress::SearchRepeated,
                 progress::SecondSearchFailed, progress::WideSearchStarted, progress::WideSearchCompared,
                 progress::WideSearchFailed>;

/// Receives the events of a run (may be empty: nobody listens).
using ProgressFn = std::function<void(const ProgressEvent&)>;

inline void report(const ProgressFn& progress, const ProgressEvent& event) {
  if (progress) progress(event);
}

}  // namespace mfcalib::calib
