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
  int min_points = 50;
  double thickness = 0.02;
  int max_planes = 4;
  int iterations = 64;
  int score_points = 256;  // speed
  void check() const;      ///< throws mfcalib::Error
  template <class V>
  void visit(V& v) {
    v.option("min_points", min_points, "points", "inliers a plane needs (after its PCA refit)");
    v.option("thickness", thickness, "m", "largest point-to-plane distance of an inlier");
    v.option("max_planes", max_planes, "planes", "planes sought per voxel");
    v.option("iterations", iterations, "hypotheses", "RANSAC hypotheses per plane");
    v.option("score_points", score_points, "points", "hypotheses are scored on at most this many points");
  }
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
  double max_width = 0.3;
  double min_width = 0.09;
  double max_bow = 0.002;
  double min_radius = 0.5;
  double stretch = 0.25;
  int min_bin_points = 4;
  template <class V>
  void visit(V& v) {
    v.option("max_width", max_width, "m", "how far beyond the refit margin a plane is looked at");
    v.option("min_width", min_width, "m", "a plane reaching less far beyond the margin is not judged (and fails the test)");
    v.option("max_bow", max_bow, "m", "a smaller bow is flat whatever radius it implies");
    v.option("min_radius", min_radius, "m", "curved when the bow implies a significantly smaller radius");
    v.option("stretch", stretch, "m", "the line is judged in stretches this long");
    v.option("min_bin_points", min_bin_points, "points", "points needed in each of the three bins across the line");
  }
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
