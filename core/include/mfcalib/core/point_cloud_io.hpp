#pragma once
// Point cloud files. Readers pick the format by extension and check the content:
//   .pcd  ascii, binary, binary_compressed (our own reader; PCL is not involved)
//   .ply  ascii and binary little/big endian (vertex x y z, intensity/reflectivity/scalar_*, others)
//   .bin  KITTI velodyne: float32 x y z intensity, packed
// Writers: PCD (binary, or ascii) with every field, and binary PLY with an optional colour.
// Non-finite points are dropped by the readers and counted in ReadReport::dropped_non_finite.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib {

struct PointCloudReadReport {
  std::string format;                 ///< "pcd ascii", "pcd binary_compressed", "ply binary_little_endian", "kitti bin"
  std::size_t points_in_file = 0;
  std::size_t dropped_non_finite = 0;  ///< points dropped: coordinates or intensity NaN or infinite
  std::size_t dropped_non_finite_intensity = 0;  ///< of those, points with finite coordinates
  std::vector<std::string> field_names;  ///< as in the file
};

struct PointCloudReadOptions {
  /// The per-point fields to load besides x, y, z (always loaded). Unset: every field. Set: only
  /// these names, as in the file ("intensity" also names the intensity channel whatever the file
  /// calls it; a PCD field with COUNT > 1 is named whole, or as name_0, name_1, ...). Names the
  /// file lacks are ignored. Fields are held as double: on a simulated 7.2 M point Avia cloud the
  /// 12 ground-truth fields take ~700 MB that the calibrator never reads.
  /// Without the intensity channel, points whose intensity is NaN are no longer dropped.
  std::optional<std::vector<std::string>> fields = std::nullopt;
  void check() const;  ///< throws mfcalib::Error for an empty field name
};

/// Throws mfcalib::Error("FILE: problem") for a missing, truncated or malformed file.
PointCloud readPointCloud(const std::filesystem::path& file, PointCloudReadReport* report = nullptr);
PointCloud readPointCloud(const std::filesystem::path& file, const PointCloudReadOptions& options,
                          PointCloudReadReport* report = nullptr);

/// The same PCD file as PCL reads it (every field, non-finite points kept), for the tests and the
/// benchmark that compare our reader with PCL's. Not used by readPointCloud: only a program that
/// calls it links PCL's io library (and, through it, VTK).
PointCloud readPcdWithPcl(const std::filesystem::path& file);

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };
/// Written atomically (temporary name, then rename).
void writePcd(const std::filesystem::path& file, const PointCloud& cloud,
              PcdEncoding encoding = PcdEncoding::kBinary);
/// Binary little-endian PLY; `rgb` empty or one colour per point.
void writePly(const std::filesystem::path& file, const PointCloud& cloud,
              const std::vector<std::array<std::uint8_t, 3>>& rgb = {});
/// The same file as writePly(file, cloud.select(rows), rgb), without the copy: the rows are
/// gathered a block at a time. `rgb` empty or one colour per row.
void writePlyRows(const std::filesystem::path& file, const PointCloud& cloud, const std::vector<std::size_t>& rows,
                  const std::vector<std::array<std::uint8_t, 3>>& rgb = {});
/// The same with 32-bit rows: half the memory for the rows of a large cloud.
void writePlyRows(const std::filesystem::path& file, const PointCloud& cloud, const std::vector<std::uint32_t>& rows,
                  const std::vector<std::array<std::uint8_t, 3>>& rgb = {});

}  // namespace mfcalib
