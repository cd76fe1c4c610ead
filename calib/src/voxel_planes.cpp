// Greedy RANSAC + PCA planes inside one voxel (voxel_planes.hpp).
#include "mfcalib/calib/voxel_planes.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void PlaneFitOptions::check() const {
  if (min_points < 3) throw Error("PlaneFitOptions", "min_points must be >= 3");
  if (!(thickness > 0.0)) throw Error("PlaneFitOptions", "thickness must be > 0 m");
  if (max_planes < 1) throw Error("PlaneFitOptions", "max_planes must be >= 1");
  if (iterations < 1) throw Error("PlaneFitOptions", "iterations must be >= 1");
  if (score_points < 16) throw Error("PlaneFitOptions", "score_points must be >= 16");
}

bool fitPlanePca(const Eigen::Vector3f* points, const std::uint32_t* idx, std::size_t n,
                 VoxelPlane& plane, double* extent2) {
  if (n < 3) return false;
  // Two passes (mean, then centred covariance) for accuracy far from the origin.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) mean += points[idx[i]].cast<double>();
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = points[idx[i]].cast<double>() - mean;
    cov.noalias() += d * d.transpose();
  }
  cov /= static_cast<double>(n);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  if (!(ev(1) > 1e-12)) return false;           // a line or a point: no plane
  Eigen::Vector3d normal = es.eigenvectors().col(0).normalized();
  if (normal.dot(mean) > 0.0) normal = -normal;  // face the LiDAR origin
  plane.normal = normal;
  plane.offset = normal.dot(mean);
  plane.centroid = mean;
  plane.inliers = static_cast<int>(n);
  plane.rms = std::sqrt(std::max(0.0, ev(0)));
  if (extent2) *extent2 = ev(1);
  return true;
}

namespace {

// Points of `from` within `thickness` of the plane (normal, offset) go to `out`.
void selectInliers(const Eigen::Vector3f* points, const std::uint32_t* idx,
                   const std::vector<std::uint32_t>& from, const Eigen::Vector3d& normal,
                   double offset, double thickness, std::vector<std::uint32_t>& out) {
  out.clear();
  const Eigen::Vector3f nf = normal.cast<float>();
  const float of = static_cast<float>(offset), tf = static_cast<float>(thickness);
  for (std::uint32_t local : from)
    if (std::abs(nf.dot(points[idx[local]]) - of) <= tf) out.push_back(local);
}

}  // namespace

void fitVoxelPlanes(const Eigen::Vector3f* points, const std::uint32_t* idx, std::size_t n,
                    const PlaneFitOptions& options, std::uint64_t seed,
                    std::vector<VoxelPlane>& planes, PlaneFitScratch& scratch) {
  auto& taken = scratch.taken;
  auto& cand = scratch.candidates;
  auto& inl = scratch.inliers;
  taken.assign(n, 0);
  auto& global = scratch.global;  // cloud indices of the inliers, for fitPlanePca
  const double thick = options.thickness;
  const float thick_f = static_cast<float>(thick);

  for (int p = 0; p < options.max_planes; ++p) {
    cand.clear();
    for (std::uint32_t i = 0; i < n; ++i)
      if (!taken[i]) cand.push_back(i);
    if (cand.size() < static_cast<std::size_t>(options.min_points)) break;

    // Hypotheses from 3 random candidates, scored on an evenly strided subset.
    const std::size_t m = std::min<std::size_t>(cand.size(), options.score_points);
    const double stride = static_cast<double>(cand.size()) / static_cast<double>(m);
    std::uint64_t state = splitMix64(seed ^ (0x51ED2701ULL * static_cast<std::uint64_t>(p + 1)));
    int best_score = -1;
    Eigen::Vector3f best_n = Eigen::Vector3f::UnitZ();
    float best_d = 0.f;
    for (int it = 0; it < options.iterations; ++it) {
      std::uint32_t pick[3];
      for (auto& k : pick) {
        state = splitMix64(state);
        k = cand[state % cand.size()];
      }
      const Eigen::Vector3f a = points[idx[pick[0]]];
      Eigen::Vector3f nrm = (points[idx[pick[1]]] - a).cross(points[idx[pick[2]]] - a);
      const float len = nrm.norm();
      if (!(len > 1e-8f)) continue;  // collinear or repeated picks
      nrm /= len;
      const float d = nrm.dot(a);
      int score = 0;
      for (std::size_t j = 0; j < m; ++j) {
        const auto local = cand[static_cast<std::size_t>(static_cast<double>(j) * stride)];
        if (std::abs(nrm.dot(points[idx[local]]) - d) <= thick_f) ++score;
      }
      if (score > best_score) {
        best_score = score;
        best_n = nrm;
        best_d = d;
      }
    }
    if (best_score < 3) break;

    // Inliers of the best hypothesis over all candidates, then two PCA refits.
    VoxelPlane plane;
    Eigen::Vector3d nrm = best_n.cast<double>();
    double off = best_d;
    bool ok = false;
    double extent2 = 0.0;
    for (int refit = 0; refit < 2; ++refit) {
      selectInliers(points, idx, cand, nrm, off, thick, inl);
      if (inl.size() < static_cast<std::size_t>(options.min_points)) break;
      global.resize(inl.size());
      for (std::size_t k = 0; k < inl.size(); ++k) global[k] = idx[inl[k]];
      ok = fitPlanePca(points, global.data(), global.size(), plane, &extent2);
      if (!ok) break;
      nrm = plane.normal;
      off = plane.offset;
    }
    if (!ok) break;
    selectInliers(points, idx, cand, nrm, off, thick, inl);
    // A plane must be a plane: enough inliers and a 2D spread well beyond its thickness
    // (a thin sliver of leftover noise or a pole is not a plane).
    if (inl.size() < static_cast<std::size_t>(options.min_points) ||
        extent2 < 4.0 * thick * thick)
      break;
    plane.inliers = static_cast<int>(inl.size());
    for (std::uint32_t local : inl) taken[local] = 1;
    planes.push_back(plane);
  }
}

}  // namespace mfcalib::calib
