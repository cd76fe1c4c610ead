// One search for the pose: fine starts, probes, run choice, refinement, verdict (see search.hpp).
#include "mfcalib/calib/search/search.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "mfcalib/calib/registration/fine_stage.hpp"
#include "mfcalib/calib/search/jackknife.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/calib/search/probe.hpp"
#include "mfcalib/calib/search/run_choice.hpp"
#include "common/timing.hpp"
#include "mfcalib/calib/search/verdict.hpp"

namespace mfcalib::calib {

std::pair<FailureReason, std::string> searchPose(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& pts,
                                                 const std::vector<std::vector<MatchPoint>>* refine_with,
                                                 CalibrationResult& r) {
  const std::vector<CalibrationView>& views = ctx.views;
  const std::vector<CameraModel>& cameras = ctx.cameras;
  const Isometry3d& T_initial = ctx.T_initial;
  const CalibratorOptions& o = ctx.options;
  const std::size_t held_back = ctx.held_back;
  auto say = [&](const std::string& m) { if (ctx.say) ctx.say(m); };
  // One line for a run that is not narrated round by round: why it stopped, or how it ended.
  const auto summary = [](const FineOutcome& f) {
    return f.failure != FailureReason::kNone ? f.reason
                                             : std::to_string(f.iterations) + " rounds, " + describeMatchFraction(f.matches);
  };
  std::chrono::steady_clock::time_point t;
  // Fine stage (Sec. III-D) from several starts: the coarse stage's best poses and the guess. The
  // edge score can rank a wrong basin first (a corridor's repeated parallel edges, a facade's
  // windows); the fine stage's matched fraction tells them apart much better (measured: 0.70-0.95 at
  // the right pose, 0.45-0.73 at wrong ones), and two different poses that explain about as many
  // edges mean the scene itself is ambiguous.
  std::vector<Isometry3d> starts{r.T_coarse};
  auto distinct = [&](const Isometry3d& T) {
    for (const auto& S : starts)
      if (rotationErrorDeg(T, S) < o.ambiguity_rotation_deg && translationErrorCm(T, S) < o.ambiguity_translation_cm) return false;
    return true;
  };
  for (const auto& c : r.coarse.candidates)
    if (static_cast<int>(starts.size()) < o.fine_starts && distinct(c)) starts.push_back(c);
  if (static_cast<int>(starts.size()) < o.fine_starts && distinct(T_initial)) starts.push_back(T_initial);
  std::vector<FineOutcome> runs;
  double match_s = 0.0, solve_s = 0.0;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::string prefix = starts.size() > 1 ? "start " + std::to_string(k + 1) + ": " : "";
    // Rounds are narrated for the coarse stage's start only; the other starts get one summary line.
    runs.push_back(fineStage(views, pts, cameras, starts[k], T_initial, o,
                             k == 0 ? ProgressFn([&](const std::string& m) { say(prefix + m); }) : ProgressFn()));
    match_s += runs.back().match_s;
    solve_s += runs.back().solve_s;
    if (starts.size() > 1) {
      std::ostringstream s;
      s.precision(3);
      s << prefix << summary(runs.back());
      say(s.str());
    }
  }
  // The probe step: restarts from the best pose moved both ways along its weakest direction.
  {
    const std::size_t first_best = mostMatched(runs);
    if (first_best < runs.size()) {
      const std::vector<Isometry3d> probes = probeStarts(runs[first_best], cameras, o);
      for (std::size_t k = 0; k < probes.size(); ++k) {
        runs.push_back(fineStage(views, pts, cameras, probes[k], T_initial, o, ProgressFn()));
        match_s += runs.back().match_s;
        solve_s += runs.back().solve_s;
        std::ostringstream s;
        s.precision(3);
        s << "probe " << (k + 1) << " (" << rotationErrorDeg(probes[k], runs[first_best].T) << " deg / "
          << translationErrorCm(probes[k], runs[first_best].T) << " cm off the best): "
          << summary(runs.back());
        say(s.str());
      }
    }
  }
  // The global step (probe.hpp): restarts from the best pose turned about each camera axis, again
  // from a better pose when one turns up. A restart becomes a candidate for the result only when it
  // matches significantly more than that pose (pairedMatchZ); the others stay as rivals.
  for (int round = 0; round < o.global_rounds; ++round) {
    const std::size_t centre = mostMatched(runs);
    if (centre >= runs.size() || runs[centre].match_fraction >= o.global_below_fraction) break;
    const Isometry3d T_centre = runs[centre].T;
    const std::vector<Isometry3d> hyps = rotationHypotheses(T_centre, o);
    bool better = false;
    for (std::size_t k = 0; k < hyps.size(); ++k) {
      runs.push_back(fineStage(views, pts, cameras, hyps[k], T_initial, o, ProgressFn()));
      FineOutcome& h = runs.back();
      match_s += h.match_s;
      solve_s += h.solve_s;
      const double z = h.failure == FailureReason::kNone ? pairedMatchZ(runs[centre], h) : 0.0;
      h.rival_only = !(z >= o.global_min_z);
      better = better || !h.rival_only;
      std::ostringstream s;
      s.precision(3);
      s << "hypothesis " << round + 1 << "." << (k + 1) << " (" << rotationErrorDeg(hyps[k], T_centre)
        << " deg about camera " << "xyz"[(k / 2) % 3] << "): " << summary(h) << ", ends "
        << rotationErrorDeg(h.T, T_centre) << " deg / " << translationErrorCm(h.T, T_centre) << " cm off the best";
      if (h.failure == FailureReason::kNone) s << ", paired z " << z << (h.rival_only ? "" : " (better)");
      say(s.str());
    }
    if (!better) break;  // nothing significantly better: the neighbourhood is searched
  }
  // The run that explains the most visible edges, or about as many with a clearly tighter fit
  // (run_choice.hpp); the first one when all stopped early.
  const RunChoice choice = chooseRun(runs, o);
  const std::size_t best = choice.best;
  const std::vector<std::vector<MatchPoint>>* judged = &pts;
  if (refine_with && runs[best].failure == FailureReason::kNone && runs[best].settled()) {
    // The refinement with the held-back points, from the chosen pose at the final match distance.
    CalibratorOptions o_refine = o;
    o_refine.initial_max_distance_px = o.final_max_distance_px;
    say("refining with the " + std::to_string(held_back) + " intensity edges the ground compensation revealed");
    FineOutcome refined = fineStage(views, *refine_with, cameras, runs[best].T, T_initial, o_refine,
                                    [&](const std::string& m) { say("refine: " + m); });
    match_s += refined.match_s;
    solve_s += refined.solve_s;
    if (refined.failure == FailureReason::kNone) {
      refined.start = runs[best].start;
      refined.iterations += runs[best].iterations;
      refined.solver_iterations += runs[best].solver_iterations;
      refined.history.insert(refined.history.begin(), runs[best].history.begin(), runs[best].history.end());
      runs[best] = std::move(refined);
      judged = refine_with;
    } else {
      say("refine: " + refined.reason + "; the pose without those edges stands");
    }
  }
  r.addTiming("matching", match_s);
  r.addTiming("optimisation", solve_s);
  const FineOutcome& fo = runs[best];
  const RivalSpread spread = equallyGoodSpread(runs, best, o);
  r.equally_good_runs = spread.runs;
  r.equally_good_rotation_deg = spread.rotation_deg;
  r.equally_good_translation_cm = spread.translation_cm;
  r.T_camera_lidar = fo.T;
  r.history = fo.history;
  r.iterations = fo.iterations;
  r.solver_iterations = fo.solver_iterations;
  r.final_cost = fo.final_cost;
  r.fine_starts = static_cast<int>(runs.size());
  r.chosen_start = static_cast<int>(best);
  if (fo.failure != FailureReason::kNone) return std::make_pair(fo.failure, fo.reason);
  const std::string& ambiguity = choice.ambiguity;
  const bool settled = fo.settled();
  const SolverResult& last = fo.last;
  const std::vector<LineResidual>& residuals = fo.residuals;
  const std::vector<MatchResult>& matches = fo.matches;

