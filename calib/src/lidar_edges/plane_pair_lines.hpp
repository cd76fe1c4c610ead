#pragma once
// Private: the step of the depth-continuous edges (depth_continuous_edges.hpp) that turns each
// voxel's plane pairs into sampled intersection lines (plane_pair_lines.cpp).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/lidar_edges/depth_continuous_edges.hpp"
#include "mfcalib/calib/lidar_edges/voxel_planes.hpp"
#include "lidar_edges/voxel_grid.hpp"

namespace mfcalib::calib {

/// One voxel's edge samples and what happened to its plane pairs.
struct VoxelLineEdges {
  std::vector<LidarEdgePoint> points;  ///< pair order, then along the line
  std::size_t pairs = 0;     ///< pairs inside the angle range
  std::size_t tested = 0;    ///< samples tested for support
  std::size_t curved = 0;    ///< pairs dropped by the flatness test
  std::size_t edge_on = 0;   ///< pairs dropped with a face seen edge-on
  std::size_t unrefitted = 0;  ///< pairs whose planes could not be refitted away from their line
};

/// Lines of plane pairs, sampled inside each voxel, kept where both planes support them.
/// `points`/`intensity`: the subsampled cloud the grid indexes; `planes`: per voxel.
std::vector<VoxelLineEdges> sampleLinesOfPlanePairs(const std::vector<Eigen::Vector3f>& points,
                                                    const std::vector<float>& intensity, const VoxelGrid& grid,
                                                    const std::vector<std::vector<VoxelPlane>>& planes,
                                                    const DepthContinuousOptions& opt);

}  // namespace mfcalib::calib
