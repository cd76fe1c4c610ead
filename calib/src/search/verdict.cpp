// Residual statistics, covariance and verdict of a calibration run (see verdict.hpp).
#include "mfcalib/calib/search/verdict.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "mfcalib/calib/registration/noise_model.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"

namespace mfcalib::calib {

void VerdictOptions::check() const {
  if (!(max_sigma_rotation_deg > 0.0) || !(max_sigma_translation_cm > 0.0)) throw Error("verdict: covariance bounds must be > 0");
  if (!(weak_sigma_translation_cm == 0.0 || weak_sigma_translation_cm > max_sigma_translation_cm))
    throw Error("verdict: weak_sigma_translation_cm must be 0 (off) or above max_sigma_translation_cm");
  if (!(search_margin_fraction > 0.0 && search_margin_fraction <= 1.0))
    throw Error("verdict: search_margin_fraction must be in (0, 1]");
  if (!(max_rms_residual_px > 0.0)) throw Error("verdict: max_rms_residual_px must be > 0");
  if (!(min_match_fraction >= 0.0 && min_match_fraction <= 1.0)) throw Error("verdict: min_match_fraction must be in [0, 1]");
  if (!(independence_cell_px >= 0.0)) throw Error("verdict: independence_cell_px must be >= 0");
  edge_bias.check();
}

void tangentSigma(const Matrix6d& covariance, Eigen::Vector3d* rotation_deg, Eigen::Vector3d* translation_cm) {
  for (int a = 0; a < 3; ++a) {
    (*rotation_deg)[a] = std::sqrt(std::max(0.0, covariance(a, a))) * 180.0 / M_PI;
    (*translation_cm)[a] = std::sqrt(std::max(0.0, covariance(3 + a, 3 + a))) * 100.0;
  }
}

void perAxisSigma(const Matrix6d& covariance, const Isometry3d& T, Eigen::Vector3d* rotation_deg,
                  Eigen::Vector3d* translation_cm) {
  Matrix6d J = Matrix6d::Identity();
  const Eigen::Vector3d t = T.translation();
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  J.block<3, 3>(3, 0) = -tx;
  tangentSigma(J * covariance * J.transpose(), rotation_deg, translation_cm);
}

Matrix6d covarianceFromHessian(const Matrix6d& JtJ, double scale) {
  // Numerically null: a variance far beyond any bound (1e12 rad^2 / m^2), not a division by ~0.
  return inverseTangentHessian(JtJ, 1e12, scale);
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


namespace {

// Step 1: residuals per edge type at the final pose, how many of the visible points matched, and
// how many independent image cells the matches occupy (for the covariance's inflation).
struct ResidualSummary {
  double rms = 0.0;
  std::size_t cells = 0;
};

ResidualSummary summarizeResiduals(const VerdictInput& in, const VerdictOptions& o, const std::vector<CameraModel>& cameras,
                                   VerdictResult& v) {
  const FineOutcome& run = in.run;
  const std::vector<double> z = lineResiduals(run.residuals, cameras, run.T);
  // Residuals are in view order, each view's in match order: recover their types.
  std::array<std::vector<double>, kNumEdgeTypes> per_type;
  std::size_t k = 0, cells = 0;
  double all_sq = 0.0;
  std::size_t all_n = 0;
  for (std::size_t i = 0; i < run.matches.size(); ++i) {
    std::set<long> occupied;  // image cells of size independence_cell_px that hold a match
    for (const auto& m : run.matches[i].matches) {
      const double zi = z[k++];
      if (std::isfinite(zi)) {
        per_type[static_cast<std::size_t>(in.points[i][static_cast<std::size_t>(m.point)].type)].push_back(zi);
        all_sq += zi * zi;
        ++all_n;
      }
      if (o.independence_cell_px > 0.0) {
        const long cx = static_cast<long>(std::floor(m.q.x() / o.independence_cell_px));
        const long cy = static_cast<long>(std::floor(m.q.y() / o.independence_cell_px));
        occupied.insert(cy * 1000003L + cx);
      }
    }
    cells += o.independence_cell_px > 0.0 ? occupied.size() : run.matches[i].matches.size();
  }
  for (int t = 0; t < kNumEdgeTypes; ++t) residualStats(per_type[static_cast<std::size_t>(t)], v.per_type[static_cast<std::size_t>(t)]);
  v.matches = run.residuals.size();
  // How much of what the LiDAR sees in the camera's view found an image edge. At the right pose most
  // edges do (measured: 0.70-0.95 on the bundled scenes); a pose that locked onto the wrong edges
  // (rotated by degrees, the same RMS) explains only part of them.
  for (const auto& mr : run.matches)
    for (int t = 0; t < kNumEdgeTypes; ++t) {
      const MatchCounts& c = mr.counts[static_cast<std::size_t>(t)];
      v.per_type[static_cast<std::size_t>(t)].visible_points += c.points - c.outside;
    }
  for (auto& s : v.per_type)
    s.match_fraction = s.visible_points ? static_cast<double>(s.matches) / static_cast<double>(s.visible_points) : 0.0;
  v.match_fraction = matchFraction(run.matches);  // the figure the fine stage chose its start by
  return {all_n ? std::sqrt(all_sq / static_cast<double>(all_n)) : 0.0, cells};
}

// Step 2: the covariance (J^T W J)^-1 scaled by the residual variance, inflated because
// neighbouring edge points share their kappa image pixels (not independent).
void poseCovariance(const VerdictInput& in, const VerdictOptions& o, const SolverOptions& solver,
                    const std::vector<CameraModel>& cameras, std::size_t cells, VerdictResult& v) {
  const FineOutcome& run = in.run;
  const double m = static_cast<double>(run.residuals.size());
  v.residual_variance = m > 6.0 ? run.last.sum_sq_whitened / (m - 6.0) : 1e12;
  v.covariance_inflation = cells > 0 ? std::max(1.0, m / static_cast<double>(cells)) : 1.0;
  // The Hessian for the covariance uses the LiDAR edge's own projected direction for the line normal
  // where it is known: the fitted image normals are quantised by the pixel grid, and that quantisation
  // would otherwise "constrain" motion along a line (e.g. translation along parallel edges).
  std::vector<LineResidual> geometric = run.residuals;
  std::vector<EdgeType> types(geometric.size(), EdgeType::kDepthContinuous);
  std::size_t g = 0;
  for (std::size_t i = 0; i < run.matches.size(); ++i)
    for (const auto& mt : run.matches[i].matches) {
      types[g] = in.points[i][static_cast<std::size_t>(mt.point)].type;
      LineResidual& lr = geometric[g++];
      const Eigen::Vector3d& dir = in.points[i][static_cast<std::size_t>(mt.point)].direction;
      Eigen::Matrix<double, 2, 3> J;
      if (dir.squaredNorm() < 0.5 || !projectionJacobian(in.views[i].camera, run.T * lr.P, &J)) continue;
      const Eigen::Vector2d d_img = J * (run.T.linear() * dir);
      if (d_img.norm() < 0.05 * J.norm()) continue;
      lr.n = Eigen::Vector2d(-d_img.y(), d_img.x()).normalized();
    }
  const std::vector<TangentRow> rows = tangentRows(geometric, cameras, run.T, solver);
  v.covariance = covarianceFromHessian(hessianOfRows(rows), v.residual_variance * v.covariance_inflation);
  v.covariance_edge_bias = edgeBiasCovariance(geometric, rows, types, o.edge_bias);
  tangentSigma(v.covariance, &v.sigma_rotation_deg, &v.sigma_translation_cm);
}

// How much the answer depends on which of the data it is solved from: the region jackknife's spread
// and the held-back refinement's shift (VerdictOptions::count_refine_shift).
Matrix6d dataSplit(const VerdictInput& in, const VerdictOptions& o) {
  if (!o.count_refine_shift) return in.covariance_jackknife;
  return in.covariance_jackknife + in.refine_shift * in.refine_shift.transpose();
}

// Step 3: the direction least determined (Hessian + jackknife + refinement shift, scaled by the bounds so one
// eigen-decomposition tests every direction, mixed ones included), and the directions over the
// bounds that may pass as weakly determined: mostly translation, the rotation moving with them
// within its bound, the translation's 1-sigma under the weak bound. Returns whether all of them do.
bool worstDirections(const VerdictInput& in, const VerdictOptions& o, const Matrix6d& split, VerdictResult& v,
                     std::vector<WeakDirection>* weak) {
  Vector6d scale;
  scale << Eigen::Vector3d::Constant(180.0 / M_PI / o.max_sigma_rotation_deg), Eigen::Vector3d::Constant(100.0 / o.max_sigma_translation_cm);
  const auto scaled = [&](const Matrix6d& C) -> Matrix6d {
    const Matrix6d S = scale.asDiagonal() * C * scale.asDiagonal();
    return 0.5 * (S + S.transpose());
  };
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(scaled(v.covariance + split));
  v.worst_direction_ratio = std::sqrt(std::max(0.0, es.eigenvalues()(5)));
  v.worst_direction = es.eigenvectors().col(5);
  if (v.worst_direction_ratio > 1.0 && o.count_refine_shift && !in.refine_shift.isZero(0.0)) {
    const Eigen::SelfAdjointEigenSolver<Matrix6d> es0(scaled(v.covariance + in.covariance_jackknife), Eigen::EigenvaluesOnly);
    v.subsets_disagree = std::sqrt(std::max(0.0, es0.eigenvalues()(5))) <= 1.0;
  }
  bool all_weak = o.weak_sigma_translation_cm > 0.0;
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
    weak->push_back(d);
  }
  return all_weak;
}

Failure unconstrained(const VerdictResult& v, const VerdictOptions& o) {
  static const char* names[6] = {"rotation x", "rotation y", "rotation z", "translation x", "translation y", "translation z"};
  int main_axis = 0;
  v.worst_direction.cwiseAbs().maxCoeff(&main_axis);
  std::string why = "the scene does not constrain the pose: along a direction dominated by " + std::string(names[main_axis]) +
                    " the 1-sigma is " + fmt(v.worst_direction_ratio) + "x the bound (" + fmt(o.max_sigma_rotation_deg) +
                    " deg / " + fmt(o.max_sigma_translation_cm) + " cm)";
  // A translation held too weakly (one sweep of a spinning LiDAR, docs/real-data.md) is worth its
  // number, and the way on. Not "accept it as weakly determined": the degenerate scene's 1.6x
  // comes with a pose 9 cm off (validation.md).
  const Vector6d w = v.worst_direction;
  if (w.tail<3>().squaredNorm() > 0.5)
    why += "; its translation 1-sigma is " + fmt(v.worst_direction_ratio * w.tail<3>().norm() * o.max_sigma_translation_cm) +
           " cm: captures of the rig in other places, calibrated together (mfcalib calibrate CAP1 CAP2 ...), hold it better";
  return {FailureReason::kUnconstrained, why};
}

}  // namespace

VerdictResult judge(const VerdictInput& in, const VerdictOptions& o, const SolverOptions& solver) {
  std::vector<CameraModel> cameras;
  for (const auto& view : in.views) cameras.push_back(view.camera);
  VerdictResult v;
  const ResidualSummary res = summarizeResiduals(in, o, cameras, v);
  poseCovariance(in, o, solver, cameras, res.cells, v);
  std::vector<WeakDirection> weak;
  const Matrix6d split = dataSplit(in, o);
  const bool all_weak = worstDirections(in, o, split, v, &weak);
  perAxisSigma(v.covariance + split + v.covariance_edge_bias, in.run.T, &v.reported_sigma_rotation_deg,
               &v.reported_sigma_translation_cm);

  // Step 4: the decision, the strictest refusal first.
  const FineOutcome& run = in.run;
  if (v.worst_direction_ratio > 1.0 && !all_weak) {
    v.failure = unconstrained(v, o);
    if (v.subsets_disagree) {
      // Say what is over the bounds: the data hold the pose, but not all of them at the same one.
      const Isometry3d before = boxplus(in.run.T, in.refine_shift);
      v.failure.why = "the held-back edges move the pose " + fmt(rotationErrorDeg(before, in.run.T)) + " deg / " +
                      fmt(translationErrorCm(before, in.run.T)) + " cm from where the other edges hold it, " +
                      fmt(v.worst_direction_ratio) + "x the bounds (" + fmt(o.max_sigma_rotation_deg) + " deg / " +
                      fmt(o.max_sigma_translation_cm) + " cm) with the Hessian and the jackknife: the data disagree on the pose";
    }
  } else if (v.match_fraction < o.min_match_fraction) {
    v.failure = {FailureReason::kPoorFit, "only " + fmt(100.0 * v.match_fraction, 3) + "% of the LiDAR edge points in view match an image edge (need " +
                                              fmt(100.0 * o.min_match_fraction, 3) + "%): the pose may have locked onto the wrong edges"};
  } else if (res.rms > o.max_rms_residual_px) {
    v.failure = {FailureReason::kPoorFit, "residuals too large: RMS " + fmt(res.rms) + " px (bound " + fmt(o.max_rms_residual_px) + " px)"};
  } else if (!run.settled()) {
    v.failure = {FailureReason::kMaxIterations, "still moving after " + std::to_string(run.iterations) + " rounds (last change " +
                                                    fmt(run.history.back().rotation_change_deg) + " deg / " +
                                                    fmt(run.history.back().translation_change_cm) + " cm)"};
  } else {
    std::string bounds = "1-sigma within bounds";
    if (v.worst_direction_ratio > 1.0) {
      v.weakly_determined = weak;
      bounds = "1-sigma within bounds except " + std::to_string(weak.size()) + " weakly determined translation direction" +
               (weak.size() > 1 ? "s" : "") + " (1-sigma up to " + fmt(weak.front().sigma_translation_cm) + " cm; bound " +
               fmt(o.max_sigma_translation_cm) + " cm, weak bound " + fmt(o.weak_sigma_translation_cm) + " cm)";
    }
    v.failure = {FailureReason::kNone, "converged after " + std::to_string(run.iterations) + " rounds: " + run.settle + "; " +
                                           std::to_string(run.residuals.size()) + " matches, RMS " + fmt(res.rms) + " px, " + bounds};
  }
  return v;
}

}  // namespace mfcalib::calib
