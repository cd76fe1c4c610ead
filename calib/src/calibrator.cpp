// The registration: point selection and bias correction, coarse stage, search, and the result
// assembled once from what the stages returned (see calibrator.hpp).
#include "mfcalib/calib/calibrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "common/option_json.hpp"
#include "common/timing.hpp"
#include "mfcalib/calib/search/attempt_choice.hpp"
#include "mfcalib/calib/search/search.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"

namespace mfcalib::calib {

void CalibratorOptions::check() const {
  beam.check();
  noise.check();
  matcher.check();
  solver.check();
  coarse.check();
  fine.check();
  probe.check();
  global_step.check();
  choice.check();
  verdict.check();
  jackknife.check();
  if (max_points_per_type < 10) throw Error("calibrator: max_points_per_type must be >= 10");
  if (fine_starts < 1 || fine_starts > 8) throw Error("calibrator: fine_starts must be in [1, 8]");
  if (!use_types[0] && !use_types[1] && !use_types[2]) throw Error("calibrator: no edge type selected");
}

namespace {

using Points = std::vector<std::vector<MatchPoint>>;

// The used points of every view: type selection, even subsampling per type, bias correction
// P_i - E_i (Sec. III-C, E_i of Eq. 9). `primary` holds the points the pose is found with, `all`
// every point: the intensity edges that only the ground's incidence compensation reveals (a
// corridor's floor tiles, a plaza's paint seen at grazing incidence) are many and periodic, and
// from 20 px wide matches they pull the pose into aliases (corridor: a start accepted 0.42 deg /
// 6.7 cm off with 66 % of the points matched, 80 % at the truth). The pose is found without them,
// then refined with them.
struct Selection {
  Points all, primary;
  std::array<std::size_t, kNumEdgeTypes> edge_points{}, used_points{};
  std::size_t used = 0, held_back = 0;
};

Selection selectPoints(const std::vector<CalibrationView>& views, const CalibratorOptions& o) {
  Selection s;
  for (const auto& v : views) {
    const BeamModel& beam = o.beam.beam ? *o.beam.beam : v.beam;
    std::vector<MatchPoint> out;
    for (int t = 0; t < kNumEdgeTypes; ++t) {
      std::vector<std::size_t> idx;
      for (std::size_t i = 0; i < v.lidar_edges.points.size(); ++i)
        if (static_cast<int>(v.lidar_edges.points[i].type) == t) idx.push_back(i);
      s.edge_points[static_cast<std::size_t>(t)] += idx.size();
      if (!o.use_types[static_cast<std::size_t>(t)] || idx.empty()) continue;
      const double step = std::max(1.0, static_cast<double>(idx.size()) / static_cast<double>(o.max_points_per_type));
      for (double f = 0.0; f < static_cast<double>(idx.size()); f += step) {
        const LidarEdgePoint& p = v.lidar_edges.points[idx[static_cast<std::size_t>(f)]];
        if (!p.point.allFinite()) continue;
        MatchPoint m;
        m.P = p.point - inflationBias(p, beam, o.beam);
        m.direction = p.direction.allFinite() ? p.direction : Eigen::Vector3d::Zero();
        m.type = p.type;
        m.source = static_cast<int>(idx[static_cast<std::size_t>(f)]);
        out.push_back(m);
      }
    }
    for (const auto& m : out) ++s.used_points[static_cast<std::size_t>(m.type)];
    s.primary.emplace_back();
    for (const auto& m : out) {
      if (!v.lidar_edges.points[static_cast<std::size_t>(m.source)].primary) ++s.held_back;
      else s.primary.back().push_back(m);
    }
    s.used += out.size();
    s.all.push_back(std::move(out));
  }
  return s;
}

// Enough edges to start? (kNone: yes.)
Failure inputCheck(const std::vector<CalibrationView>& views, const Selection& sel, const CalibratorOptions& o) {
  if (sel.used < o.min_edge_points)
    return {FailureReason::kTooFewEdges, "too few LiDAR edge points: " + std::to_string(sel.used) + " of the selected types (need " +
                                             std::to_string(o.min_edge_points) + ")"};
  for (const auto& v : views)
    if (v.image_edges.pixels.size() < o.min_image_edge_pixels)
      return {FailureReason::kTooFewEdges, v.name + ": too few image edges: " + std::to_string(v.image_edges.pixels.size()) +
                                               " edge pixels (need " + std::to_string(o.min_image_edge_pixels) +
                                               "); is the image blank or out of focus?"};
  return {};
}

CoarseResult coarseStage(const std::vector<CalibrationView>& views, const Points& pts, const Isometry3d& T_initial,
                         const CalibratorOptions& o) {
  std::vector<std::vector<Eigen::Vector3d>> P(views.size()), D(views.size());
  std::vector<CoarseView> cviews;
  for (std::size_t i = 0; i < views.size(); ++i) {
    for (const auto& m : pts[i]) {
      P[i].push_back(m.P);
      D[i].push_back(m.direction);
    }
    CoarseView cv;
    cv.points = &P[i];
    cv.camera = &views[i].camera;
    cv.edges = &views[i].image_edges;
    cv.directions = &D[i];
    cv.max_angle_deg = o.coarse.direction_check ? o.matcher.max_angle_deg : 0.0;
    cviews.push_back(cv);
  }
  return coarseSearch(cviews, T_initial, o.coarse);
}

// One search, with its coarse stage (the first search reuses the one already run).
struct Attempt {
  CoarseResult coarse;
  SearchOutcome search;
  double coarse_s = 0.0;
};

// The result, assembled once from the stages' values. `attempt` is null when the run ended before
// the search (too few edges, nothing visible); `coarse` is then the coarse stage if it ran.
CalibrationResult assemble(const std::vector<CalibrationView>& views, const Isometry3d& T_initial, const CalibratorOptions& o,
                           const Selection& sel, const CoarseResult* coarse, const Attempt* attempt, const Failure& failure,
                           std::vector<StageTiming> timings, std::vector<std::string> warnings) {
  CalibrationResult r;
  r.converged = failure.ok();
  r.failure = failure.reason;
  r.reason = failure.why;
  r.T_initial = r.T_camera_lidar = r.T_coarse = T_initial;
  r.options_json = optionsToJsonText(o);
  for (const auto& v : views) r.captures.push_back(v.name);
  for (int t = 0; t < kNumEdgeTypes; ++t) {
    r.per_type[static_cast<std::size_t>(t)].edge_points = sel.edge_points[static_cast<std::size_t>(t)];
    r.per_type[static_cast<std::size_t>(t)].used_points = sel.used_points[static_cast<std::size_t>(t)];
  }
  if (coarse) r.coarse = *coarse;
  if (attempt) {
    const SearchOutcome& s = attempt->search;
    r.coarse = attempt->coarse;
    r.T_coarse = attempt->coarse.T_camera_lidar;
    r.T_camera_lidar = s.run.T;
    r.history = s.run.history;
    r.iterations = s.run.iterations;
    r.solver_iterations = s.run.solver_iterations;
    r.final_cost = s.run.final_cost;
    r.offset_share = s.run.offset_share;
    r.fine_starts = s.runs;
    r.chosen_start = s.chosen;
    r.equally_good_runs = s.spread.runs;
    r.equally_good_rotation_deg = s.spread.rotation_deg;
    r.equally_good_translation_cm = s.spread.translation_cm;
    r.refine_shift_rotation_deg = s.refine_shift_rotation_deg;
    r.refine_shift_translation_cm = s.refine_shift_translation_cm;
    if (s.jackknife) {
      r.covariance_jackknife = s.jackknife->covariance;
      tangentSigma(r.covariance_jackknife, &r.jackknife_sigma_rotation_deg, &r.jackknife_sigma_translation_cm);
    }
    if (s.verdict) {
      const VerdictResult& v = *s.verdict;
      for (int t = 0; t < kNumEdgeTypes; ++t) {
        EdgeTypeStats& e = r.per_type[static_cast<std::size_t>(t)];
        const EdgeTypeStats& j = v.per_type[static_cast<std::size_t>(t)];
        e.matches = j.matches;
        e.visible_points = j.visible_points;
        e.match_fraction = j.match_fraction;
        e.residual_mean_px = j.residual_mean_px;
        e.residual_rms_px = j.residual_rms_px;
        e.residual_median_abs_px = j.residual_median_abs_px;
        e.residual_p90_abs_px = j.residual_p90_abs_px;
      }
      r.matches = v.matches;
      r.match_fraction = v.match_fraction;
      r.residual_variance = v.residual_variance;
      r.covariance_inflation = v.covariance_inflation;
      r.covariance = v.covariance;
      r.sigma_rotation_deg = v.sigma_rotation_deg;
      r.sigma_translation_cm = v.sigma_translation_cm;
      r.covariance_edge_bias = v.covariance_edge_bias;
      tangentSigma(r.covariance_edge_bias, &r.edge_bias_sigma_rotation_deg, &r.edge_bias_sigma_translation_cm);
      r.reported_sigma_rotation_deg = v.reported_sigma_rotation_deg;
      r.reported_sigma_translation_cm = v.reported_sigma_translation_cm;
      r.worst_direction_ratio = v.worst_direction_ratio;
      r.worst_direction = v.worst_direction;
      r.weakly_determined = v.weakly_determined;
    }
  }
  r.timings = std::move(timings);
  r.warnings = std::move(warnings);
  return r;
}

void addSearchTimings(const Attempt& a, std::vector<StageTiming>* timings) {
  timings->push_back({"matching", a.search.match_s});
  timings->push_back({"optimisation", a.search.solve_s});
  if (a.search.verdict) timings->push_back({"covariance", a.search.covariance_s});
}

}  // namespace

CalibrationResult calibrate(const std::vector<CalibrationView>& views, const Isometry3d& T_initial,
                            const CalibratorOptions& o, const ProgressFn& progress,
                            std::vector<ViewDiagnostics>* diagnostics) {
  o.check();
  if (views.empty()) throw Error("calibrator: no capture given");
  const auto t_start = std::chrono::steady_clock::now();
  std::vector<CameraModel> cameras;
  for (const auto& v : views) {
    cameras.push_back(v.camera);
    if (v.image_edges.width != v.camera.width || v.image_edges.height != v.camera.height)
      throw Error(v.name + ": image is " + std::to_string(v.image_edges.width) + "x" + std::to_string(v.image_edges.height) +
                  " but the camera model says " + std::to_string(v.camera.width) + "x" + std::to_string(v.camera.height));
  }
  std::vector<StageTiming> timings;
  std::vector<std::string> warnings;

  auto t = std::chrono::steady_clock::now();
  const Selection sel = selectPoints(views, o);
  timings.push_back({"beam_correction", secondsSince(t)});
  report(progress, progress::PointsSelected{sel.used, sel.used_points, o.beam.enabled});

  // The end of a run: the result from the values at hand, and the pictures' diagnostics at its pose.
  const auto finish = [&](const CoarseResult* coarse, const Attempt* attempt, const Failure& f) {
    CalibrationResult r = assemble(views, T_initial, o, sel, coarse, attempt, f, timings, warnings);
    r.total_seconds = secondsSince(t_start);
    if (diagnostics) {
      diagnostics->clear();
      for (std::size_t i = 0; i < views.size(); ++i)
        diagnostics->push_back({sel.all[i], matchEdges(sel.all[i], views[i].camera, views[i].image_edges, r.T_camera_lidar,
                                                      o.fine.final_max_distance_px, o.matcher)});
    }
    return r;
  };
  if (const Failure f = inputCheck(views, sel, o); !f.ok()) return finish(nullptr, nullptr, f);

  // One search from the guess with the coarse stage of `oc` (the search's own options are o's):
  // on the primary points, then, held-back points and a failed verdict (a plaza whose only
  // intensity edges are the paint the compensation reveals), again with every point, coarse stage
  // included (with the paint a plaza's coarse stage lands in the right basin where its primary
  // edges alone, a few poles, do not); the second is taken only if it passes.
  struct Tried {
    Attempt attempt;
    bool searched = false;  // false: nothing projected at the guess (attempt.coarse says how little)
    bool capped = false;    // a coarse stage of it stopped at its translation cap
    std::string warning;
  };
  const SearchContext ctx{views, cameras, T_initial, o, progress, sel.held_back};
  const auto tryFromGuess = [&](const CalibratorOptions& oc) {
    Tried out;
    auto tc = std::chrono::steady_clock::now();
    Attempt first;
    first.coarse = coarseStage(views, sel.primary, T_initial, oc);
    first.coarse_s = secondsSince(tc);
    timings.push_back({"coarse", first.coarse_s});
    if (first.coarse.visible_initial < 10) {
      out.attempt = std::move(first);
      return out;
    }
    out.searched = true;
    out.capped = coarseAtTranslationCap(first.coarse, T_initial, oc.coarse.max_translation_m);
    report(progress, progress::CoarseFinished{first.coarse.initial_score, first.coarse.final_score, first.coarse.evaluations,
                                              first.coarse.points_used, rotationErrorDeg(first.coarse.T_camera_lidar, T_initial),
                                              translationErrorCm(first.coarse.T_camera_lidar, T_initial)});
    first.search = searchPose(ctx, first.coarse, sel.primary, sel.held_back > 0 ? &sel.all : nullptr);
    addSearchTimings(first, &timings);
    if (first.search.failure.ok() || sel.held_back == 0) {
      out.attempt = std::move(first);
      return out;
    }
    report(progress, progress::SearchRepeated{sel.held_back, failureReasonName(first.search.failure.reason)});
    tc = std::chrono::steady_clock::now();
    Attempt second;
    second.coarse = coarseStage(views, sel.all, T_initial, oc);
    second.coarse_s = secondsSince(tc);
    timings.push_back({"coarse", second.coarse_s});
    out.capped = out.capped || coarseAtTranslationCap(second.coarse, T_initial, oc.coarse.max_translation_m);
    second.search = searchPose(ctx, second.coarse, sel.all, nullptr);
    addSearchTimings(second, &timings);
    if (second.search.failure.ok()) {
      out.warning = "the pose was found only with the " + std::to_string(sel.held_back) +
                    " intensity edges the ground compensation revealed (without them: " + first.search.failure.why + ")";
      out.attempt = std::move(second);
      return out;
    }
    report(progress, progress::SecondSearchFailed{second.search.failure.why});
    out.attempt = std::move(first);
    return out;
  };

  Tried tried = tryFromGuess(o);
  if (!tried.searched)
    return finish(&tried.attempt.coarse, nullptr,
                  {FailureReason::kNotVisible, "with the initial guess only " + std::to_string(tried.attempt.coarse.visible_initial) +
                                                   " of " + std::to_string(tried.attempt.coarse.points_used) +
                                                   " sampled LiDAR edge points project into the image: check the initial extrinsic"});
  // A refused search once more with the coarse stage widened (coarse.fallback_*): a guess 10 deg /
  // 30 cm off lies beyond the grid and the translation cap; its result is taken if it passes.
  // Also an accepted one whose coarse stage stopped at its cap (coarse.widen_when_capped): that
  // region cut the search off, so the two results are compared on every point
  // (search/attempt_choice.hpp): the better fit stands, two that fit about as well are ambiguous.
  const double wide_deg = o.coarse.fallback_rotation_range_deg, wide_m = o.coarse.fallback_max_translation_m;
  const bool first_ok = tried.attempt.search.failure.ok();
  const bool widen = o.coarse.enabled && wide_deg > 0.0 && (wide_deg > o.coarse.rotation_range_deg || wide_m > o.coarse.max_translation_m);
  if (widen && (!first_ok || (o.coarse.widen_when_capped && tried.capped))) {
    CalibratorOptions wide = o;
    wide.coarse.rotation_range_deg = std::max(wide_deg, o.coarse.rotation_range_deg);
    wide.coarse.max_translation_m = std::max(wide_m, o.coarse.max_translation_m);
    std::ostringstream cap;
    cap << "the coarse stage stopped at its " << 100.0 * o.coarse.max_translation_m << " cm translation cap";
    report(progress, progress::WideSearchStarted{first_ok ? cap.str() : failureReasonName(tried.attempt.search.failure.reason),
                                                 wide.coarse.rotation_range_deg, wide.coarse.max_translation_m, first_ok});
    Tried w = tryFromGuess(wide);
    const bool second_ok = w.searched && w.attempt.search.failure.ok();
    const auto takeWidened = [&](const std::string& instead) {
      if (!w.warning.empty()) warnings.push_back(w.warning);
      std::ostringstream s;
      s << "the pose was found only with the coarse stage widened to +-" << wide.coarse.rotation_range_deg << " deg / "
        << 100.0 * wide.coarse.max_translation_m << " cm (from the guess: " << instead << ")";
      warnings.push_back(s.str());
      return finish(nullptr, &w.attempt, w.attempt.search.failure);
    };
    // After a refusal, the refused pose is not weighed against the widened result: on tuning
    // seeds 1-40 that made one correct far start ambiguous and prevented no false accept (CHANGELOG).
    if (!first_ok && second_ok) return takeWidened(tried.attempt.search.failure.why);
    if (first_ok && w.searched) {
      const AttemptComparison cmp = compareAttempts(ctx, sel.all, tried.attempt.search, w.attempt.search, second_ok);
      if (cmp.pick == AttemptPick::kAmbiguous) {
        if (!tried.warning.empty()) warnings.push_back(tried.warning);
        return finish(nullptr, &tried.attempt, {FailureReason::kAmbiguous, cmp.why});
      }
      if (cmp.pick == AttemptPick::kSecond) return takeWidened(cmp.why);
      if (second_ok)
        report(progress, progress::WideSearchCompared{cmp.apart_deg, cmp.apart_cm, cmp.first.usable || cmp.second.usable,
                                                      cmp.first.fit.match_fraction, cmp.second.fit.match_fraction});
    }
    if (!second_ok)
      report(progress, progress::WideSearchFailed{w.searched ? w.attempt.search.failure.why
                                                             : std::string("no LiDAR edge point projects into the image"),
                                                  first_ok});
  }
  if (!tried.warning.empty()) warnings.push_back(tried.warning);
  return finish(nullptr, &tried.attempt, tried.attempt.search.failure);
}

}  // namespace mfcalib::calib
