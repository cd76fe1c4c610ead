// kappa-NN line fit and gating of LiDAR-image edge pairs (see matcher.hpp; paper Sec. III-D-1).
#include "mfcalib/calib/registration/matcher.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "mfcalib/calib/registration/noise_model.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void MatcherOptions::check() const {
  if (kappa < 3 || kappa > 64) throw Error("matcher: kappa must be in [3, 64]");
  if (!(max_line_ratio > 0.0 && max_line_ratio <= 1.0)) throw Error("matcher: max_line_ratio must be in (0, 1]");
  if (!(min_line_extent_px >= 0.0)) throw Error("matcher: min_line_extent_px must be >= 0");
  if (!(max_angle_deg > 0.0 && max_angle_deg <= 90.0)) throw Error("matcher: max_angle_deg must be in (0, 90]");
  if (!(border_margin_px >= 0.0)) throw Error("matcher: border_margin_px must be >= 0");
}

MatchResult matchEdges(const std::vector<MatchPoint>& points, const CameraModel& camera, const ImageEdges& edges,
                       const Isometry3d& T, double max_distance_px, const MatcherOptions& options) {
  options.check();
  MatchResult result;
  const int k = options.kappa;
  std::vector<int> idx(static_cast<std::size_t>(k));
  std::vector<double> d2(static_cast<std::size_t>(k));
  const double search_radius = max_distance_px + k;  // the kappa pixels spread about kappa/2 along the line
  const double cos_max = std::cos(options.max_angle_deg * M_PI / 180.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MatchPoint& mp = points[i];
    MatchCounts& c = result.counts[static_cast<int>(mp.type)];
    ++c.points;
    const Eigen::Vector3d Pc = T * mp.P;
    if (!camera.inValidRegion(Pc, options.border_margin_px)) {
      ++c.outside;
      continue;
    }
    bool ok = false;
    const Eigen::Vector2d p = camera.project(Pc, &ok);
    if (!ok) {
      ++c.outside;
      continue;
    }
    const int found = edges.index.knn(p, k, search_radius, idx.data(), d2.data());
    if (found < k) {
      ++c.no_neighbours;
      continue;
    }
    // PCA of the neighbours: the major axis is the line, the minor one its normal n_i.
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int j = 0; j < k; ++j) mean += edges.index.point(idx[static_cast<std::size_t>(j)]);
    mean /= k;
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (int j = 0; j < k; ++j) {
      const Eigen::Vector2d d = edges.index.point(idx[static_cast<std::size_t>(j)]) - mean;
      C += d * d.transpose();
    }
    C /= k;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    const double lmin = std::max(0.0, es.eigenvalues()(0)), lmax = es.eigenvalues()(1);
    if (!(lmax > 0.0) || lmin > options.max_line_ratio * lmax || std::sqrt(lmax) < options.min_line_extent_px) {
      ++c.not_line;
      continue;
    }
    const Eigen::Vector2d n = es.eigenvectors().col(0);
    const Eigen::Vector2d line_dir = es.eigenvectors().col(1);
    // The LiDAR edge's 3D direction, projected into the image, must run along the image line.
    if (mp.direction.squaredNorm() > 0.5) {
      Eigen::Matrix<double, 2, 3> J;
      if (projectionJacobian(camera, Pc, &J)) {
        const Eigen::Vector2d d_img = J * (T.linear() * mp.direction);
        const double len = d_img.norm();
        // A direction nearly along the viewing ray projects to almost nothing: no test possible.
        if (len > 0.05 * J.norm() && std::abs(d_img.dot(line_dir)) / len < cos_max) {
          ++c.direction;
          continue;
        }
      }
    }
    const double dist = n.dot(p - mean);
    if (std::abs(dist) > max_distance_px) {
      ++c.too_far;
      continue;
    }
    EdgeMatch m;
    m.point = static_cast<int>(i);
    m.type = mp.type;
    m.q = mean;
    m.n = n;
    m.distance_px = dist;
    result.matches.push_back(m);
    ++c.matched;
  }
  return result;
}

}  // namespace mfcalib::calib
