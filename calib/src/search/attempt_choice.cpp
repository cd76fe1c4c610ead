// The choice between the search from the guess and the widened one (attempt_choice.hpp).
#include "mfcalib/calib/search/attempt_choice.hpp"

#include <sstream>

#include "mfcalib/core/metrics.hpp"

namespace mfcalib::calib {

bool coarseAtTranslationCap(const CoarseResult& coarse, const Isometry3d& T_initial, double max_translation_m) {
  return translationErrorCm(coarse.T_camera_lidar, T_initial) >= 100.0 * max_translation_m - 0.5;
}

namespace {

// How a pose fits `points` at the final match distance: one round of the fine stage from it
// (match, solve), as the run choice measures a run (fitOf); unusable when it found too few matches.
PoseFit fitAtPose(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& points, const Isometry3d& T) {
  const CalibratorOptions& o = ctx.options;
  FineStageOptions one = o.fine;
  one.max_iterations = 1;
  one.initial_max_distance_px = o.fine.final_max_distance_px;
  const FineOutcome f = fineStage(ctx.views, points, ctx.cameras, T, ctx.T_initial, one, {o.matcher, o.solver, o.noise});
  PoseFit out;
  out.usable = f.failure == FailureReason::kNone || f.failure == FailureReason::kMaxIterations;
  out.usable = out.usable && !f.residuals.empty();
  out.fit = fitOf(f);
  return out;
}

// The run choice's preference (chooseRun): more of the visible points matched, or about as many
// with a clearly tighter fit.
bool clearlyBetter(const RunFit& a, const RunFit& b, const RunChoiceOptions& o) {
  if (a.match_fraction > b.match_fraction + o.ambiguity_margin) return true;
  return a.match_fraction >= b.match_fraction - o.ambiguity_margin &&
         a.cost_per_residual * o.ambiguity_cost_ratio < b.cost_per_residual;
}

std::string describe(const char* what, const AttemptComparison& c) {
  std::ostringstream s;
  s.precision(3);
  s << what << " (" << c.apart_deg << " deg / " << c.apart_cm << " cm apart; on every point "
    << 100.0 * c.first.fit.match_fraction << "% matched at robust cost per residual " << c.first.fit.cost_per_residual
    << " from the guess's search, " << 100.0 * c.second.fit.match_fraction << "% at " << c.second.fit.cost_per_residual
    << " from the widened one)";
  return s.str();
}

}  // namespace

AttemptPick pickAttempt(const PoseFit& first, const PoseFit& second, bool second_ok, double apart_deg, double apart_cm,
                        const RunChoiceOptions& o) {
  if (apart_deg < o.ambiguity_rotation_deg && apart_cm < o.ambiguity_translation_cm) return AttemptPick::kFirst;  // they agree
  if (!first.usable || !second.usable) return AttemptPick::kFirst;  // the other pose explains too little to rival
  const RunFit& a = first.fit;
  const RunFit& b = second.fit;
  if (!second_ok) return fitsAboutAsWell(b, a, o) ? AttemptPick::kAmbiguous : AttemptPick::kFirst;
  if (clearlyBetter(b, a, o)) return AttemptPick::kSecond;
  return clearlyBetter(a, b, o) ? AttemptPick::kFirst : AttemptPick::kAmbiguous;
}

AttemptComparison compareAttempts(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& points,
                                  const SearchOutcome& first, const SearchOutcome& second, bool second_ok) {
  const RunChoiceOptions& o = ctx.options.choice;
  AttemptComparison c;
  c.apart_deg = rotationErrorDeg(first.run.T, second.run.T);
  c.apart_cm = translationErrorCm(first.run.T, second.run.T);
  if (c.apart_deg >= o.ambiguity_rotation_deg || c.apart_cm >= o.ambiguity_translation_cm) {
    c.first = fitAtPose(ctx, points, first.run.T);
    c.second = fitAtPose(ctx, points, second.run.T);
  }
  c.pick = pickAttempt(c.first, c.second, second_ok, c.apart_deg, c.apart_cm, o);
  if (c.pick == AttemptPick::kSecond)
    c.why = describe("the widened search found a pose that fits better than the search from the guess", c);
  if (c.pick == AttemptPick::kAmbiguous)
    c.why = describe(second_ok ? "the search from the guess and the widened one end at poses that fit about equally well"
                               : "the widened search ends at another pose that fits about as well",
                     c);
  return c;
}

}  // namespace mfcalib::calib
