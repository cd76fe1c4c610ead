// One search for the pose: fine starts, probes, global step, run choice, refinement, verdict
// (see search.hpp).
#include "mfcalib/calib/search/search.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include <tbb/parallel_for.h>

#include "common/timing.hpp"
#include "mfcalib/calib/search/global_step.hpp"
#include "mfcalib/calib/search/probe.hpp"
#include "mfcalib/core/metrics.hpp"

namespace mfcalib::calib {

namespace {

using progress::RunFinished;

FineStageParts partsOf(const CalibratorOptions& o) { return {o.matcher, o.solver, o.noise}; }

// The runs of one search, with the time they took (thread-seconds: runs overlap).
struct Runs {
  std::vector<FineOutcome> list;
  double match_s = 0.0, solve_s = 0.0;
  void add(FineOutcome f) {
    match_s += f.match_s;
    solve_s += f.solve_s;
    list.push_back(std::move(f));
  }
};

// The fine stage from each of `starts`, several at a time: the runs are independent and each is
// deterministic, and they come back in the starts' order, so the search does not depend on the
// thread count. Only the first run narrates its rounds (`progress`), as before.
std::vector<FineOutcome> fineRuns(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& pts,
                                  const std::vector<Isometry3d>& starts, const std::vector<std::string>& labels,
                                  const ProgressFn& progress) {
  std::vector<FineOutcome> out(starts.size());
  tbb::parallel_for(std::size_t{0}, starts.size(), [&](std::size_t k) {
    out[k] = fineStage(ctx.views, pts, ctx.cameras, starts[k], ctx.T_initial, ctx.options.fine, partsOf(ctx.options),
                       k < labels.size() ? labels[k] : std::string(), k == 0 ? progress : ProgressFn());
  });
  return out;
}

RunFinished finished(RunFinished::Kind kind, int index, const FineOutcome& f) {
  RunFinished e;
  e.kind = kind;
  e.index = index;
  e.failed = f.failure != FailureReason::kNone;
  e.failure = f.reason;
  e.rounds = f.iterations;
  e.matched = matchFractions(f.matches);
  return e;
}

// Step 1: the fine stage from several starts: the coarse stage's best poses and the guess. The
// edge score can rank a wrong basin first (a corridor's repeated parallel edges, a facade's
// windows); the fine stage's matched fraction tells them apart much better (measured: 0.70-0.95 at
// the right pose, 0.45-0.73 at wrong ones), and two different poses that explain about as many
// edges mean the scene itself is ambiguous.
void runStarts(const SearchContext& ctx, const CoarseResult& coarse, const std::vector<std::vector<MatchPoint>>& pts, Runs& runs) {
  const CalibratorOptions& o = ctx.options;
  std::vector<Isometry3d> starts{coarse.T_camera_lidar};
  auto distinct = [&](const Isometry3d& T) {
    for (const auto& S : starts)
      if (rotationErrorDeg(T, S) < o.choice.ambiguity_rotation_deg && translationErrorCm(T, S) < o.choice.ambiguity_translation_cm)
        return false;
    return true;
  };
  for (const auto& c : coarse.candidates)
    if (static_cast<int>(starts.size()) < o.fine_starts && distinct(c)) starts.push_back(c);
  if (static_cast<int>(starts.size()) < o.fine_starts && distinct(ctx.T_initial)) starts.push_back(ctx.T_initial);
  // Rounds are narrated for the coarse stage's start only; the other starts end in one event.
  std::vector<std::string> labels;
  for (std::size_t k = 0; k < starts.size() && starts.size() > 1; ++k) labels.push_back("start " + std::to_string(k + 1));
  std::vector<FineOutcome> done = fineRuns(ctx, pts, starts, labels, ctx.progress);
  for (std::size_t k = 0; k < done.size(); ++k) {
    runs.add(std::move(done[k]));
    if (starts.size() > 1) report(ctx.progress, finished(RunFinished::Kind::kStart, static_cast<int>(k + 1), runs.list.back()));
  }
}

// Step 2: the probe step: restarts from the best pose moved both ways along its weakest direction.
void runProbes(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& pts, Runs& runs) {
  const CalibratorOptions& o = ctx.options;
  const std::size_t first_best = mostMatched(runs.list);
  if (first_best >= runs.list.size()) return;
  const Isometry3d T_best = runs.list[first_best].T;
  const std::vector<Isometry3d> probes =
      probeStarts(runs.list[first_best], ctx.cameras, o.probe, o.verdict.sigmaBounds(), o.solver);
  std::vector<FineOutcome> done = fineRuns(ctx, pts, probes, {}, ProgressFn());
  for (std::size_t k = 0; k < probes.size(); ++k) {
    runs.add(std::move(done[k]));
    RunFinished e = finished(RunFinished::Kind::kProbe, static_cast<int>(k + 1), runs.list.back());
    e.start_offset_deg = rotationErrorDeg(probes[k], T_best);
    e.start_offset_cm = translationErrorCm(probes[k], T_best);
    report(ctx.progress, e);
  }
}

// Step 3: the global step: restarts from the best pose turned about each camera axis, again from a
// better pose when one turns up. A restart becomes a candidate for the result only when it matches
// significantly more than that pose (pairedMatchZ); the others stay as rivals.
void runGlobalStep(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& pts, Runs& runs) {
  const CalibratorOptions& o = ctx.options;
  for (int round = 0; round < o.global_step.rounds; ++round) {
    const std::size_t centre = mostMatched(runs.list);
    if (centre >= runs.list.size() || runs.list[centre].match_fraction >= o.global_step.below_fraction) break;
    const Isometry3d T_centre = runs.list[centre].T;
    const std::vector<Isometry3d> hyps = rotationHypotheses(T_centre, o.global_step);
    bool better = false;
    std::vector<FineOutcome> done = fineRuns(ctx, pts, hyps, {}, ProgressFn());
    for (std::size_t k = 0; k < hyps.size(); ++k) {
      runs.add(std::move(done[k]));
      FineOutcome& h = runs.list.back();
      const double z = h.failure == FailureReason::kNone ? pairedMatchZ(runs.list[centre], h) : 0.0;
      h.rival_only = !(z >= o.global_step.min_z);
      better = better || !h.rival_only;
      RunFinished e = finished(RunFinished::Kind::kHypothesis, static_cast<int>(k + 1), h);
      e.round = round + 1;
      e.axis = "xyz"[(k / 2) % 3];
      e.start_offset_deg = rotationErrorDeg(hyps[k], T_centre);
      e.end_offset_deg = rotationErrorDeg(h.T, T_centre);
      e.end_offset_cm = translationErrorCm(h.T, T_centre);
      e.paired_z = z;
      e.better = !h.rival_only;
      report(ctx.progress, e);
    }
    if (!better) break;  // nothing significantly better: the neighbourhood is searched
  }
}

// Step 4: the refinement with the held-back points, from the chosen pose at the final match
// distance. Returns whether the refined run replaced the chosen one.
bool refine(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& all, Runs& runs, std::size_t best,
            SearchOutcome* out) {
  const CalibratorOptions& o = ctx.options;
  FineStageOptions fine = o.fine;
  fine.initial_max_distance_px = o.fine.final_max_distance_px;
  report(ctx.progress, progress::RefineStarted{ctx.held_back});
  FineOutcome refined = fineStage(ctx.views, all, ctx.cameras, runs.list[best].T, ctx.T_initial, fine, partsOf(o), "refine",
                                  ctx.progress);
  runs.match_s += refined.match_s;
  runs.solve_s += refined.solve_s;
  if (refined.failure != FailureReason::kNone) {
    report(ctx.progress, progress::RefineKept{refined.reason});
    return false;
  }
  FineOutcome& chosen = runs.list[best];
  const PoseDelta shift = poseDelta(refined.T, chosen.T);
  out->refine_shift_rotation_deg = shift.rotation_deg;
  out->refine_shift_translation_cm = shift.translation_cm;
  out->refine_shift_tangent = boxminus(chosen.T, refined.T);
  refined.start = chosen.start;
  refined.iterations += chosen.iterations;
  refined.solver_iterations += chosen.solver_iterations;
  refined.history.insert(refined.history.begin(), chosen.history.begin(), chosen.history.end());
  chosen = std::move(refined);
  return true;
}

// Step 5: the region jackknife and the verdict at the final pose, then the search's own refusals:
// a pose near the search bounds, and a rival that fits about as well.
void judgeChosen(const SearchContext& ctx, const std::vector<std::vector<MatchPoint>>& judged, const std::string& ambiguity,
                 SearchOutcome& out) {
  const CalibratorOptions& o = ctx.options;
  const FineOutcome fo = withoutGroupWeights(out.run, ctx.cameras);
  const auto t = std::chrono::steady_clock::now();
  Matrix6d covariance_jackknife = Matrix6d::Zero();
  if (fo.settled() && o.jackknife.groups >= 2) {
    const JackknifeResult jk = regionJackknife(fo.residuals, ctx.cameras, fo.T, o.solver, o.jackknife);
    if (jk.computed) {
      out.jackknife = jk;
      covariance_jackknife = jk.covariance;
    }
  }
  // refine_shift_tangent stays zero unless the refinement replaced the chosen run.
  out.verdict = judge(VerdictInput{ctx.views, judged, fo, covariance_jackknife, out.refine_shift_tangent}, o.verdict, o.solver);
  out.covariance_s = secondsSince(t);
  out.failure = out.verdict->failure;
  if (!out.failure.ok()) return;
  const double moved_deg = rotationErrorDeg(fo.T, ctx.T_initial), moved_cm = translationErrorCm(fo.T, ctx.T_initial);
  const double margin = o.verdict.search_margin_fraction;
  if (moved_deg > margin * o.fine.max_jump_rotation_deg || moved_cm > margin * o.fine.max_jump_translation_cm) {
    std::ostringstream s;
    s.precision(3);
    s << "the pose lies " << moved_deg << " deg / " << moved_cm << " cm from the initial guess, beyond " << margin
      << " of the search bounds (" << o.fine.max_jump_rotation_deg << " deg / " << o.fine.max_jump_translation_cm
      << " cm): the search around it was cut off there, so it is not verified; "
         "start from a better guess (or raise fine.max_jump_rotation_deg / fine.max_jump_translation_cm)";
    out.failure = {FailureReason::kDiverged, s.str()};
    return;
  }
  if (!ambiguity.empty()) out.failure = {FailureReason::kAmbiguous, ambiguity};
}

}  // namespace

SearchOutcome searchPose(const SearchContext& ctx, const CoarseResult& coarse, const std::vector<std::vector<MatchPoint>>& pts,
                         const std::vector<std::vector<MatchPoint>>* refine_with) {
  const auto t = std::chrono::steady_clock::now();
  Runs runs;
  runStarts(ctx, coarse, pts, runs);
  runProbes(ctx, pts, runs);
  runGlobalStep(ctx, pts, runs);
  // The run that explains the most visible edges, or about as many with a clearly tighter fit
  // (run_choice.hpp); the first one when all stopped early.
  const RunChoice choice = chooseRun(runs.list, ctx.options.choice);
  SearchOutcome out;
  std::string ambiguity = choice.ambiguity;
  // The chosen run's fit on the points every run was matched with: the refined run's, on every
  // point, is not comparable with the others'.
  const RunFit fit = fitOf(runs.list[choice.best]);
  if (refine_with && runs.list[choice.best].failure == FailureReason::kNone && runs.list[choice.best].settled())
    out.judged_with_all = refine(ctx, *refine_with, runs, choice.best, &out);
  // The result is the refined pose: a run that fits about as well may lie beyond the ambiguity
  // distances from it though it lay within them from the pose the refinement started at (tuning
  // member 6, an open-lot Avia capture, was accepted 0.78 deg / 13 cm off on its second start while
  // a run that fits as well lay 0.19 deg / 3.5 cm from the refined result). So the rule is applied
  // again at the refined pose (tests/validate/test_known_cases.cpp).
  if (out.judged_with_all && ambiguity.empty()) {
    ambiguity = rivalMessage(runs.list, choice.best, ctx.options.choice, &fit);
    if (!ambiguity.empty()) ambiguity += " (from the refined result)";
  }
  out.spread = equallyGoodSpread(runs.list, choice.best, ctx.options.choice, &fit);
  out.runs = static_cast<int>(runs.list.size());
  out.chosen = static_cast<int>(choice.best);
  // The runs overlap: their thread-seconds of matching and solving share the search's wall time.
  const double wall_s = secondsSince(t), busy_s = runs.match_s + runs.solve_s;
  out.match_s = busy_s > 0.0 ? wall_s * runs.match_s / busy_s : 0.0;
  out.solve_s = busy_s > 0.0 ? wall_s * runs.solve_s / busy_s : 0.0;
  out.run = std::move(runs.list[choice.best]);
  if (out.run.failure != FailureReason::kNone) {
    out.failure = {out.run.failure, out.run.reason};
    return out;
  }
  judgeChosen(ctx, out.judged_with_all ? *refine_with : pts, ambiguity, out);
  return out;
}

}  // namespace mfcalib::calib