  // Statistics, covariance and the verdict at the final pose.
  t = std::chrono::steady_clock::now();
  if (settled && o.jackknife_groups >= 2) {
    const JackknifeResult jk = regionJackknife(residuals, cameras, r.T_camera_lidar, o.solver,
                                               JackknifeOptions{o.jackknife_groups, o.jackknife_cell_px});
    if (jk.computed) {
      r.covariance_jackknife = jk.covariance;
      for (int a = 0; a < 3; ++a) {
        r.jackknife_sigma_rotation_deg[a] = std::sqrt(std::max(0.0, jk.covariance(a, a))) * 180.0 / M_PI;
        r.jackknife_sigma_translation_cm[a] = std::sqrt(std::max(0.0, jk.covariance(3 + a, 3 + a))) * 100.0;
      }
    }
  }
  const Verdict verdict = judge(views, *judged, matches, residuals, last, fo.settle, o, r);
  r.addTiming("covariance", secondsSince(t));
  const double moved_deg = rotationErrorDeg(r.T_camera_lidar, T_initial), moved_cm = translationErrorCm(r.T_camera_lidar, T_initial);
  if (verdict.failure == FailureReason::kNone && (moved_deg > o.search_margin_fraction * o.max_jump_rotation_deg ||
                                                  moved_cm > o.search_margin_fraction * o.max_jump_translation_cm)) {
    std::ostringstream s;
    s.precision(3);
    s << "the pose lies " << moved_deg << " deg / " << moved_cm << " cm from the initial guess, beyond "
      << o.search_margin_fraction << " of the search bounds (" << o.max_jump_rotation_deg << " deg / "
      << o.max_jump_translation_cm << " cm): the search around it was cut off there, so it is not verified; "
         "start from a better guess (or raise max_jump_rotation_deg / max_jump_translation_cm)";
    return std::make_pair(FailureReason::kDiverged, s.str());
  }
  if (verdict.failure == FailureReason::kNone && !ambiguity.empty()) return std::make_pair(FailureReason::kAmbiguous, ambiguity);
  return std::make_pair(verdict.failure, verdict.reason);
}

}  // namespace mfcalib::calib
