// Ceres point-to-line optimisation on SE(3) (see solver.hpp; paper Eqs. 7 and 9).
#include "mfcalib/calib/registration/solver.hpp"

#include <Eigen/Eigenvalues>

#include <ceres/ceres.h>

#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "mfcalib/core/error.hpp"
#include "mfcalib/calib/registration/noise_model.hpp"
#include "mfcalib/calib/registration/se3_manifold.hpp"

namespace mfcalib::calib {

std::string robustLossName(RobustLoss l) {
  switch (l) {
    case RobustLoss::kNone: return "none";
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
  }
  return "none";
}

RobustLoss parseRobustLoss(const std::string& name) {
  if (name == "none") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  throw Error("solver: unknown robust loss '" + name + "' (known: none, huber, cauchy)");
}

void SolverOptions::check() const {
  if (!(loss_scale > 0.0)) throw Error("solver: loss_scale must be > 0");
  if (max_iterations < 1 || max_iterations > 1000) throw Error("solver: max_iterations must be in [1, 1000]");
  if (num_threads < 1 || num_threads > 256) throw Error("solver: num_threads must be in [1, 256]");
  if (!(translation_prior_m >= 0.0)) throw Error("solver: translation_prior_m must be >= 0 m (0: no prior)");
}

namespace {

// z_i / sigma_i with z_i of Eq. (9); P is already bias-corrected (P_i - E_i). The Jacobian is
// written out rather than differentiated by Ceres' Jets over all 7 parameters: the projection's
// 2x3 Jacobian from projectionJacobian (Jets of 3), the rest the chain rule through Eigen's
// q * P = P + 2w (v x P) + 2 v x (v x P), the values automatic differentiation of the same
// expression gave up to rounding (open: 3.08 -> 2.78 s, docs/performance.md).
class LineCost final : public ceres::SizedCostFunction<1, 7> {
 public:
  LineCost(const LineResidual& r, const CameraModel* cam) : res_(r), camera_(cam) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* x = parameters[0];
    const Eigen::Quaterniond q(x[3], x[0], x[1], x[2]);
    const Eigen::Vector3d Pc = q * res_.P + Eigen::Vector3d(x[4], x[5], x[6]);
    const bool jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> Jp;
    // Behind the camera: Ceres rejects the step.
    if (jacobian ? !projectionJacobian(*camera_, Pc, &Jp, &uv) : !camera_->project(Pc.data(), uv.data())) return false;
    residuals[0] = (res_.n.x() * (uv.x() - res_.q.x()) + res_.n.y() * (uv.y() - res_.q.y())) / res_.sigma_px;
    if (!jacobian) return true;
    // d r / d Pc = n^T J_pi / sigma.
    const Eigen::RowVector3d g = (res_.n.x() * Jp.row(0) + res_.n.y() * Jp.row(1)) * (1.0 / res_.sigma_px);
    const Eigen::Vector3d v(x[0], x[1], x[2]), P = res_.P;
    const double w = x[3];
    // d (q * P) / d v = -2w [P]x + 2 ((v.P) I + v P^T - 2 P v^T);  d (q * P) / d w = 2 v x P.
    Eigen::Matrix3d dv = 2.0 * (v.dot(P) * Eigen::Matrix3d::Identity() + v * P.transpose() - 2.0 * P * v.transpose());
    dv -= 2.0 * w * skew(P);
    const Eigen::RowVector3d jv = g * dv;
    double* J = jacobians[0];
    J[0] = jv[0];
    J[1] = jv[1];
    J[2] = jv[2];
    J[3] = g.dot(2.0 * v.cross(P));
    J[4] = g[0];
    J[5] = g[1];
    J[6] = g[2];
    return true;
  }

 private:
  LineResidual res_;
  const CameraModel* camera_;
};

// (c - c_prior) / sigma, c = -R^T t the camera's position in the LiDAR frame: the translation
// prior (SolverOptions::translation_prior_m). On the position, not on t_camera_lidar, which also
// moves when the rotation does (a 3 deg turn shifts it by 3 cm at a 0.6 m baseline).
struct TranslationPrior {
  Eigen::Vector3d centre;
  double sigma;
  template <typename T>
  bool operator()(const T* x, T* residual) const {
    const Eigen::Quaternion<T> q(x[3], x[0], x[1], x[2]);
    const Eigen::Matrix<T, 3, 1> c = -(q.conjugate() * Eigen::Matrix<T, 3, 1>(x[4], x[5], x[6]));
    for (int k = 0; k < 3; ++k) residual[k] = (c[k] - T(centre[k])) / T(sigma);
    return true;
  }
};

}  // namespace

std::vector<double> lineResiduals(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                                  const Isometry3d& T) {
  std::vector<double> out(residuals.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    const auto& r = residuals[i];
    bool ok = false;
    const Eigen::Vector2d uv = cameras[static_cast<std::size_t>(r.camera)].project(T * r.P, &ok);
    if (ok) out[i] = r.n.dot(uv - r.q);
  }
  return out;
}

