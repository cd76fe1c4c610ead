#pragma once
// Where the LiDAR simulator's points go (lidar_sim.hpp's LidarPointSink), block by block in pulse
// order: into a PointCloud (CloudSink, what simulateLidar returns without a sink), or straight into
// a binary PCD (PcdSink) so that a 30 s capture is never held whole: 7.2 M points are 0.9 GB as a
// PointCloud (its fields are doubles) and 56 bytes each as PCD rows, written as they come.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mfcalib/core/pcd_stream.hpp"
#include "mfcalib/core/point_cloud.hpp"
#include "mfcalib/sim/lidar_sim.hpp"

namespace mfcalib::sim {

/// The cloud's columns in file order: x y z intensity, then label x0 y0 z0 xs ys zs object echoes
/// return_index channel time with their types (lidar_sim.hpp).
const std::vector<std::pair<std::string, FieldType>>& lidarCloudColumns();

/// Collects the points into a PointCloud with every column of lidarCloudColumns().
class CloudSink : public LidarPointSink {
 public:
  CloudSink();
  void consume(const LidarPoint* points, std::size_t count) override;
  PointCloud take();  ///< the cloud so far; the sink is empty afterwards

 private:
  PointCloud cloud_;
  std::vector<PointField*> columns_;
};

/// Writes the points to a binary PCD as they come: the same bytes as writePcd of the CloudSink's
/// cloud. Keeps what the top view needs (top_view.hpp): x y z and the label, 13 bytes a point.
class PcdSink : public LidarPointSink {
 public:
  /// `path`: the file written (a temporary of writeFileAtomic, say); `name`: the one errors name.
  PcdSink(const std::filesystem::path& path, std::size_t expected_points, const std::filesystem::path& name = {},
          bool keep_top_view = true);
  void consume(const LidarPoint* points, std::size_t count) override;
  void finish();  ///< writes the final header; throws mfcalib::Error
  std::size_t points() const { return writer_.points(); }
  /// Moves out the points and labels kept for the top view.
  void takeTopView(std::vector<Eigen::Vector3f>* xyz, std::vector<std::uint8_t>* labels) {
    *xyz = std::move(xyz_);
    *labels = std::move(labels_);
  }

 private:
  PcdStreamWriter writer_;
  std::vector<unsigned char> rows_;
  bool keep_top_view_;
  std::vector<Eigen::Vector3f> xyz_;
  std::vector<std::uint8_t> labels_;
};

}  // namespace mfcalib::sim
