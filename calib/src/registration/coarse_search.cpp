// Coarse stage: rotation grid + 6-DoF pattern search on a truncated distance-transform score
// (see coarse_search.hpp).
#include "mfcalib/calib/registration/coarse_search.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void CoarseOptions::check() const {
  if (!(rotation_range_deg >= 0.0 && rotation_range_deg <= 45.0)) throw Error("coarse: rotation_range_deg must be in [0, 45]");
  if (!(rotation_step_deg > 0.0)) throw Error("coarse: rotation_step_deg must be > 0");
  if (rotation_range_deg / rotation_step_deg > 12.0) throw Error("coarse: rotation grid too fine (range / step > 12)");
  if (starts < 1 || starts > 64) throw Error("coarse: starts must be in [1, 64]");
  if (!(translation_step_m >= 0.0 && translation_step_m <= 1.0)) throw Error("coarse: translation_step_m must be in [0, 1]");
  if (!(min_rotation_step_deg > 0.0)) throw Error("coarse: min_rotation_step_deg must be > 0");
  if (!(max_translation_m >= 0.0)) throw Error("coarse: max_translation_m must be >= 0");
  if (!(fallback_rotation_range_deg >= 0.0 && fallback_rotation_range_deg <= 45.0))
    throw Error("coarse: fallback_rotation_range_deg must be in [0, 45]");
  if (fallback_rotation_range_deg / rotation_step_deg > 12.0)
    throw Error("coarse: fallback rotation grid too fine (fallback_rotation_range_deg / rotation_step_deg > 12)");
  if (!(fallback_max_translation_m >= 0.0 && std::isfinite(fallback_max_translation_m)))
    throw Error("coarse: fallback_max_translation_m must be >= 0");
  if (!(tau_px > 0.0) || !(min_tau_px > 0.0) || min_tau_px > tau_px) throw Error("coarse: need 0 < min_tau_px <= tau_px");
  if (max_points < 10) throw Error("coarse: max_points must be >= 10");
  if (max_evaluations < 1) throw Error("coarse: max_evaluations must be >= 1");
  if (screen_starts < 1 || screen_starts > 64) throw Error("coarse: screen_starts must be in [1, 64]");
  if (!(screen_rotation_step_deg >= min_rotation_step_deg)) throw Error("coarse: screen_rotation_step_deg must be >= min_rotation_step_deg");
  if (!(min_improvement >= 0.0 && min_improvement < 1.0)) throw Error("coarse: min_improvement must be in [0, 1)");
}

double alignmentScore(const std::vector<CoarseView>& views, const Isometry3d& T, double tau_px, std::size_t* visible) {
  double sum = 0.0;
  std::size_t n = 0, in_image = 0;
  const float tau = static_cast<float>(tau_px);
  for (const auto& v : views) {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    const bool directional = v.directions && v.max_angle_deg > 0.0 && !v.edges->nearest.empty();
    const double max_sin = std::sin(v.max_angle_deg * M_PI / 180.0);
    for (std::size_t i = 0; i < v.points->size(); ++i) {
      const Eigen::Vector3d& P = (*v.points)[i];
      ++n;
      const Eigen::Vector3d Pc = R * P + t;
      bool ok = false;
      const Eigen::Vector2d uv = v.camera->project(Pc, &ok);
      if (!ok || !v.camera->inImage(uv)) {
        sum += tau;
        continue;
      }
      ++in_image;
      float d = std::min(tau, v.edges->distanceAt(uv.x(), uv.y(), tau));
      if (directional && d < tau && (*v.directions)[i].squaredNorm() > 0.5) {
        // The edge's projected direction: a short step along the 3D tangent (2% of the range).
        bool ok2 = false;
        const Eigen::Vector2d uv2 = v.camera->project(Pc + R * ((*v.directions)[i] * (0.02 * P.norm())), &ok2);
        const Eigen::Vector2f* nrm = v.edges->nearestNormalAt(uv.x(), uv.y());
        const Eigen::Vector2d dd = uv2 - uv;
        if (ok2 && nrm && nrm->squaredNorm() > 0.5f && dd.norm() > 0.5 &&
            std::abs(dd.normalized().dot(nrm->cast<double>())) > max_sin)
          d = tau;  // nearest image edge runs across the LiDAR edge: not evidence of alignment
      }
      sum += d;
    }
  }
  if (visible) *visible = in_image;
  return n ? sum / static_cast<double>(n) : tau_px;
}

