#pragma once
// The choice between the search from the guess and the search with the coarse stage widened, when
// both ran. A search is local beyond its coarse stage: its fine stage settles in the basin it
// starts in, and its verdict judges that basin alone, so a wrong basin that fits worse than the
// truth can pass it when the truth was never reached. Two searches over different regions are
// compared on the same points: the better fit wins, and two distinct poses that fit about as well
// are what the ambiguity rule (run_choice.hpp) calls ambiguous.
//
// Why the widened search also runs after an accepted search whose coarse stage stopped at its
// translation cap (coarse.widen_when_capped): that coarse stage was cut off by its own region, as a
// fine stage at the divergence bounds is (verdict.search_margin_fraction). On tuning seeds 41-140
// from 10 deg / 30 cm, 61 of 88 Livox coarse stages stopped there (none from 5 deg / 10 cm); a
// beam Horizon start accepted so 6.2 deg / 52 cm off at 44 % matched is replaced by the widened
// search's truth at 58 % (docs/calibrator.md, "A second, wider try"; docs/validation.md).
#include <string>
#include <vector>

#include "mfcalib/calib/registration/coarse_search.hpp"
#include "mfcalib/calib/search/run_choice.hpp"
#include "mfcalib/calib/search/search.hpp"

namespace mfcalib::calib {

/// The coarse stage's pose lies within half a centimetre of its translation cap from the guess.
bool coarseAtTranslationCap(const CoarseResult& coarse, const Isometry3d& T_initial, double max_translation_m);

/// How a search's result fits every point at the final match distance (one round of the fine
/// stage from it): its matched fraction and robust cost per residual (run_choice.hpp's RunFit).
/// `usable` is false when the round found too few matches.
struct PoseFit {
  bool usable = false;
  RunFit fit;
};

enum class AttemptPick { kFirst, kSecond, kAmbiguous };

struct AttemptComparison {
  AttemptPick pick = AttemptPick::kFirst;
  PoseFit first, second;  ///< each search's result on the same points
  double apart_deg = 0.0, apart_cm = 0.0;
  std::string why;  ///< for kSecond (a warning) and kAmbiguous (the refusal)
};

/// The decision alone, from the two fits on the same points (`apart_*`: how far the poses lie
/// apart; the first search passed its verdict, `second_ok`: whether the widened one did). The
/// first stands when the two agree (within choice.ambiguity_*), when the second pose explains too
/// little to fit, or when the first fits clearly better (more matched, or about as many at a
/// clearly lower cost per residual, as the run choice prefers). The second is taken when it passed
/// and fits clearly better. Ambiguous: both passed and neither fits clearly better, or the second
/// did not pass and fits about as well or better (a rival, as a refused run is in run_choice.hpp).
AttemptPick pickAttempt(const PoseFit& first, const PoseFit& second, bool second_ok, double apart_deg, double apart_cm,
                        const RunChoiceOptions& choice);

/// Compares the accepted search from the guess with the widened one on `points` (every point).
AttemptComparison compareAttempts(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& points,
                                  const SearchOutcome& first, const SearchOutcome& second, bool second_ok);

}  // namespace mfcalib::calib
