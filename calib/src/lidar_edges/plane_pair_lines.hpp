#pragma once
// Private: the voxel grid of the depth-continuous edges (depth_continuous_edges.hpp) and their
// step that turns each voxel's plane pairs into sampled intersection lines (plane_pair_lines.cpp).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/depth_continuous_edges.hpp"
#include "mfcalib/calib/lidar_edges/voxel_planes.hpp"

namespace mfcalib::calib {

// 21 bits per axis, offset so that negative voxel coordinates pack too (+-1e6 voxels).
constexpr std::int64_t kVoxelKeyOffset = 1 << 20;
constexpr std::int64_t kVoxelKeyLimit = (1 << 20) - 2;
inline std::uint64_t packVoxelKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kVoxelKeyOffset) << 42) |
         (static_cast<std::uint64_t>(y + kVoxelKeyOffset) << 21) |
         static_cast<std::uint64_t>(z + kVoxelKeyOffset);
}
inline Eigen::Vector3i unpackVoxelKey(std::uint64_t k) {
  const auto m = (std::uint64_t{1} << 21) - 1;
  return {static_cast<int>(static_cast<std::int64_t>((k >> 42) & m) - kVoxelKeyOffset),
          static_cast<int>(static_cast<std::int64_t>((k >> 21) & m) - kVoxelKeyOffset),
          static_cast<int>(static_cast<std::int64_t>(k & m) - kVoxelKeyOffset)};
}

/// The occupied voxels in key order; a point near a face belongs to the neighbour too.
struct VoxelGrid {
  std::vector<std::uint64_t> keys;      ///< ascending
  std::vector<std::size_t> begin;       ///< voxel i owns members[begin[i] .. begin[i + 1]); size() + 1 entries
  std::vector<std::uint32_t> members;   ///< point indices, grouped by voxel, ascending within one
  std::size_t size() const { return keys.size(); }
  std::size_t count(std::size_t i) const { return begin[i + 1] - begin[i]; }
  const std::uint32_t* membersOf(std::size_t i) const { return members.data() + begin[i]; }
};

/// One voxel's edge samples and what happened to its plane pairs.
struct VoxelLineEdges {
  std::vector<LidarEdgePoint> points;  ///< pair order, then along the line
  std::size_t pairs = 0;     ///< pairs inside the angle range
  std::size_t tested = 0;    ///< samples tested for support
  std::size_t curved = 0;    ///< pairs dropped by the flatness test
  std::size_t edge_on = 0;   ///< pairs dropped with a face seen edge-on
};

/// Lines of plane pairs, sampled inside each voxel, kept where both planes support them.
/// `points`/`intensity`: the subsampled cloud the grid indexes; `planes`: per voxel.
std::vector<VoxelLineEdges> sampleLinesOfPlanePairs(const std::vector<Eigen::Vector3f>& points,
                                                    const std::vector<float>& intensity, const VoxelGrid& grid,
                                                    const std::vector<std::vector<VoxelPlane>>& planes,
                                                    const DepthContinuousOptions& opt);

}  // namespace mfcalib::calib
