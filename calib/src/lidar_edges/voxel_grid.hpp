#pragma once
// Private: the voxel grid of the depth-continuous edges (depth_continuous_edges.hpp): which points
// each occupied voxel holds, a point near a face belonging to the neighbour too (voxel_grid.cpp).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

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

/// The grid of voxels of side `v` (m) over `points`; a point within `margin` (m) of a face, edge or
/// corner also belongs to the voxels across it. Coordinates must be within kVoxelKeyLimit voxels of
/// the origin. The same grid for any thread count.
VoxelGrid buildVoxelGrid(const std::vector<Eigen::Vector3f>& points, double v, double margin);

}  // namespace mfcalib::calib
