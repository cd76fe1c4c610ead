#pragma once
// The fine optimisation (Sec. III-D-3): minimise sum_i rho((z_i / sigma_i)^2) over T_camera_lidar with
//   z_i = n_i^T (pi(T (P_i - E_i)) - q_i)                                        (Eq. 9)
// on SE(3), parameterised about the current estimate by the paper's boxplus T = Exp(dT) * T_hat (Eq. 7),
// with Ceres (automatic derivatives through CameraModel::project<T>, distortion included).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

enum class RobustLoss { kNone, kHuber, kCauchy };
std::string robustLossName(RobustLoss l);                ///< "none", "huber", "cauchy"
RobustLoss parseRobustLoss(const std::string& name);     ///< throws mfcalib::Error on unknown names

inline constexpr ChoiceNames<3> kRobustLossNames{"none", "huber", "cauchy"};

struct SolverOptions {
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale = 2.0;
  int max_iterations = 20;
  int num_threads = 2;  // the pose does not depend on it; the cost may, in its last bits
  /// A single sweep of a spinning LiDAR leaves the forward translation almost unobserved; without a
  /// prior it drifts by decimetres and drags yaw with it. Against a 30 s Livox capture (1-sigma
  /// ~0.3 cm) a 10 cm prior weighs ~1e-3 of the data. The reported covariance never includes it.
  double translation_prior_m = 0.10;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.choice("loss", loss, kRobustLossNames, "robust loss on the whitened point-to-line residuals");
    v.option("loss_scale", loss_scale, "sigma", "robust loss scale, in units of each residual's own sigma_i");
    v.option("max_iterations", max_iterations, "iterations", "Levenberg-Marquardt iterations per solve");
    v.option("num_threads", num_threads, "threads", "Ceres evaluation threads");
    v.option("translation_prior_m", translation_prior_m, "m",
             "1-sigma of a Gaussian prior on the translation at the initial guess (0: none); not in the reported covariance");
  }
};

/// One point-to-line residual.
struct LineResidual {
  int camera = 0;                                  ///< index into the camera list (one per capture)
  Eigen::Vector3d P = Eigen::Vector3d::Zero();     ///< P_i - E_i, LiDAR frame, metres
  Eigen::Vector2d q = Eigen::Vector2d::Zero();     ///< point on the image line, px
  Eigen::Vector2d n = Eigen::Vector2d::UnitX();    ///< unit line normal
  double sigma_px = 1.0;                           ///< residual standard deviation (noise model), px
};

struct SolverResult {
  Isometry3d T_camera_lidar = Isometry3d::Identity();
  double initial_cost = 0.0;     ///< Ceres cost (1/2 sum rho) before
  double final_cost = 0.0;       ///< and after
  int iterations = 0;            ///< LM iterations taken
  bool usable = false;           ///< Ceres returned a usable solution
  std::string message;           ///< Ceres's termination message
  Matrix6d JtJ = Matrix6d::Zero();  ///< Gauss-Newton Hessian of the whitened, loss-corrected residuals at the
                                    ///< solution, in the boxplus tangent (rotation, translation)
  double sum_sq_whitened = 0.0;  ///< sum (z_i / sigma_i)^2 at the solution (no loss)
  double time_ms = 0.0;
};

/// One Levenberg-Marquardt solve from T0. Throws mfcalib::Error for bad options or an empty problem.
/// `prior_position`: the centre of the translation prior, the camera's position in the LiDAR frame
/// at the initial guess (T_initial.inverse().translation()), or nullptr for none.
SolverResult solvePose(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                       const Isometry3d& T0, const SolverOptions& options,
                       const Eigen::Vector3d* prior_position = nullptr);

/// z_i (pixels, unweighted) of each residual at T; NaN when the point does not project.
std::vector<double> lineResiduals(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                                  const Isometry3d& T);

/// sum (z_i / sigma_i)^2 over the residuals that project at T (SolverResult::sum_sq_whitened).
double sumSquaredWhitened(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                          const Isometry3d& T);

/// Gauss-Newton Hessian sum_i w_i g_i g_i^T of the whitened residuals at T in the boxplus tangent
/// (central differences of z_i(Exp(d) * T) / sigma_i), with the robust loss's IRLS weights w_i at T.
/// Used for the covariance with residuals whose normals come from the geometry (see verdict).
Matrix6d tangentHessian(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                        const Isometry3d& T, const SolverOptions& options);

/// scale * H^-1 by eigen-decomposition of a tangent Hessian; a numerically null direction
/// (eigenvalue under 1e-14 of the largest) gets `null_inverse` instead of 1/0.
Matrix6d inverseTangentHessian(const Matrix6d& H, double null_inverse, double scale = 1.0);

/// One residual's row of the whitened Jacobian, d(z/sigma)/d(xi) in the Eq. (7) tangent, and the
/// robust loss's IRLS weight at it; `valid` is false where the point does not project.
struct TangentRow {
  Vector6d g = Vector6d::Zero();
  double weight = 0.0;
  bool valid = false;
};

/// The rows tangentHessian sums (sum weight * g g^T), one per residual, in residual order.
std::vector<TangentRow> tangentRows(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                                    const Isometry3d& T, const SolverOptions& options);

/// sum weight * g g^T over the valid rows: tangentHessian of the residuals the rows came from.
Matrix6d hessianOfRows(const std::vector<TangentRow>& rows);

}  // namespace mfcalib::calib
