#pragma once
// Point cloud files. Readers pick the format by extension and check the content:
//   .pcd  ascii, binary, binary_compressed (through PCL; every field is kept)
//   .ply  ascii and binary little/big endian (vertex x y z, intensity/reflectivity/scalar_*, others)
//   .bin  KITTI velodyne: float32 x y z intensity, packed
// Writers: PCD (binary, or ascii) with every field, and binary PLY with an optional colour.
// Non-finite points are dropped by the readers and counted in ReadReport::dropped_non_finite.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib {

struct PointCloudReadReport {
  std::string format;                 ///< "pcd ascii", "pcd binary_compressed", "ply binary_little_endian", "kitti bin"
  std::size_t points_in_file = 0;
  std::size_t dropped_non_finite = 0;
  std::vector<std::string> field_names;  ///< as in the file
};

/// Throws mfcalib::Error("FILE: problem") for a missing, truncated or malformed file.
PointCloud readPointCloud(const std::filesystem::path& file, PointCloudReadReport* report = nullptr);

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };
/// Written atomically (temporary name, then rename).
void writePcd(const std::filesystem::path& file, const PointCloud& cloud,
              PcdEncoding encoding = PcdEncoding::kBinary);
/// Binary little-endian PLY; `rgb` empty or one colour per point.
void writePly(const std::filesystem::path& file, const PointCloud& cloud,
              const std::vector<std::array<std::uint8_t, 3>>& rgb = {});

}  // namespace mfcalib
