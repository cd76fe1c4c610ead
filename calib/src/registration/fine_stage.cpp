// The fine stage from one start: alternate matching and optimisation while the match distance
// shrinks (Sec. III-D), until a round at the final distance no longer moves the pose.
#include "mfcalib/calib/registration/fine_stage.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "common/timing.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

void FineStageOptions::check() const {
  if (max_iterations < 1 || max_iterations > 1000) throw Error("fine: max_iterations must be in [1, 1000]");
  if (!(final_max_distance_px > 0.0) || !(initial_max_distance_px >= final_max_distance_px))
    throw Error("fine: need 0 < final_max_distance_px <= initial_max_distance_px");
  if (!(distance_shrink > 0.0 && distance_shrink < 1.0)) throw Error("fine: distance_shrink must be in (0, 1)");
  if (!(converge_rotation_deg > 0.0) || !(converge_translation_cm > 0.0))
    throw Error("fine: convergence thresholds must be > 0");
  if (!(converge_sigma_fraction >= 0.0 && converge_sigma_fraction < 1.0))
    throw Error("fine: converge_sigma_fraction must be in [0, 1)");
  if (!(converge_cycle_sigma >= 0.0 && converge_cycle_sigma <= 3.0)) throw Error("fine: converge_cycle_sigma must be in [0, 3]");
  if (converge_cycle_rounds < 2 || converge_cycle_rounds > 20) throw Error("fine: converge_cycle_rounds must be in [2, 20]");
  if (!(max_jump_rotation_deg > 0.0) || !(max_jump_translation_cm > 0.0)) throw Error("fine: jump bounds must be > 0");
  group_offsets.check();
}

