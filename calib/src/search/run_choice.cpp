// The choice among fine-stage runs (see run_choice.hpp).
#include "mfcalib/calib/search/run_choice.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"

namespace mfcalib::calib {

void RunChoiceOptions::check() const {
  if (!(ambiguity_rotation_deg > 0.0) || !(ambiguity_translation_cm > 0.0) || !(ambiguity_margin >= 0.0))
    throw Error("choice: ambiguity thresholds must be > 0 (margin >= 0)");
  if (!(ambiguity_cost_ratio >= 1.0)) throw Error("choice: ambiguity_cost_ratio must be >= 1");
}

double costPerResidual(const FineOutcome& f) {
  return f.residuals.empty() ? std::numeric_limits<double>::infinity()
                             : f.final_cost / static_cast<double>(f.residuals.size());
}

RunFit fitOf(const FineOutcome& f) { return {f.match_fraction, costPerResidual(f)}; }

bool fitsAboutAsWell(const RunFit& fit, const RunFit& ref, const RunChoiceOptions& o) {
  return fit.match_fraction >= ref.match_fraction - o.ambiguity_margin &&
         fit.cost_per_residual <= o.ambiguity_cost_ratio * ref.cost_per_residual;
}

std::size_t mostMatched(const std::vector<FineOutcome>& runs) {
  std::size_t best = runs.size();
  for (std::size_t k = 0; k < runs.size(); ++k)
    if (runs[k].failure == FailureReason::kNone && !runs[k].rival_only &&
        (best == runs.size() || runs[k].match_fraction > runs[best].match_fraction))
      best = k;
  return best;
}

double pairedMatchZ(const FineOutcome& a, const FineOutcome& b) {
  std::size_t only_a = 0, only_b = 0;
  const std::size_t views = std::min(a.matches.size(), b.matches.size());
  for (std::size_t v = 0; v < views; ++v) {
    std::vector<int> pa, pb;
    for (const auto& m : a.matches[v].matches) pa.push_back(m.point);
    for (const auto& m : b.matches[v].matches) pb.push_back(m.point);
    std::sort(pa.begin(), pa.end());
    std::sort(pb.begin(), pb.end());
    pa.erase(std::unique(pa.begin(), pa.end()), pa.end());
    pb.erase(std::unique(pb.begin(), pb.end()), pb.end());
    std::vector<int> d;
    std::set_difference(pa.begin(), pa.end(), pb.begin(), pb.end(), std::back_inserter(d));
    only_a += d.size();
    d.clear();
    std::set_difference(pb.begin(), pb.end(), pa.begin(), pa.end(), std::back_inserter(d));
    only_b += d.size();
  }
  if (only_a + only_b == 0) return 0.0;
  return (static_cast<double>(only_b) - static_cast<double>(only_a)) / std::sqrt(static_cast<double>(only_a + only_b));
}

RunChoice chooseRun(const std::vector<FineOutcome>& runs, const RunChoiceOptions& o) {
  RunChoice c;
  const std::size_t m = mostMatched(runs);
  c.any_ok = m < runs.size();
  if (!c.any_ok) return c;
  c.best = m;
  const double most = runs[c.best].match_fraction;
  for (std::size_t k = 0; k < runs.size(); ++k)
    if (runs[k].failure == FailureReason::kNone && !runs[k].rival_only && runs[k].settled() &&
        runs[k].match_fraction >= most - o.ambiguity_margin &&
        costPerResidual(runs[k]) * o.ambiguity_cost_ratio < costPerResidual(runs[c.best]))
      c.best = k;
  c.ambiguity = rivalMessage(runs, c.best, o);
  return c;
}

std::string rivalMessage(const std::vector<FineOutcome>& runs, std::size_t best, const RunChoiceOptions& o,
                         const RunFit* fit) {
  if (best >= runs.size()) return "";
  const FineOutcome& fo = runs[best];
  const RunFit ref = fit ? *fit : fitOf(fo);
  // A rival need not have settled: a run stopped by fine.max_iterations, or still cycling, at a
  // distinct pose that fits about as well is a pose the data cannot tell from the result, as
  // equallyGoodSpread reports it (with settled rivals only, one road-b start, single-sweep
  // profile, said "converged" 0.62 deg / 22.8 cm off the reference while unsettled runs that fit
  // as well lay 11.7 cm from it).
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (k == best || runs[k].failure != FailureReason::kNone) continue;
    const double dr = rotationErrorDeg(runs[k].T, fo.T), dt = translationErrorCm(runs[k].T, fo.T);
    if ((dr >= o.ambiguity_rotation_deg || dt >= o.ambiguity_translation_cm) && fitsAboutAsWell(fitOf(runs[k]), ref, o)) {
      std::ostringstream s;
      s.precision(3);
      s << "two alignments fit about equally well: " << 100.0 * ref.match_fraction << "% and " << 100.0 * runs[k].match_fraction
        << "% of the visible edge points matched, " << dr << " deg / " << dt << " cm apart, robust cost per residual "
        << ref.cost_per_residual << " and " << costPerResidual(runs[k]);
      return s.str();
    }
  }
  return "";
}

RivalSpread equallyGoodSpread(const std::vector<FineOutcome>& runs, std::size_t best, const RunChoiceOptions& o,
                              const RunFit* fit) {
  RivalSpread s;
  if (best >= runs.size()) return s;
  const FineOutcome& fo = runs[best];
  const RunFit ref = fit ? *fit : fitOf(fo);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (k == best || runs[k].failure != FailureReason::kNone || !fitsAboutAsWell(fitOf(runs[k]), ref, o)) continue;
    ++s.runs;
    s.rotation_deg = std::max(s.rotation_deg, rotationErrorDeg(runs[k].T, fo.T));
    // T_camera_lidar's translation is in the camera frame: its difference is per camera axis.
    s.translation_cm = s.translation_cm.cwiseMax(100.0 * (runs[k].T.translation() - fo.T.translation()).cwiseAbs());
  }
  return s;
}

}  // namespace mfcalib::calib