SolverResult solvePose(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                       const Isometry3d& T0, const SolverOptions& options, const Eigen::Vector3d* prior_position) {
  options.check();
  if (residuals.empty()) throw Error("solver: no residuals");
  const auto t0 = std::chrono::steady_clock::now();
  double x[7];
  poseToParams(T0, x);

  ceres::Problem::Options popts;
  popts.manifold_ownership = ceres::TAKE_OWNERSHIP;
  popts.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;  // one loss shared by all blocks
  ceres::Problem problem(popts);
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.loss == RobustLoss::kHuber) loss = std::make_unique<ceres::HuberLoss>(options.loss_scale);
  if (options.loss == RobustLoss::kCauchy) loss = std::make_unique<ceres::CauchyLoss>(options.loss_scale);
  for (const auto& r : residuals) {
    if (r.camera < 0 || static_cast<std::size_t>(r.camera) >= cameras.size()) throw Error("solver: residual camera index out of range");
    if (!(r.sigma_px > 0.0)) throw Error("solver: residual sigma must be > 0");
    auto* cost = new LineCost(r, &cameras[static_cast<std::size_t>(r.camera)]);
    problem.AddResidualBlock(cost, loss.get(), x);
  }
  if (prior_position && options.translation_prior_m > 0.0) {
    auto* prior = new ceres::AutoDiffCostFunction<TranslationPrior, 3, 7>(
        new TranslationPrior{*prior_position, options.translation_prior_m});
    problem.AddResidualBlock(prior, nullptr, x);
  }
  problem.SetManifold(x, new Se3LeftManifold);

  ceres::Solver::Options sopts;
  sopts.linear_solver_type = ceres::DENSE_QR;
  sopts.max_num_iterations = options.max_iterations;
  sopts.num_threads = options.num_threads;
  sopts.function_tolerance = 1e-10;
  sopts.parameter_tolerance = 1e-10;
  sopts.gradient_tolerance = 1e-12;
  sopts.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(sopts, &problem, &summary);

  SolverResult result;
  result.T_camera_lidar = paramsToPose(x);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.usable = summary.IsSolutionUsable();
  result.message = summary.message;

  // Gauss-Newton Hessian in the tangent space (Ceres applies the manifold and the loss's correction).
  ceres::Problem::EvaluateOptions eopts;
  eopts.num_threads = options.num_threads;
  double cost = 0.0;
  std::vector<double> res_values;
  ceres::CRSMatrix J;
  problem.Evaluate(eopts, &cost, &res_values, nullptr, &J);
  Matrix6d H = Matrix6d::Zero();
  for (int row = 0; row < J.num_rows; ++row) {
    Vector6d g = Vector6d::Zero();
    for (int k = J.rows[static_cast<std::size_t>(row)]; k < J.rows[static_cast<std::size_t>(row) + 1]; ++k)
      g[J.cols[static_cast<std::size_t>(k)]] = J.values[static_cast<std::size_t>(k)];
    H += g * g.transpose();
  }
  result.JtJ = H;
  result.sum_sq_whitened = sumSquaredWhitened(residuals, cameras, result.T_camera_lidar);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

double sumSquaredWhitened(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                          const Isometry3d& T) {
  const std::vector<double> z = lineResiduals(residuals, cameras, T);
  double sum = 0.0;
  for (std::size_t i = 0; i < z.size(); ++i)
    if (std::isfinite(z[i])) sum += (z[i] / residuals[i].sigma_px) * (z[i] / residuals[i].sigma_px);
  return sum;
}

Matrix6d inverseTangentHessian(const Matrix6d& H, double null_inverse, double scale) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (H + H.transpose()));
  const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
  Vector6d inv;
  for (int i = 0; i < 6; ++i) {
    const double l = es.eigenvalues()(i);
    inv(i) = l > 1e-14 * lmax ? 1.0 / l : null_inverse;
  }
  return scale * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

std::vector<TangentRow> tangentRows(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                                    const Isometry3d& T, const SolverOptions& options) {
  const double h = 1e-6;  // rad / m: well inside the linear range, well above rounding
  std::array<Isometry3d, 12> Ts;
  for (int c = 0; c < 6; ++c) {
    Vector6d d = Vector6d::Zero();
    d[c] = h;
    Ts[static_cast<std::size_t>(2 * c)] = boxplus(T, d);
    Ts[static_cast<std::size_t>(2 * c + 1)] = boxplus(T, -d);
  }
  const std::vector<double> z0 = lineResiduals(residuals, cameras, T);
  std::vector<TangentRow> rows(residuals.size());
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    const LineResidual& r = residuals[i];
    const CameraModel& cam = cameras[static_cast<std::size_t>(r.camera)];
    if (!std::isfinite(z0[i])) continue;
    TangentRow& row = rows[i];
    bool ok = true;
    for (int c = 0; c < 6 && ok; ++c) {
      bool okp = false, okm = false;
      const Eigen::Vector2d up = cam.project(Ts[static_cast<std::size_t>(2 * c)] * r.P, &okp);
      const Eigen::Vector2d um = cam.project(Ts[static_cast<std::size_t>(2 * c + 1)] * r.P, &okm);
      ok = okp && okm;
      row.g[c] = r.n.dot(up - um) / (2.0 * h) / r.sigma_px;
    }
    if (!ok) continue;
    // IRLS weight of the robust loss at this residual (rho'(s) for s = (z / sigma)^2).
    const double s = (z0[i] / r.sigma_px) * (z0[i] / r.sigma_px), a2 = options.loss_scale * options.loss_scale;
    row.weight = 1.0;
    if (options.loss == RobustLoss::kHuber && s > a2) row.weight = std::sqrt(a2 / s);
    if (options.loss == RobustLoss::kCauchy) row.weight = 1.0 / (1.0 + s / a2);
    row.valid = true;
  }
  return rows;
}

Matrix6d hessianOfRows(const std::vector<TangentRow>& rows) {
  Matrix6d H = Matrix6d::Zero();
  for (const TangentRow& row : rows)
    if (row.valid) H += row.weight * row.g * row.g.transpose();
  return H;
}

Matrix6d tangentHessian(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                        const Isometry3d& T, const SolverOptions& options) {
  return hessianOfRows(tangentRows(residuals, cameras, T, options));
}

}  // namespace mfcalib::calib