namespace {

// The matches' groups (group_offsets.hpp), parallel to the residuals; empty when off.
struct Groups {
  std::vector<std::int64_t> keys;
  std::vector<double> signs;
  GroupWeights weights;  // from the previous round
  std::vector<double> applied;  // per residual of this round
};

// Residuals for Ceres from the matches, each weighted by the noise model at the matching pose and
// by its group's weight.
// `groups` null: a round whose groups nothing uses (before the round the weights are first
// computed after), every weight 1.
void addResiduals(const std::vector<MatchPoint>& pts, const MatchResult& mr, const CalibrationView& v, int camera,
                  const Isometry3d& T, const NoiseModelOptions& noise, const GroupOffsetOptions& go, Groups* groups,
                  std::vector<LineResidual>* out) {
  const double range_sigma = noise.range_sigma_m >= 0.0 ? noise.range_sigma_m : v.range_sigma_m;
  for (const auto& m : mr.matches) {
    LineResidual r;
    r.camera = camera;
    r.P = pts[static_cast<std::size_t>(m.point)].P;
    r.q = m.q;
    r.n = m.n;
    r.sigma_px = residualSigma(v.camera, T, r.P, m.n, range_sigma, noise);
    if (groups) {
      double sign = 1.0;
      const std::int64_t key = groupKey(camera, m.type, m.q, m.n, go.cell_px, &sign);
      groups->keys.push_back(key);
      groups->signs.push_back(sign);
      const auto w = groups->weights.find(key);
      const double weight = w != groups->weights.end() ? w->second : 1.0;
      r.sigma_px /= std::sqrt(weight);
      groups->applied.push_back(weight);
    }
    out->push_back(r);
  }
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

// Has the run settled after a round at the final match distance? Returns how, or "" when not.
// `final_poses` collects the poses after each such round (for the cycle test).
std::string settledAfter(const FineOutcome& f, const IterationRecord& rec, const Isometry3d& T_before,
                         const std::vector<CameraModel>& cameras, const FineStageOptions& o, const SolverOptions& solver,
                         std::vector<Isometry3d, Eigen::aligned_allocator<Isometry3d>>* final_poses) {
  if (rec.rotation_change_deg < o.converge_rotation_deg && rec.translation_change_cm < o.converge_translation_cm)
    return "the last round moved the pose less than " + num(o.converge_rotation_deg) + " deg / " +
           num(o.converge_translation_cm) + " cm";
  if (!(o.converge_sigma_fraction > 0.0 && f.residuals.size() > 6)) return "";
  // Step length in units of the round's own 1-sigma: d^T Sigma^-1 d with Sigma = s^2 H^-1.
  const Vector6d d = boxminus(f.T, T_before);
  const double s2 = f.last.sum_sq_whitened / static_cast<double>(f.residuals.size() - 6);
  const double step = s2 > 0.0 ? std::sqrt(d.dot(tangentHessian(f.residuals, cameras, f.T, solver) * d) / s2) : INFINITY;
  if (step < o.converge_sigma_fraction) return "the last round moved the pose " + num(step) + " of its own 1-sigma";
  // A small cycle: the matches flip between a few sets and the pose comes back to where it was,
  // each step a small part of its 1-sigma (measured on the street scene: 0.0011 deg / 0.04 cm
  // back and forth for 20 rounds, 0.37 sigma; on road-b a period of 5 rounds, 0.16 cm steps).
  // A large cycle (a real single spinning sweep jumping 0.06 deg / 2 cm back and forth, 1.2
  // sigma) has not settled.
  const bool cycle =
      cyclePeriod(*final_poses, f.T, o.converge_cycle_rounds, o.converge_rotation_deg, o.converge_translation_cm) > 0;
  final_poses->push_back(f.T);
  if (cycle && step < o.converge_cycle_sigma)
    return "the pose came back to where it was a few rounds before, each step " + num(step) +
           " of its 1-sigma (the matches cycle)";
  return "";
}

}  // namespace

FineOutcome withoutGroupWeights(const FineOutcome& run, const std::vector<CameraModel>& cameras) {
  FineOutcome out = run;
  if (run.group_weights.size() != run.residuals.size()) return out;  // off: nothing was weighted
  for (std::size_t i = 0; i < out.residuals.size(); ++i) out.residuals[i].sigma_px *= std::sqrt(run.group_weights[i]);
  out.group_weights.assign(out.residuals.size(), 1.0);
  out.last.sum_sq_whitened = sumSquaredWhitened(out.residuals, cameras, out.T);
  return out;
}

double matchFraction(const std::vector<MatchResult>& matches) {
  std::size_t visible = 0, matched = 0;
  for (const auto& mr : matches)
    for (const auto& c : mr.counts) {
      visible += c.points - c.outside;
      matched += c.matched;
    }
  return visible ? static_cast<double>(matched) / static_cast<double>(visible) : 0.0;
}

std::array<double, kNumEdgeTypes> matchFractionPerType(const std::vector<MatchResult>& matches) {
  std::array<double, kNumEdgeTypes> out{};
  for (int t = 0; t < kNumEdgeTypes; ++t) {
    std::size_t visible = 0, matched = 0;
    for (const auto& mr : matches) {
      visible += mr.counts[static_cast<std::size_t>(t)].points - mr.counts[static_cast<std::size_t>(t)].outside;
      matched += mr.counts[static_cast<std::size_t>(t)].matched;
    }
    out[static_cast<std::size_t>(t)] = visible ? static_cast<double>(matched) / static_cast<double>(visible) : 0.0;
  }
  return out;
}

progress::MatchFractions matchFractions(const std::vector<MatchResult>& matches) {
  return {matchFraction(matches), matchFractionPerType(matches)};
}

int cyclePeriod(const std::vector<Isometry3d, Eigen::aligned_allocator<Isometry3d>>& previous, const Isometry3d& T,
                int longest, double rotation_deg, double translation_cm) {
  const int n = static_cast<int>(previous.size());
  for (int back = 2; back <= longest && back <= n; ++back) {
    const Isometry3d& Tb = previous[static_cast<std::size_t>(n - back)];
    if (rotationErrorDeg(T, Tb) < rotation_deg && translationErrorCm(T, Tb) < translation_cm) return back;
  }
  return 0;
}

FineOutcome fineStage(const std::vector<CalibrationView>& views, const std::vector<std::vector<MatchPoint>>& points,
                      const std::vector<CameraModel>& cameras, const Isometry3d& start, const Isometry3d& T_initial,
                      const FineStageOptions& o, const FineStageParts& parts, const std::string& run,
                      const ProgressFn& progress) {
  FineOutcome f;
  f.start = start;
  f.T = start;
  f.matches.resize(views.size());
  double max_dist = o.initial_max_distance_px;
  const Eigen::Vector3d prior = T_initial.inverse().translation();  // the camera in the LiDAR frame
  std::vector<Isometry3d, Eigen::aligned_allocator<Isometry3d>> final_poses;  // after each round at the final distance
  Groups groups;
  for (int it = 1; it <= o.max_iterations; ++it) {
    // Match at the current pose (Sec. III-D-1), then solve (Sec. III-D-3).
    auto t = std::chrono::steady_clock::now();
    f.residuals.clear();
    groups.keys.clear();
    groups.signs.clear();
    groups.applied.clear();
    // Group keys only from the round the weights are first computed after (below) on.
    const bool grouped = o.group_offsets.cell_px > 0.0 && max_dist * o.distance_shrink <= o.final_max_distance_px + 1e-9;
    for (std::size_t i = 0; i < views.size(); ++i) {
      f.matches[i] = matchEdges(points[i], views[i].camera, views[i].image_edges, f.T, max_dist, parts.matcher);
      addResiduals(points[i], f.matches[i], views[i], static_cast<int>(i), f.T, parts.noise, o.group_offsets,
                   grouped ? &groups : nullptr, &f.residuals);
    }
    f.match_s += secondsSince(t);
    f.iterations = it;
    f.group_weights = groups.applied;
    const auto halved = std::count_if(f.group_weights.begin(), f.group_weights.end(), [](double w) { return w < 0.5; });
    f.offset_share = f.residuals.empty() ? 0.0 : static_cast<double>(halved) / static_cast<double>(f.residuals.size());
    if (f.residuals.size() < o.min_matches) {
      f.failure = FailureReason::kTooFewMatches;
      std::ostringstream s;
      s.precision(3);
      s << "too few matches: " << f.residuals.size() << " at " << max_dist << " px (need " << o.min_matches << ")";
      f.reason = s.str();
      return f;
    }
    t = std::chrono::steady_clock::now();
    f.last = solvePose(f.residuals, cameras, f.T, parts.solver, &prior);
    f.solve_s += secondsSince(t);
    if (!f.last.usable) {
      f.failure = FailureReason::kSolverFailed;
      f.reason = "the optimiser returned no usable solution: " + f.last.message;
      return f;
    }
    IterationRecord rec;
    rec.iteration = it;
    rec.max_distance_px = max_dist;
    rec.matches = f.residuals.size();
    rec.initial_cost = f.last.initial_cost;
    rec.final_cost = f.last.final_cost;
    rec.solver_iterations = f.last.iterations;
    rec.rotation_change_deg = rotationErrorDeg(f.last.T_camera_lidar, f.T);
    rec.translation_change_cm = translationErrorCm(f.last.T_camera_lidar, f.T);
    f.history.push_back(rec);
    f.solver_iterations += f.last.iterations;
    f.final_cost = f.last.final_cost;
    const Isometry3d T_before = f.T;
    f.T = f.last.T_camera_lidar;
    report(progress, progress::RoundFinished{run, it, f.residuals.size(), max_dist, f.last.initial_cost, f.last.final_cost,
                                             rec.rotation_change_deg, rec.translation_change_cm});
    if (rotationErrorDeg(f.T, T_initial) > o.max_jump_rotation_deg ||
        translationErrorCm(f.T, T_initial) > o.max_jump_translation_cm) {
      std::ostringstream s;
      s << "diverged: the pose moved " << rotationErrorDeg(f.T, T_initial) << " deg / " << translationErrorCm(f.T, T_initial)
        << " cm from the initial guess (bounds " << o.max_jump_rotation_deg << " deg / " << o.max_jump_translation_cm << " cm)";
      f.failure = FailureReason::kDiverged;
      f.reason = s.str();
      return f;
    }
    if (max_dist <= o.final_max_distance_px + 1e-9) {
      f.settle = settledAfter(f, rec, T_before, cameras, o, parts.solver, &final_poses);
      if (f.settled()) break;
    }
    // Offsets the solved pose leaves in groups of matches weigh less next round: from the round
    // before the final distance on, so that every round the run can settle in has them.
    if (grouped)
      groups.weights = groupOffsetWeights(lineResiduals(f.residuals, cameras, f.T), groups.keys, groups.signs, o.group_offsets);
    max_dist = std::max(o.final_max_distance_px, max_dist * o.distance_shrink);
  }
  f.match_fraction = matchFraction(f.matches);
  return f;
}

}  // namespace mfcalib::calib
