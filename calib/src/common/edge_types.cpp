// Names and counts for the LiDAR edge types (edge_types.hpp).
#include "mfcalib/calib/common/edge_types.hpp"

#include <algorithm>

namespace mfcalib::calib {

std::string edgeTypeName(EdgeType t) {
  switch (t) {
    case EdgeType::kDepthContinuous: return "depth_continuous";
    case EdgeType::kDepthDiscontinuous: return "depth_discontinuous";
    case EdgeType::kIntensity: return "intensity";
  }
  return "unknown";
}

std::size_t LidarEdges::count(EdgeType t) const {
  return static_cast<std::size_t>(std::count_if(
      points.begin(), points.end(), [t](const LidarEdgePoint& p) { return p.type == t; }));
}

}  // namespace mfcalib::calib
