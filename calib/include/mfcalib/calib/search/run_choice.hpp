#pragma once
// Which fine-stage run becomes the result, and whether another one makes the scene ambiguous
// (search.hpp runs the fine stage from several starts and probes).
//
// The run that explains the most visible edges wins, unless another settled run explains about as
// many (within ambiguity_margin) with a clearly tighter fit: an alias (paint stripes one period
// off, a facade's next window) matches as many points, with larger residuals. Measured on the open
// scene with the ground compensation on: robust cost per residual 0.47 at an alias 0.55 deg / 4.6 cm
// off against 0.235 at the truth, matched fractions 0.735 and 0.738. Another distinct run, settled
// or not, within the margin whose cost per residual is within ambiguity_cost_ratio of the winner's
// makes the result ambiguous.
#include <cstddef>
#include <string>
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/registration/fine_stage.hpp"

namespace mfcalib::calib {

struct RunChoiceOptions {
  double ambiguity_rotation_deg = 0.3;
  double ambiguity_translation_cm = 3.0;
  double ambiguity_margin = 0.03;
  /// An alias fits as many points, worse. A huge value restores the matched-fraction-only rule.
  double ambiguity_cost_ratio = 1.5;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("ambiguity_rotation_deg", ambiguity_rotation_deg, "deg",
             "starts and results closer than this and ambiguity_translation_cm count as one pose");
    v.option("ambiguity_translation_cm", ambiguity_translation_cm, "cm", "(with ambiguity_rotation_deg)");
    v.option("ambiguity_margin", ambiguity_margin, "",
             "another pose within this matched fraction of the best's, fitting about as well, makes the run ambiguous");
    v.option("ambiguity_cost_ratio", ambiguity_cost_ratio, "",
             "... unless its robust cost per residual is this many times the best's; a pose this much tighter is chosen instead");
  }
};

struct RunChoice {
  std::size_t best = 0;   ///< index of the chosen run (the first when none finished without a failure)
  bool any_ok = false;    ///< some run finished without a hard failure
  std::string ambiguity;  ///< non-empty: the message naming the rival run
};

/// The run without a hard failure that matched the largest fraction (runs.size() when none); runs
/// marked rival_only are not candidates.
std::size_t mostMatched(const std::vector<FineOutcome>& runs);

/// How much more `b` matches than `a`, on the same points (McNemar's paired statistic): with
/// n_a the points matched at a only and n_b at b only, (n_b - n_a) / sqrt(n_a + n_b), 0 when both
/// match the same points. On a sweep with a few hundred points in view, matched fractions of 0.64
/// and 0.67 are within noise (a roll alias of a simulated street matched more than the pose 1.1 deg
/// from it, near the truth), while a corridor alias at 0.69 against 0.85 is far beyond it.
double pairedMatchZ(const FineOutcome& a, const FineOutcome& b);

/// Robust cost per residual of a run's last round (infinity without residuals).
double costPerResidual(const FineOutcome& f);

/// How well a run fits, the two numbers the ambiguity rule compares.
struct RunFit {
  double match_fraction = 0.0;
  double cost_per_residual = 0.0;
};
RunFit fitOf(const FineOutcome& f);
/// The ambiguity rule's "about as well": `fit`'s matched fraction within ambiguity_margin of
/// `ref`'s and its robust cost per residual within ambiguity_cost_ratio of it.
bool fitsAboutAsWell(const RunFit& fit, const RunFit& ref, const RunChoiceOptions& o);

RunChoice chooseRun(const std::vector<FineOutcome>& runs, const RunChoiceOptions& o);

/// The ambiguity rule on its own: the message naming the first run without a hard failure, settled
/// or not, that fits about as well as `best` (matched fraction within ambiguity_margin, robust cost
/// per residual within ambiguity_cost_ratio) at least ambiguity_rotation_deg or
/// ambiguity_translation_cm from it; empty when there is none. chooseRun applies it to the chosen
/// run, and the search again once the refinement with the held-back points has moved that run
/// (search.cpp): the distances from the refined pose, the fit compared with `fit`, the chosen
/// run's before the refinement, which the other runs' fits share their points with (nullptr:
/// runs[best]'s own).
std::string rivalMessage(const std::vector<FineOutcome>& runs, std::size_t best, const RunChoiceOptions& o,
                         const RunFit* fit = nullptr);

/// How far the other runs that fit about as well as `best` lie from it: no hard failure, settled or
/// not, matched fraction within ambiguity_margin of the best's and robust cost per residual within
/// ambiguity_cost_ratio of it. They are poses the data cannot tell from the result, so their spread
/// is a floor on its uncertainty that the Hessian, which trusts the last round's matches, does not
/// show. On road-b (one sweep) such runs lie up to 25 cm away along the camera's y axis, where the
/// Hessian claims 1.3 cm.
struct RivalSpread {
  int runs = 0;                                                   ///< how many fit about as well
  double rotation_deg = 0.0;                                      ///< the largest rotation from the best
  Eigen::Vector3d translation_cm = Eigen::Vector3d::Zero();       ///< largest |difference| per camera axis
};
/// `fit`: what "about as well" compares with, as for rivalMessage (nullptr: runs[best]'s own fit).
RivalSpread equallyGoodSpread(const std::vector<FineOutcome>& runs, std::size_t best, const RunChoiceOptions& o,
                              const RunFit* fit = nullptr);

}  // namespace mfcalib::calib
