#pragma once
// Planes inside one voxel, for the depth-continuous edges (after Yuan et al. 2021, the paper's
// ref. [pixel-level]): greedy RANSAC, one plane after the other, each refitted by PCA on its
// inliers. Kept apart from the edge sampler so it can be tested and tuned on its own.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mfcalib::calib {

struct PlaneFitOptions {
  int min_points = 50;            ///< inliers a plane needs (after the PCA refit)
  double thickness = 0.02;        ///< m: largest point-to-plane distance of an inlier
  int max_planes = 4;             ///< planes sought per voxel
  int iterations = 64;            ///< RANSAC hypotheses per plane
  int score_points = 256;         ///< hypotheses are scored on at most this many points (speed)
  void check() const;             ///< throws mfcalib::Error
};

struct VoxelPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit; oriented toward the LiDAR origin
  double offset = 0.0;            ///< plane: normal . p = offset (m)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int inliers = 0;
  double rms = 0.0;               ///< m, RMS point-to-plane distance of the inliers
};

/// Reusable buffers, one per thread, so that the per-voxel work allocates nothing once warm.
struct PlaneFitScratch {
  std::vector<std::uint32_t> candidates;
  std::vector<std::uint32_t> inliers;
  std::vector<std::uint32_t> global;
  std::vector<std::uint8_t> taken;
};

/// Fits up to `max_planes` planes to the points `points[idx[0..n)]`. `seed` fixes the random
/// stream (derive it from the voxel, never from the thread). Appends to `planes`.
void fitVoxelPlanes(const Eigen::Vector3f* points, const std::uint32_t* idx, std::size_t n,
                    const PlaneFitOptions& options, std::uint64_t seed,
                    std::vector<VoxelPlane>& planes, PlaneFitScratch& scratch);

/// Least-squares plane of the points (PCA): returns false when fewer than 3 points or degenerate
/// (all on a line). `extent2` receives the middle eigenvalue (m^2), a measure of 2D spread.
bool fitPlanePca(const Eigen::Vector3f* points, const std::uint32_t* idx, std::size_t n,
                 VoxelPlane& plane, double* extent2 = nullptr);

/// Settings of flatAcrossLine.
struct FlatnessOptions {
  double max_width = 0.3;    ///< m: how far beyond the margin to look
  double min_width = 0.09;   ///< m: a plane reaching less far beyond the margin is unjudged
  double max_bow = 0.002;    ///< m: a smaller bow is flat whatever it implies
  double min_radius = 0.5;   ///< m: curved when the bow implies a smaller radius (significantly)
  double stretch = 0.25;     ///< m: judged separately along the line in stretches this long
  int min_bin_points = 4;    ///< points in each of the three bins
};

enum class Flatness { kFlat, kCurved, kUnjudged };

struct FlatnessScratch {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> reach;
};

/// Is planes[i] flat across the line (x0, dir) lying in it? Its points (within `thickness` of it
/// and of no other plane of the voxel) beyond `margin` (m; where the beam mixes both planes), on
/// the side of the line that holds more of them and out to where 95% of them end, fall in three
/// bins across the line, separately in each `stretch` along it: curved if any stretch is, flat if
/// any is and none curved, else unjudged (too narrow or too sparse). A stretch is curved when the
/// middle bin's mean offset differs from the mean of the outer two (a tilt cancels) by more than
/// max_bow and 3 standard errors, and that bow implies a radius below min_radius. A pole or any
/// convex curved surface fits as planes that bend away across their width.
Flatness flatAcrossLine(const Eigen::Vector3f* points, const std::uint32_t* idx, std::size_t n,
                        const std::vector<VoxelPlane>& planes, std::size_t i, const Eigen::Vector3d& x0,
                        const Eigen::Vector3d& dir, double thickness, double margin, const FlatnessOptions& test,
                        FlatnessScratch& scratch);

/// Angle (rad) that `self` spans across the line (xc, dir) lying in it, seen from the origin (the
/// LiDAR): from the line to where 90% of its points (within `thickness` of it, off `other`) end, on
/// the side holding more of them. A face seen edge-on spans little even when it is wide.
double apparentWidth(const Eigen::Vector3f* points, const std::uint32_t* idx, std::size_t n, const VoxelPlane& self,
                     const VoxelPlane& other, const Eigen::Vector3d& xc, const Eigen::Vector3d& dir, double thickness,
                     std::vector<double>& scratch);

/// SplitMix64: a tiny counter-based generator; hash(seed, i) gives independent streams.
inline std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace mfcalib::calib