namespace {

// Half-angle (radians) of the cone about the optical axis that the search can bring into the image:
// the widest ray through the image border, plus the rotation grid's diagonal and a 5 degree margin
// for the pattern search and the translation.
double viewConeRad(const CameraModel& cam, const CoarseOptions& o) {
  double widest = 0.0;
  const double w = cam.width - 1.0, h = cam.height - 1.0;
  for (const Eigen::Vector2d& uv : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(0, h), Eigen::Vector2d(w, h),
                                   Eigen::Vector2d(w / 2, 0), Eigen::Vector2d(w / 2, h), Eigen::Vector2d(0, h / 2),
                                   Eigen::Vector2d(w, h / 2)}) {
    Eigen::Vector3d ray;
    if (!cam.unproject(uv, &ray)) return M_PI;  // cannot tell: keep everything
    widest = std::max(widest, std::acos(std::clamp(ray.normalized().z(), -1.0, 1.0)));
  }
  return std::min(M_PI, widest + (o.rotation_range_deg * std::sqrt(3.0) + 5.0) * M_PI / 180.0);
}

struct Candidate {
  Isometry3d T;
  double score;
  int evaluations;
};

// A pattern search that can stop and resume: try +-step on each tangent axis, move to the best
// improvement, else halve the steps and shrink the truncation.
struct PatternSearch {
  Isometry3d T0, T;
  double rot = 0.0, trans = 0.0, tau = 0.0, best = 0.0;
  double inv_depth = 0.0;  // 1 / the depth whose image a lateral step keeps in place (0: plain steps)
  int evals = 0;

  PatternSearch(const std::vector<CoarseView>& views, const Isometry3d& start, const Isometry3d& guess, const CoarseOptions& o,
                double inverse_depth)
      : T0(guess), T(start), rot(o.rotation_step_deg / 2.0 * M_PI / 180.0), trans(o.translation_step_m), tau(o.tau_px),
        inv_depth(inverse_depth) {
    best = alignmentScore(views, T, tau);
    evals = 1;
  }

  // Runs until the rotation step falls below stop_rot (radians) or the budget is spent.
  void run(const std::vector<CoarseView>& views, const CoarseOptions& o, double stop_rot, int budget) {
    while (rot >= stop_rot && evals < budget) {
      Isometry3d best_T = T;
      double best_score = best;
      const int axes = inv_depth > 0.0 ? 8 : 6;
      for (int axis = 0; axis < axes; ++axis) {
        const double step = axis < 3 ? rot : trans;
        if (step <= 0.0) continue;
        for (int sign : {-1, 1}) {
          Vector6d d = Vector6d::Zero();
          d[axis < 6 ? axis : axis - 3] = sign * step;
          // A lateral step of the camera, turned so the points at the reference depth keep their
          // image: exp(w, dt) P ~ P + w x P + dt, with P = (0, 0, z) on the axis, stays on the axis
          // for w_y = -dt_x / z, w_x = dt_y / z. Rotation and lateral translation trade off along
          // that valley (a far point's image moves alike under both), and single-axis steps across
          // it stall: a beam-scene start stopped 16 cm off the truth with a 0.4 px worse score.
          if (axis == 6) d[1] = -d[3] * inv_depth;
          if (axis == 7) d[0] = d[4] * inv_depth;
          const Isometry3d Tc = boxplus(T, d);
          if ((Tc.translation() - T0.translation()).norm() > o.max_translation_m) continue;
          const double s = alignmentScore(views, Tc, tau);
          ++evals;
          if (s < best_score - 1e-9) {
            best_score = s;
            best_T = Tc;
          }
        }
      }
      if (best_score < best) {
        T = best_T;
        best = best_score;
      } else {
        rot /= 2.0;
        trans /= 2.0;
        tau = std::max(o.min_tau_px, tau * 0.7);
        best = alignmentScore(views, T, tau);  // scores with different truncation do not compare
        ++evals;
      }
    }
  }
};

}  // namespace

