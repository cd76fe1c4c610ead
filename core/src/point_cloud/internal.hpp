#pragma once
// Private helpers of the point cloud readers and writers (not installed, not API): whole-file
// reading, typed columns of packed records, and a builder that turns named columns into a
// PointCloud (x y z -> points, the intensity column -> intensity, the rest -> fields).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "mfcalib/core/point_cloud.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib::detail {

namespace fs = std::filesystem;

/// File contents in a buffer that is not zero-filled first (for 100+ MB clouds the extra pass
/// and its page faults cost as much as the read itself).
class FileBytes {
 public:
  FileBytes(std::unique_ptr<char[]> buf, std::size_t size) : buf_(std::move(buf)), size_(size) {}
  const char* data() const { return buf_.get(); }
  std::size_t size() const { return size_; }
  std::string_view view() const { return {buf_.get(), size_}; }

 private:
  std::unique_ptr<char[]> buf_;
  std::size_t size_ = 0;
};

/// The whole file (or its first `max_bytes`). Throws Error(file, ...) when it is missing, a
/// folder, unreadable or empty.
FileBytes readFileBytes(const fs::path& file, std::size_t max_bytes = static_cast<std::size_t>(-1));
/// Size in bytes; throws like readFileBytes.
std::size_t fileSizeChecked(const fs::path& file);

/// What the first bytes look like, so that a .pcd holding PLY (or the reverse) gets a clear message.
enum class ContentKind { kPcd, kPly, kOther };
ContentKind sniffContent(std::string_view head);
const char* contentKindName(ContentKind k);

/// Priority of a column name as the intensity channel: 0 "intensity", 1 "reflectivity",
/// 2 "scalar_intensity", 3 "i"; -1 when it is none of them.
int intensityRank(const std::string& name);

/// One column of a table of points: its name in the file and its stored type.
/// Columns named "" or "_" (PCD padding) are skipped.
struct ColumnSpec {
  std::string name;
  FieldType type = FieldType::kF32;
  std::string group;  ///< the PCD field a COUNT > 1 column belongs to (name_0, name_1 of "name"), else ""
};

/// Fills a PointCloud column by column (fast path for packed records) or value by value (text).
/// Columns that PointCloudReadOptions::fields leaves out are skipped (x, y, z never are).
class CloudBuilder {
 public:
  /// Throws Error(file, ...) when x, y or z is missing or a name appears twice. `sized`: every array
  /// gets n values now (for set() and gather()); otherwise n are only reserved until grow(), and fillPacked()
  /// writes the points' pages for the first time (the binary PCD reader, from several threads).
  CloudBuilder(const fs::path& file, const std::vector<ColumnSpec>& columns, std::size_t n,
               const PointCloudReadOptions& options = {}, bool sized = true);

  /// Value `v` of column `c` for point `i`; float columns are rounded to float as the file would.
  void set(std::size_t c, std::size_t i, double v) {
    const Target& t = targets_[c];
    switch (t.kind) {
      case Kind::kX: cloud_.points[i].x() = static_cast<float>(v); break;
      case Kind::kY: cloud_.points[i].y() = static_cast<float>(v); break;
      case Kind::kZ: cloud_.points[i].z() = static_cast<float>(v); break;
      case Kind::kIntensity: cloud_.intensity[i] = static_cast<float>(v); break;
      case Kind::kField:
        cloud_.fields[t.field].values[i] =
            t.type == FieldType::kF32 ? static_cast<double>(static_cast<float>(v)) : v;
        break;
      case Kind::kSkip: break;
    }
  }
  /// Column `c` for all points from packed records: value i at src + i * stride (bytes).
  /// `swap` reverses the byte order (big-endian files on a little-endian host).
  void gather(std::size_t c, const unsigned char* src, std::size_t stride, bool swap) {
    gatherInto(c, src, stride, 0, cloud_.points.size(), swap);
  }
  /// Gives every array n values (not `sized`): the points left uninitialised, the other arrays zeroed.
  void grow(std::size_t n);
  /// Points [begin, begin + m) from packed records, after grow(): column c of point k at
  /// src + k * stride + offsets[c], in host byte order. Disjoint ranges may be filled concurrently.
  void fillPacked(const unsigned char* src, std::size_t stride, const std::vector<std::size_t>& offsets,
                  std::size_t begin, std::size_t m);

  std::size_t columns() const { return targets_.size(); }
  FieldType type(std::size_t c) const { return targets_[c].type; }
  bool skipped(std::size_t c) const { return targets_[c].kind == Kind::kSkip; }
  PointCloud take() { return std::move(cloud_); }

 private:
  enum class Kind { kX, kY, kZ, kIntensity, kField, kSkip };
  struct Target {
    Kind kind = Kind::kSkip;
    FieldType type = FieldType::kF32;
    std::size_t field = 0;
  };
  /// Column c of points [begin, begin + m) from src + k * stride.
  void gatherInto(std::size_t c, const unsigned char* src, std::size_t stride, std::size_t begin, std::size_t m,
                  bool swap);
  std::vector<Target> targets_;
  bool intensity_ = false;  ///< the cloud gets an intensity channel
  PointCloud cloud_;
};

/// Reads one scalar of type `t` stored at `p` (host byte order unless `swap`).
double loadScalar(FieldType t, const unsigned char* p, bool swap);
/// Stores `v` as type `t` at `p` in little-endian order (the caller checked fieldValueFits).
void storeScalar(FieldType t, double v, unsigned char* p);

/// Parses a number at [p, end) (leading '+' allowed, nan/inf accepted); advances p past it.
/// Returns false when the characters are not a number.
bool parseNumber(const char*& p, const char* end, double& v);
/// Shortest text that reads back to the same value of type `t`.
void appendNumber(std::string& out, FieldType t, double v);

/// Drops non-finite points and fills the report: the one place every reader ends.
PointCloud finishRead(PointCloud cloud, const std::string& format, std::size_t points_in_file,
                      std::vector<std::string> field_names, PointCloudReadReport* report);

/// Throws Error(file, ...) unless every value of every field fits its declared type, so that a
/// writer never silently wraps or truncates.
void checkFieldValuesFit(const fs::path& file, const PointCloud& cloud);

/// One column of a file being written: float (xyz, intensity), double (fields) or uint8 (colour)
/// values, i at base[i * stride], stored in the file as `type`.
struct OutColumn {
  std::string name;
  FieldType type = FieldType::kF32;
  const float* f = nullptr;
  const double* d = nullptr;
  const std::uint8_t* u8 = nullptr;
  std::size_t stride = 1;
};
/// x y z, intensity (when present) and every field, after checking that the cloud is consistent,
/// that names are single words that do not clash, and that every value fits its type.
std::vector<OutColumn> outputColumns(const fs::path& file, const PointCloud& cloud);
/// Writes points [begin, begin + n) of column `c` to dst + k * dst_stride, little-endian.
void scatterColumn(const OutColumn& c, std::size_t begin, std::size_t n, unsigned char* dst,
                   std::size_t dst_stride);
/// Appends the text of point i of column `c`.
void appendValue(std::string& out, const OutColumn& c, std::size_t i);

// The format readers, called by readPointCloud after the extension and content checks.
PointCloud readPcd(const fs::path& file, const PointCloudReadOptions& options, PointCloudReadReport* report);
PointCloud readPly(const fs::path& file, const PointCloudReadOptions& options, PointCloudReadReport* report);
PointCloud readKittiBin(const fs::path& file, const PointCloudReadOptions& options, PointCloudReadReport* report);

}  // namespace mfcalib::detail
