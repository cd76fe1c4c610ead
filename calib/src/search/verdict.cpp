// Residual statistics, covariance and verdict of a calibration run (see verdict.hpp).
#include "mfcalib/calib/search/verdict.hpp"

#include "mfcalib/calib/registration/fine_stage.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "mfcalib/calib/registration/noise_model.hpp"

namespace mfcalib::calib {

Matrix6d covarianceFromHessian(const Matrix6d& JtJ, double scale) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (JtJ + JtJ.transpose()));
  const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
  Vector6d inv;
  for (int i = 0; i < 6; ++i) {
    const double l = es.eigenvalues()(i);
    // Numerically null: a variance far beyond any bound (1e12 rad^2 / m^2), not a division by ~0.
    inv(i) = l > 1e-14 * lmax ? 1.0 / l : 1e12;
  }
  return scale * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

namespace {

void residualStats(std::vector<double> z, EdgeTypeStats& s) {
  s.matches = z.size();
  if (z.empty()) return;
  double sum = 0.0, sq = 0.0;
  for (double v : z) {
    sum += v;
    sq += v * v;
  }
  s.residual_mean_px = sum / static_cast<double>(z.size());
  s.residual_rms_px = std::sqrt(sq / static_cast<double>(z.size()));
  for (double& v : z) v = std::abs(v);
  std::sort(z.begin(), z.end());
  s.residual_median_abs_px = z[z.size() / 2];
  s.residual_p90_abs_px = z[std::min(z.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(z.size())))];
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace

Verdict judge(const std::vector<CalibrationView>& views, const std::vector<std::vector<MatchPoint>>& points,
              const std::vector<MatchResult>& matches, const std::vector<LineResidual>& residuals,
              const SolverResult& last, const std::string& settle, const CalibratorOptions& o,
              CalibrationResult& r) {
  std::vector<CameraModel> cameras;
  for (const auto& v : views) cameras.push_back(v.camera);
  const std::vector<double> z = lineResiduals(residuals, cameras, r.T_camera_lidar);
  // Residuals are in view order, each view's in match order: recover their types.
  std::array<std::vector<double>, kNumEdgeTypes> per_type;
  std::size_t k = 0, cells = 0;
  double all_sq = 0.0;
  std::size_t all_n = 0;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    std::set<long> occupied;  // image cells of size independence_cell_px that hold a match
    for (const auto& m : matches[i].matches) {
      const double zi = z[k++];
      if (std::isfinite(zi)) {
        per_type[static_cast<std::size_t>(points[i][static_cast<std::size_t>(m.point)].type)].push_back(zi);
        all_sq += zi * zi;
        ++all_n;
      }
      if (o.independence_cell_px > 0.0) {
        const long cx = static_cast<long>(std::floor(m.q.x() / o.independence_cell_px));
        const long cy = static_cast<long>(std::floor(m.q.y() / o.independence_cell_px));
        occupied.insert(cy * 1000003L + cx);
      }
    }
    cells += o.independence_cell_px > 0.0 ? occupied.size() : matches[i].matches.size();
  }
  for (int t = 0; t < kNumEdgeTypes; ++t) residualStats(per_type[static_cast<std::size_t>(t)], r.per_type[static_cast<std::size_t>(t)]);
  r.matches = residuals.size();
  // How much of what the LiDAR sees in the camera's view found an image edge. At the right pose most
  // edges do (measured: 0.70-0.95 on the bundled scenes); a pose that locked onto the wrong edges
  // (rotated by degrees, the same RMS) explains only part of them.
  for (auto& s : r.per_type) s.visible_points = 0;
  for (const auto& mr : matches)
    for (int t = 0; t < kNumEdgeTypes; ++t) {
      const MatchCounts& c = mr.counts[static_cast<std::size_t>(t)];
      r.per_type[static_cast<std::size_t>(t)].visible_points += c.points - c.outside;
    }
  for (auto& s : r.per_type)
    s.match_fraction = s.visible_points ? static_cast<double>(s.matches) / static_cast<double>(s.visible_points) : 0.0;
  r.match_fraction = matchFraction(matches);  // the figure the fine stage chose its start by