namespace {

// The points the score is computed on, per view, and the views pointing at them.
struct ScoredViews {
  std::vector<std::vector<Eigen::Vector3d>> points, directions;
  std::vector<CoarseView> views;
  std::size_t used = 0;
};

// Step 1: only points that any pose of the search can bring into the image take part: a 360-degree
// sweep has 5-6 times more edge points behind and beside the camera than in its view, and as each
// of them scores tau wherever the search goes, they dilute every score difference (road-b: 7.81 px
// at the guess, and the 5 % improvement test was never met). Then an even subsample, proportional
// over views, so the score costs the same for any cloud size.
ScoredViews reachablePoints(const std::vector<CoarseView>& views_in, const Isometry3d& T0, const CoarseOptions& o) {
  std::vector<std::vector<char>> keep(views_in.size());
  std::size_t total = 0, total_all = 0;
  for (std::size_t i = 0; i < views_in.size(); ++i) {
    const auto* dirs = views_in[i].directions;
    if (dirs && dirs->size() != views_in[i].points->size()) throw Error("coarse: directions and points differ in number");
    const double cos_cone = o.view_cone_only ? std::cos(viewConeRad(*views_in[i].camera, o)) : -2.0;
    keep[i].resize(views_in[i].points->size());
    for (std::size_t j = 0; j < views_in[i].points->size(); ++j) {
      const Eigen::Vector3d Pc = T0 * (*views_in[i].points)[j];
      const double n = Pc.norm();
      keep[i][j] = n > 0.0 && Pc.z() > cos_cone * n;
      total += keep[i][j] ? 1 : 0;
    }
    total_all += views_in[i].points->size();
  }
  if (total_all == 0) throw Error("coarse: no LiDAR edge points");
  if (total < 10) {  // none can come into view: keep them all, so the caller's visibility test speaks
    for (auto& k : keep) std::fill(k.begin(), k.end(), 1);
    total = total_all;
  }
  const std::size_t stride = std::max<std::size_t>(1, (total + o.max_points - 1) / o.max_points);
  ScoredViews s;
  s.points.resize(views_in.size());
  s.directions.resize(views_in.size());
  s.views = views_in;
  for (std::size_t i = 0; i < s.views.size(); ++i) {
    const auto* dirs = views_in[i].directions;
    std::size_t k = 0;
    for (std::size_t j = 0; j < views_in[i].points->size(); ++j) {
      if (!keep[i][j]) continue;
      if (k++ % stride != 0) continue;
      s.points[i].push_back((*views_in[i].points)[j]);
      if (dirs) s.directions[i].push_back((*dirs)[j]);
    }
    s.views[i].points = &s.points[i];
    if (dirs) s.views[i].directions = &s.directions[i];
    s.used += s.points[i].size();
  }
  return s;
}

// Step 2: the rotation grid about the camera centre (left perturbations: image motion is then
// depth-independent), scored at tau_px and sorted best first.
std::vector<Candidate> rotationGrid(const std::vector<CoarseView>& views, const Isometry3d& T0, const CoarseOptions& o) {
  const int half = static_cast<int>(std::floor(o.rotation_range_deg / o.rotation_step_deg + 1e-9));
  std::vector<Candidate> grid;
  for (int a = -half; a <= half; ++a)
    for (int b = -half; b <= half; ++b)
      for (int c = -half; c <= half; ++c) {
        Vector6d d = Vector6d::Zero();
        d.head<3>() = Eigen::Vector3d(a, b, c) * (o.rotation_step_deg * M_PI / 180.0);
        grid.push_back({boxplus(T0, d), 0.0, 1});
      }
  tbb::parallel_for(std::size_t(0), grid.size(), [&](std::size_t i) { grid[i].score = alignmentScore(views, grid[i].T, o.tau_px); });
  std::stable_sort(grid.begin(), grid.end(), [](const Candidate& x, const Candidate& y) { return x.score < y.score; });
  return grid;
}

// The reference depth of the lateral steps: the median camera-frame depth of the points in front.
double medianInverseDepth(const std::vector<CoarseView>& views, const Isometry3d& T0) {
  std::vector<double> z;
  for (const auto& v : views)
    for (const auto& P : *v.points) {
      const double zc = (T0 * P).z();
      if (zc > 0.1) z.push_back(zc);
    }
  if (z.empty()) return 0.0;
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  return 1.0 / z[z.size() / 2];
}

// Step 3: screening and refinement. The grid ranks at tau_px, which cannot tell a basin from an
// alias a pixel or two worse (measured: beam and open starts whose truth cell ranked below the 4th).
// So more grid poses are polished a little, to screen_rotation_step_deg, and re-ranked at
// min_tau_px, where they do separate; the best `starts` of them are then polished to the end.
// Returns the refined starts (unsorted) and adds their evaluations to `evaluations`.
std::vector<Candidate> screenAndRefine(const std::vector<CoarseView>& views, const std::vector<Candidate>& grid,
                                       const Isometry3d& T0, const CoarseOptions& o, int* evaluations) {
  const std::size_t nscreen = std::min<std::size_t>(static_cast<std::size_t>(std::max(o.screen_starts, o.starts)), grid.size());
  const std::size_t nstarts = std::min<std::size_t>(static_cast<std::size_t>(o.starts), nscreen);
  const int budget = std::max(1, (o.max_evaluations - *evaluations) / static_cast<int>(nscreen + nstarts));
  const double inverse_depth = o.parallax_steps ? medianInverseDepth(views, T0) : 0.0;
  std::vector<PatternSearch> searches;
  for (std::size_t i = 0; i < nscreen; ++i) searches.emplace_back(views, grid[i].T, T0, o, inverse_depth);
  std::vector<double> screen(nscreen, 0.0);
  std::vector<std::size_t> order(nscreen);
  for (std::size_t i = 0; i < nscreen; ++i) order[i] = i;
  if (nscreen > nstarts) {
    const double screen_rot = o.screen_rotation_step_deg * M_PI / 180.0;
    tbb::parallel_for(std::size_t(0), nscreen, [&](std::size_t i) {
      searches[i].run(views, o, screen_rot, budget);
      screen[i] = alignmentScore(views, searches[i].T, o.min_tau_px);
    });
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return screen[a] < screen[b]; });
  }
  for (const auto& ps : searches) *evaluations += ps.evals + (nscreen > nstarts ? 1 : 0);  // + the screen score
  std::vector<Candidate> refined(nstarts);
  const double min_rot = o.min_rotation_step_deg * M_PI / 180.0;
  tbb::parallel_for(std::size_t(0), nstarts, [&](std::size_t i) {
    PatternSearch& ps = searches[order[i]];
    const int before = ps.evals;
    ps.run(views, o, min_rot, before + budget);
    refined[i] = {ps.T, alignmentScore(views, ps.T, o.min_tau_px), ps.evals - before + 1};
  });
  return refined;
}

}  // namespace

