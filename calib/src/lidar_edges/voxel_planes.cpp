// Greedy RANSAC + PCA planes inside one voxel (voxel_planes.hpp).
#include "mfcalib/calib/lidar_edges/voxel_planes.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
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

namespace {

// One stretch of the line: (t, u, d) of the plane's points there, u = distance across the line.
Flatness judgeStretch(std::vector<Eigen::Vector3d>::iterator first, std::vector<Eigen::Vector3d>::iterator last,
                      double margin, const FlatnessOptions& test, std::vector<double>& reach) {
  // The side of the line that holds more of the plane, and how far the plane reaches on it.
  std::ptrdiff_t positive = 0;
  for (auto it = first; it != last; ++it) positive += it->y() > 0.0 ? 1 : -1;
  const double side = positive >= 0 ? 1.0 : -1.0;
  reach.clear();
  for (auto it = first; it != last; ++it)
    if (it->y() * side > 0.0) reach.push_back(std::abs(it->y()));
  if (reach.size() < 3 * static_cast<std::size_t>(test.min_bin_points)) return Flatness::kUnjudged;
  const auto q = reach.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(reach.size() - 1));
  std::nth_element(reach.begin(), q, reach.end());
  const double extent = *q - margin;
  if (extent < test.min_width) return Flatness::kUnjudged;  // too narrow: a skirting board, a kerb face
  const double h = extent / 3.0;
  double count[3] = {0, 0, 0}, sum[3] = {0, 0, 0}, sum_sq[3] = {0, 0, 0};
  for (auto it = first; it != last; ++it) {
    const double a = it->y() * side - margin;
    if (a < 0.0 || a >= extent) continue;
    const int k = std::min(2, static_cast<int>(a / h));
    count[k] += 1.0;
    sum[k] += it->z();
    sum_sq[k] += it->z() * it->z();
  }
  double mean[3], var_of_mean[3];
  for (int k = 0; k < 3; ++k) {
    if (count[k] < test.min_bin_points) return Flatness::kUnjudged;
    mean[k] = sum[k] / count[k];
    var_of_mean[k] = std::max(0.0, sum_sq[k] / count[k] - mean[k] * mean[k]) / count[k];
  }
  // Three bins h apart on a surface of radius r bow by h^2 / (2 r); a tilt cancels.
  const double bow = std::abs(mean[1] - 0.5 * (mean[0] + mean[2]));
  const double se = std::sqrt(var_of_mean[1] + 0.25 * (var_of_mean[0] + var_of_mean[2]));
  const bool curved = bow > test.max_bow && bow > 3.0 * se && h * h / (2.0 * bow) < test.min_radius;
  return curved ? Flatness::kCurved : Flatness::kFlat;
}

}  // namespace

Flatness flatAcrossLine(const Eigen::Vector3f* points, const std::uint32_t* idx, std::size_t n,
                        const std::vector<VoxelPlane>& planes, std::size_t i, const Eigen::Vector3d& x0,
                        const Eigen::Vector3d& dir, double thickness, double margin, const FlatnessOptions& test,
                        FlatnessScratch& scratch) {
  const VoxelPlane& plane = planes[i];
  const Eigen::Vector3d across = dir.cross(plane.normal).normalized();  // in the plane, off the line
  auto& pts = scratch.points;  // (along the line t, across u, offset from the plane d)
  pts.clear();
  for (std::size_t m = 0; m < n; ++m) {
    const Eigen::Vector3d p = points[idx[m]].cast<double>();
    const double d = plane.normal.dot(p) - plane.offset;
    if (std::abs(d) > thickness) continue;
    // Not where another plane of the voxel is (a floor crossing a pole's plane is flat and wide).
    bool elsewhere = false;
    for (std::size_t k = 0; k < planes.size() && !elsewhere; ++k)
      elsewhere = k != i && std::abs(planes[k].normal.dot(p) - planes[k].offset) <= thickness;
    if (elsewhere) continue;
    const double u = across.dot(p - x0);
    if (std::abs(u) >= margin && std::abs(u) < margin + test.max_width) pts.emplace_back(dir.dot(p - x0), u, d);
  }
  // Judged stretch by stretch along the line: points of the plane's band that belong to something
  // else (the ground where a pole stands) stay in their own stretch.
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.x() < b.x(); });
  bool any_flat = false;
  for (auto first = pts.begin(); first != pts.end();) {
    const double stop = first->x() + test.stretch;
    auto last = first;
    while (last != pts.end() && last->x() < stop) ++last;
    const Flatness f = judgeStretch(first, last, margin, test, scratch.reach);
    if (f == Flatness::kCurved) return f;
    any_flat = any_flat || f == Flatness::kFlat;
    first = last;
  }
  return any_flat ? Flatness::kFlat : Flatness::kUnjudged;
}

// Why (see voxel_planes.hpp for what): the side of a column seen at 86 degrees
// of incidence is 3 px wide in the image, its crease with the front face and the column's
// silhouette behind it fall within the match distance of each other, and the crease, lit like the
// front, has little image edge of its own (measured on the facade scene: 320 crease points 3.2 px
// off, the largest bias of that capture).
double apparentWidth(const Eigen::Vector3f* pts, const std::uint32_t* idx, std::size_t n,
                     const VoxelPlane& self, const VoxelPlane& other, const Eigen::Vector3d& xc,
                     const Eigen::Vector3d& dir, double thick, std::vector<double>& reach) {
  Eigen::Vector3d across = self.normal.cross(dir).normalized();
  reach.clear();
  int positive = 0;
  for (std::size_t m = 0; m < n; ++m) {
    const Eigen::Vector3d p = pts[idx[m]].cast<double>();
    if (std::abs(self.normal.dot(p) - self.offset) > thick || std::abs(other.normal.dot(p) - other.offset) <= thick)
      continue;
    const double t = across.dot(p - xc);
    reach.push_back(t);
    positive += t > 0.0 ? 1 : 0;
  }
  if (reach.empty()) return 0.0;
  if (2 * positive < static_cast<int>(reach.size())) {
    across = -across;
    for (double& t : reach) t = -t;
  }
  const auto q = reach.begin() + static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(reach.size() - 1));
  std::nth_element(reach.begin(), q, reach.end());
  if (!(*q > 0.0)) return 0.0;
  const Eigen::Vector3d far = xc + *q * across;
  return std::acos(std::clamp(xc.normalized().dot(far.normalized()), -1.0, 1.0));
}

}  // namespace mfcalib::calib