  // Covariance (Sec. III-D's maximum-likelihood problem): (J^T W J)^-1 scaled by the residual variance,
  // inflated because neighbouring edge points share their kappa image pixels (not independent).
  const double m = static_cast<double>(residuals.size());
  r.residual_variance = m > 6.0 ? last.sum_sq_whitened / (m - 6.0) : 1e12;
  r.covariance_inflation = cells > 0 ? std::max(1.0, m / static_cast<double>(cells)) : 1.0;
  // The Hessian for the covariance uses the LiDAR edge's own projected direction for the line normal
  // where it is known: the fitted image normals are quantised by the pixel grid, and that quantisation
  // would otherwise "constrain" motion along a line (e.g. translation along parallel edges).
  std::vector<LineResidual> geometric = residuals;
  std::size_t g = 0;
  for (std::size_t i = 0; i < matches.size(); ++i)
    for (const auto& m : matches[i].matches) {
      LineResidual& lr = geometric[g++];
      const Eigen::Vector3d& dir = points[i][static_cast<std::size_t>(m.point)].direction;
      Eigen::Matrix<double, 2, 3> J;
      if (dir.squaredNorm() < 0.5 || !projectionJacobian(views[i].camera, r.T_camera_lidar * lr.P, &J)) continue;
      const Eigen::Vector2d d_img = J * (r.T_camera_lidar.linear() * dir);
      if (d_img.norm() < 0.05 * J.norm()) continue;
      lr.n = Eigen::Vector2d(-d_img.y(), d_img.x()).normalized();
    }
  r.covariance = covarianceFromHessian(tangentHessian(geometric, cameras, r.T_camera_lidar, o.solver),
                                       r.residual_variance * r.covariance_inflation);
  for (int a = 0; a < 3; ++a) {
    r.sigma_rotation_deg[a] = std::sqrt(std::max(0.0, r.covariance(a, a))) * 180.0 / M_PI;
    r.sigma_translation_cm[a] = std::sqrt(std::max(0.0, r.covariance(3 + a, 3 + a))) * 100.0;
  }
  // Scale by the bounds so one eigen-decomposition tests every direction, mixed ones included.
  Vector6d scale;
  scale << Eigen::Vector3d::Constant(180.0 / M_PI / o.max_sigma_rotation_deg), Eigen::Vector3d::Constant(100.0 / o.max_sigma_translation_cm);
  const Matrix6d S = scale.asDiagonal() * (r.covariance + r.covariance_jackknife) * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (S + S.transpose()));
  r.worst_direction_ratio = std::sqrt(std::max(0.0, es.eigenvalues()(5)));
  r.worst_direction = es.eigenvectors().col(5);
  // Directions over the bounds that may pass as weakly determined: mostly translation, the rotation
  // moving with them within its bound, the translation's 1-sigma under the weak bound.
  bool all_weak = o.weak_sigma_translation_cm > 0.0;
  std::vector<WeakDirection> weak;
  for (int k = 5; k >= 0 && all_weak; --k) {
    const double ratio = std::sqrt(std::max(0.0, es.eigenvalues()(k)));
    if (ratio <= 1.0) break;
    const Vector6d w = es.eigenvectors().col(k);
    WeakDirection d;
    d.sigma_rotation_deg = ratio * w.head<3>().norm() * o.max_sigma_rotation_deg;
    d.sigma_translation_cm = ratio * w.tail<3>().norm() * o.max_sigma_translation_cm;
    d.translation_direction = w.tail<3>().normalized();
    all_weak = w.tail<3>().squaredNorm() > 0.5 && d.sigma_rotation_deg <= o.max_sigma_rotation_deg &&
               d.sigma_translation_cm <= o.weak_sigma_translation_cm;
    weak.push_back(d);
  }

  const double rms = all_n ? std::sqrt(all_sq / static_cast<double>(all_n)) : 0.0;
  if (residuals.size() < o.min_matches)
    return {FailureReason::kTooFewMatches, "too few matches at the end: " + std::to_string(residuals.size())};
  if (r.worst_direction_ratio > 1.0 && !all_weak) {
    static const char* names[6] = {"rotation x", "rotation y", "rotation z", "translation x", "translation y", "translation z"};
    int main_axis = 0;
    r.worst_direction.cwiseAbs().maxCoeff(&main_axis);
    std::string why = "the scene does not constrain the pose: along a direction dominated by " + std::string(names[main_axis]) +
                      " the 1-sigma is " + fmt(r.worst_direction_ratio) + "x the bound (" + fmt(o.max_sigma_rotation_deg) +
                      " deg / " + fmt(o.max_sigma_translation_cm) + " cm)";
    // A translation held too weakly (one sweep of a spinning LiDAR, docs/real-data.md) is worth its
    // number, and the way on. Not "accept it as weakly determined": the degenerate scene's 1.6x
    // comes with a pose 9 cm off (validation.md).
    const Vector6d w = r.worst_direction;
    if (w.tail<3>().squaredNorm() > 0.5)
      why += "; its translation 1-sigma is " + fmt(r.worst_direction_ratio * w.tail<3>().norm() * o.max_sigma_translation_cm) +
             " cm: captures of the rig in other places, calibrated together (mfcalib calibrate CAP1 CAP2 ...), hold it better";
    return {FailureReason::kUnconstrained, why};
  }
  if (r.match_fraction < o.min_match_fraction)
    return {FailureReason::kPoorFit, "only " + fmt(100.0 * r.match_fraction, 3) + "% of the LiDAR edge points in view match an image edge (need " +
                                         fmt(100.0 * o.min_match_fraction, 3) + "%): the pose may have locked onto the wrong edges"};
  if (rms > o.max_rms_residual_px)
    return {FailureReason::kPoorFit, "residuals too large: RMS " + fmt(rms) + " px (bound " + fmt(o.max_rms_residual_px) + " px)"};
  if (settle.empty())
    return {FailureReason::kMaxIterations, "still moving after " + std::to_string(r.iterations) + " rounds (last change " +
                                               fmt(r.history.back().rotation_change_deg) + " deg / " +
                                               fmt(r.history.back().translation_change_cm) + " cm)"};
  std::string bounds = "1-sigma within bounds";
  if (r.worst_direction_ratio > 1.0) {
    r.weakly_determined = weak;
    bounds = "1-sigma within bounds except " + std::to_string(weak.size()) + " weakly determined translation direction" +
             (weak.size() > 1 ? "s" : "") + " (1-sigma up to " + fmt(weak.front().sigma_translation_cm) + " cm; bound " +
             fmt(o.max_sigma_translation_cm) + " cm, weak bound " + fmt(o.weak_sigma_translation_cm) + " cm)";
  }
  return {FailureReason::kNone, "converged after " + std::to_string(r.iterations) + " rounds: " + settle + "; " +
                                    std::to_string(residuals.size()) + " matches, RMS " + fmt(rms) + " px, " + bounds};
}

}  // namespace mfcalib::calib