CoarseResult coarseSearch(const std::vector<CoarseView>& views_in, const Isometry3d& T0, const CoarseOptions& o) {
  o.check();
  const auto t0 = std::chrono::steady_clock::now();
  const ScoredViews scored = reachablePoints(views_in, T0, o);
  const std::vector<CoarseView>& views = scored.views;
  CoarseResult result;
  result.points_used = scored.used;
  result.initial_score = alignmentScore(views, T0, o.min_tau_px, &result.visible_initial);
  if (!o.enabled) {
    result.T_camera_lidar = T0;
    result.final_score = result.initial_score;
    return result;
  }
  const std::vector<Candidate> grid = rotationGrid(views, T0, o);
  result.evaluations = static_cast<int>(grid.size()) + 1;
  std::vector<Candidate> refined = screenAndRefine(views, grid, T0, o, &result.evaluations);
  // The best refined start wins, unless it is not clearly better than the guess.
  Candidate best{T0, result.initial_score, 0};
  for (const auto& c : refined) {
    result.evaluations += c.evaluations;
    if (c.score < best.score) best = c;
  }
  std::stable_sort(refined.begin(), refined.end(), [](const Candidate& x, const Candidate& y) { return x.score < y.score; });
  for (const auto& c : refined) result.candidates.push_back(c.T);
  if (best.score > result.initial_score * (1.0 - o.min_improvement)) best = {T0, result.initial_score, 0};
  result.T_camera_lidar = best.T;
  result.final_score = best.score;
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace mfcalib::calib
