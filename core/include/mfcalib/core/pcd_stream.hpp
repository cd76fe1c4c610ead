#pragma once
// A binary PCD written as its points arrive, for clouds too large to hold whole (the simulator's
// 30 s captures: 7.2 M points of 56 bytes, 0.9 GB as a PointCloud of doubles). The bytes are those
// writePcd would write for the same points (the same header, the same packed rows).
//
// The header holds the point count, unknown until the end: it is written first with the expected
// count and rewritten by finish(); when the final count has another number of digits, the rows are
// moved by that many bytes (one pass over the file, only then).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib {

class PcdStreamWriter {
 public:
  /// Creates (truncates) `path`. `fields`: every column in row order, x y z first (name, type).
  /// `expected_points` only sizes the header's first draft. `name_for_errors` is the file named in
  /// errors (the final name when `path` is a temporary); empty: `path`.
  PcdStreamWriter(const std::filesystem::path& path, std::vector<std::pair<std::string, FieldType>> fields,
                  std::size_t expected_points, const std::filesystem::path& name_for_errors = {});
  ~PcdStreamWriter();
  PcdStreamWriter(const PcdStreamWriter&) = delete;
  PcdStreamWriter& operator=(const PcdStreamWriter&) = delete;

  /// Bytes per packed row (the sum of the fields' sizes).
  std::size_t pointStep() const { return step_; }
  std::size_t points() const { return points_; }
  /// Appends `count` packed rows of pointStep() bytes each, little-endian as the fields' types.
  void append(const unsigned char* rows, std::size_t count);
  /// Writes the final header and closes the file. Throws mfcalib::Error (disk full, ...).
  void finish();

 private:
  void writeAt(std::uint64_t offset, const void* data, std::size_t size);
  std::filesystem::path path_, name_;
  std::vector<std::pair<std::string, FieldType>> fields_;
  std::size_t step_ = 0, points_ = 0, header_size_ = 0;
  int fd_ = -1;
};

}  // namespace mfcalib
