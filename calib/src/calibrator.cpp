// The registration loop: bias correction, coarse stage, alternating matching and Ceres (see calibrator.hpp).
#include "mfcalib/calib/calibrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/calib/search/search.hpp"
#include "common/timing.hpp"

namespace mfcalib::calib {

void CalibratorOptions::check() const {
  image_edges.check();
  beam.check();
  noise.check();
  matcher.check();
  solver.check();
  coarse.check();
  if (max_iterations < 1 || max_iterations > 1000) throw Error("calibrator: max_iterations must be in [1, 1000]");
  if (!(final_max_distance_px > 0.0) || initial_max_distance_px < final_max_distance_px)
    throw Error("calibrator: need 0 < final_max_distance_px <= initial_max_distance_px");
  if (!(distance_shrink > 0.0 && distance_shrink < 1.0)) throw Error("calibrator: distance_shrink must be in (0, 1)");
  if (!(converge_rotation_deg > 0.0) || !(converge_translation_cm > 0.0))
    throw Error("calibrator: convergence thresholds must be > 0");
  if (!(converge_sigma_fraction >= 0.0 && converge_sigma_fraction < 1.0))
    throw Error("calibrator: converge_sigma_fraction must be in [0, 1)");
  if (!(converge_cycle_sigma >= 0.0 && converge_cycle_sigma <= 3.0))
    throw Error("calibrator: converge_cycle_sigma must be in [0, 3]");
  if (converge_cycle_rounds < 2 || converge_cycle_rounds > 20)
    throw Error("calibrator: converge_cycle_rounds must be in [2, 20]");
  if (max_points_per_type < 10) throw Error("calibrator: max_points_per_type must be >= 10");
  if (!(probe_translation_cm >= 0.0 && probe_translation_cm <= 100.0) || !(probe_rotation_deg >= 0.0 && probe_rotation_deg <= 15.0))
    throw Error("calibrator: probe_translation_cm must be in [0, 100] and probe_rotation_deg in [0, 15]");
  if (!(global_rotation_deg >= 0.0 && global_rotation_deg <= 15.0)) throw Error("calibrator: global_rotation_deg must be in [0, 15]");
  if (!(global_min_z >= 0.0 && global_min_z <= 10.0)) throw Error("calibrator: global_min_z must be in [0, 10]");
  if (global_rounds < 0 || global_rounds > 10) throw Error("calibrator: global_rounds must be in [0, 10]");
  if (!(global_below_fraction >= 0.0 && global_below_fraction <= 1.0)) throw Error("calibrator: global_below_fraction must be in [0, 1]");
  if (!(weak_sigma_translation_cm == 0.0 || weak_sigma_translation_cm > max_sigma_translation_cm))
    throw Error("calibrator: weak_sigma_translation_cm must be 0 (off) or above max_sigma_translation_cm");
  if (!(max_sigma_rotation_deg > 0.0) || !(max_sigma_translation_cm > 0.0))
    throw Error("calibrator: covariance bounds must be > 0");
  if (!(max_jump_rotation_deg > 0.0) || !(max_jump_translation_cm > 0.0)) throw Error("calibrator: jump bounds must be > 0");
  if (!(search_margin_fraction > 0.0 && search_margin_fraction <= 1.0))
    throw Error("calibrator: search_margin_fraction must be in (0, 1]");
  if (!(max_rms_residual_px > 0.0)) throw Error("calibrator: max_rms_residual_px must be > 0");
  if (!(min_match_fraction >= 0.0 && min_match_fraction <= 1.0)) throw Error("calibrator: min_match_fraction must be in [0, 1]");
  if (!(independence_cell_px >= 0.0)) throw Error("calibrator: independence_cell_px must be >= 0");
  if (fine_starts < 1 || fine_starts > 8) throw Error("calibrator: fine_starts must be in [1, 8]");
  if (!(ambiguity_rotation_deg > 0.0) || !(ambiguity_translation_cm > 0.0) || !(ambiguity_margin >= 0.0))
    throw Error("calibrator: ambiguity thresholds must be > 0 (margin >= 0)");
  if (!(ambiguity_cost_ratio >= 1.0)) throw Error("calibrator: ambiguity_cost_ratio must be >= 1");
  if (jackknife_groups < 0 || jackknife_groups > 32 || !(jackknife_cell_px > 0.0))
    throw Error("calibrator: jackknife_groups must be in [0, 32] and jackknife_cell_px > 0");
  if (!use_types[0] && !use_types[1] && !use_types[2]) throw Error("calibrator: no edge type selected");
}

namespace {

// The used points of one view: type selection, even subsampling per type, bias correction P_i - E_i.
std::vector<MatchPoint> preparePoints(const CalibrationView& v, const CalibratorOptions& o, CalibrationResult& r) {
  const BeamModel& beam = o.beam.beam ? *o.beam.beam : v.beam;
  std::vector<MatchPoint> out;
  for (int t = 0; t < kNumEdgeTypes; ++t) {
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < v.lidar_edges.points.size(); ++i)
      if (static_cast<int>(v.lidar_edges.points[i].type) == t) idx.push_back(i);
    r.per_type[static_cast<std::size_t>(t)].edge_points += idx.size();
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
  for (const auto& m : out) ++r.per_type[static_cast<std::size_t>(m.type)].used_points;
  return out;
}

}  // namespace

CalibrationResult calibrate(const std::vector<CalibrationView>& views, const Isometry3d& T_initial,
                            const CalibratorOptions& o, const ProgressFn& progress,
                            std::vector<ViewDiagnostics>* diagnostics) {
  o.check();
  if (views.empty()) throw Error("calibrator: no capture given");
  const auto t_start = std::chrono::steady_clock::now();
  auto say = [&](const std::string& s) { if (progress) progress(s); };
  CalibrationResult r;
  r.T_initial = T_initial;
  r.T_camera_lidar = T_initial;
  r.T_coarse = T_initial;
  r.options_json = optionsToJson(o);
  std::vector<CameraModel> cameras;
  for (const auto& v : views) {
    r.captures.push_back(v.name);
    cameras.push_back(v.camera);
    if (v.image_edges.width != v.camera.width || v.image_edges.height != v.camera.height)
      throw Error(v.name + ": image is " + std::to_string(v.image_edges.width) + "x" + std::to_string(v.image_edges.height) +
                  " but the camera model says " + std::to_string(v.camera.width) + "x" + std::to_string(v.camera.height));
  }

  // Bias correction and selection (Sec. III-C, E_i of Eq. 9).
  auto t = std::chrono::steady_clock::now();
  std::vector<std::vector<MatchPoint>> points;
  std::vector<std::vector<Eigen::Vector3d>> coarse_points(views.size()), coarse_dirs(views.size());
  // `points` holds the primary points, `points_all` every point: the intensity edges that only the
  // ground's incidence compensation reveals (a corridor's floor tiles, a plaza's paint seen at
  // grazing incidence) are many and periodic, and from 20 px wide matches they pull the pose into
  // aliases (corridor: a start accepted 0.42 deg / 6.7 cm off with 66 % of the points matched,
  // 80 % at the truth). The pose is found without them, then refined with them.
  std::vector<std::vector<MatchPoint>> points_all;
  std::size_t used = 0, held_back = 0;
  for (const auto& v : views) {
    points_all.push_back(preparePoints(v, o, r));
    points.emplace_back();
    for (const auto& m : points_all.back()) {
      if (!v.lidar_edges.points[static_cast<std::size_t>(m.source)].primary) {
        ++held_back;
        continue;
      }
      points.back().push_back(m);
    }
    used += points_all.back().size();
  }
  // The coarse stage's input: the points and directions of `pts`, per view.
  const auto fillCoarse = [&](const std::vector<std::vector<MatchPoint>>& pts) {
    for (std::size_t i = 0; i < views.size(); ++i) {
      coarse_points[i].clear();
      coarse_dirs[i].clear();
      for (const auto& m : pts[i]) {
        coarse_points[i].push_back(m.P);
        coarse_dirs[i].push_back(m.direction);
      }
    }
  };
  fillCoarse(points);
  r.addTiming("beam_correction", secondsSince(t));
  say("edge points used: " + std::to_string(used) + " (depth-continuous " + std::to_string(r.per_type[0].used_points) +
      ", depth-discontinuous " + std::to_string(r.per_type[1].used_points) + ", intensity " +
      std::to_string(r.per_type[2].used_points) + ")" + (o.beam.enabled ? ", beam correction on" : ", beam correction off"));
  auto finish = [&](FailureReason f, const std::string& why) {
    r.converged = f == FailureReason::kNone;
    r.failure = f;
    r.reason = why;
    r.total_seconds = secondsSince(t_start);
    if (diagnostics) {
      diagnostics->clear();
      for (std::size_t i = 0; i < views.size(); ++i)
        diagnostics->push_back({points_all[i], matchEdges(points_all[i], views[i].camera, views[i].image_edges, r.T_camera_lidar,
                                                      o.final_max_distance_px, o.matcher)});
    }
    return r;
  };
  if (used < o.min_edge_points)
    return finish(FailureReason::kTooFewEdges, "too few LiDAR edge points: " + std::to_string(used) + " of the selected types (need " +
                                                   std::to_string(o.min_edge_points) + ")");
  for (const auto& v : views)
    if (v.image_edges.pixels.size() < o.min_image_edge_pixels)
      return finish(FailureReason::kTooFewEdges, v.name + ": too few image edges: " + std::to_string(v.image_edges.pixels.size()) +
                                                     " edge pixels (need " + std::to_string(o.min_image_edge_pixels) +
                                                     "); is the image blank or out of focus?");

  // Coarse stage.
  t = std::chrono::steady_clock::now();
  const auto coarseViews = [&](std::vector<std::vector<Eigen::Vector3d>>& P, std::vector<std::vector<Eigen::Vector3d>>& D) {
    std::vector<CoarseView> cviews;
    for (std::size_t i = 0; i < views.size(); ++i) {
      CoarseView cv;
      cv.points = &P[i];
      cv.camera = &views[i].camera;
      cv.edges = &views[i].image_edges;
      cv.directions = &D[i];
      cv.max_angle_deg = o.coarse.direction_check ? o.matcher.max_angle_deg : 0.0;
      cviews.push_back(cv);
    }
    return cviews;
  };
  r.coarse = coarseSearch(coarseViews(coarse_points, coarse_dirs), T_initial, o.coarse);
  r.addTiming("coarse", secondsSince(t));
  if (r.coarse.visible_initial < 10)
    return finish(FailureReason::kNotVisible, "with the initial guess only " + std::to_string(r.coarse.visible_initial) + " of " +
                                                  std::to_string(r.coarse.points_used) +
                                                  " sampled LiDAR edge points project into the image: check the initial extrinsic");
  r.T_coarse = r.coarse.T_camera_lidar;
  r.T_camera_lidar = r.T_coarse;
  {
    std::ostringstream s;
    s.precision(3);
    s << "coarse stage: score " << r.coarse.initial_score << " -> " << r.coarse.final_score << " px ("
      << r.coarse.evaluations << " evaluations, " << r.coarse.points_used << " points), moved "
      << rotationErrorDeg(r.T_coarse, T_initial) << " deg / " << translationErrorCm(r.T_coarse, T_initial) << " cm";
    say(s.str());
  }

  const SearchContext search{views, cameras, T_initial, o, progress, held_back};

  if (held_back == 0) {
    const auto [f, why] = searchPose(search, points, nullptr, r);
    return finish(f, why);
  }
  // With held-back points: the pose without them, refined with them; when that fails the verdict
  // (a plaza whose only intensity edges are the paint the compensation reveals), the search again
  // with every point, which is taken only if it passes.
  const auto [f1, why1] = searchPose(search, points, &points_all, r);
  if (f1 == FailureReason::kNone) return finish(f1, why1);
  say("not converged without the " + std::to_string(held_back) + " ground-compensation intensity edges (" +
      failureReasonName(f1) + "): searching again with them");
  const CalibrationResult first = r;
  // The coarse stage again too, on every point: with the paint, a plaza's coarse stage lands in
  // the right basin where its primary edges alone (a few poles) do not.
  fillCoarse(points_all);
  t = std::chrono::steady_clock::now();
  r.coarse = coarseSearch(coarseViews(coarse_points, coarse_dirs), T_initial, o.coarse);
  r.addTiming("coarse", secondsSince(t));
  r.T_coarse = r.coarse.T_camera_lidar;
  const auto [f2, why2] = searchPose(search, points_all, nullptr, r);
  if (f2 == FailureReason::kNone) {
    r.warnings.push_back("the pose was found only with the " + std::to_string(held_back) +
                         " intensity edges the ground compensation revealed (without them: " + why1 + ")");
    return finish(f2, why2);
  }
  say("with them: " + why2);
  const std::vector<StageTiming> timings = r.timings;  // both searches took their time
  r = first;
  r.timings = timings;
  return finish(f1, why1);
}

}  // namespace mfcalib::calib
