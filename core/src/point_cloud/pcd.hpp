#pragma once
// Private: the PCD header, parsed and validated key by key, and the pieces of the PCD body readers
// (the binary bodies are read by our own code; PCL is only a reference in pcd_pcl.cpp).
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "point_cloud/internal.hpp"

namespace mfcalib::detail {

struct PcdField {
  std::string name;  ///< as in FIELDS
  FieldType type = FieldType::kF32;
  std::size_t count = 1;   ///< COUNT: elements per point
  std::size_t offset = 0;  ///< bytes from the start of a packed point
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t point_step = 0;  ///< bytes per packed point
  std::size_t width = 0, height = 0, points = 0;
  PcdEncoding encoding = PcdEncoding::kAscii;
  std::size_t data_offset = 0;  ///< first byte after the DATA line

  /// One column per element: fields with COUNT > 1 become name_0, name_1, ...; "_" is padding.
  std::vector<ColumnSpec> columns() const;
  std::vector<std::string> fieldNames() const;
};

/// The header is read from the first this many bytes of the file (a real header is a few hundred).
constexpr std::size_t kMaxPcdHeaderBytes = std::size_t{1} << 16;
/// Values per point (COUNT summed over the fields) the reader accepts: PCL's widest descriptors
/// (ESF 640, SHOT 352 + 9) fit many times over; a lying header must not make millions of columns.
constexpr std::size_t kMaxPcdColumns = 4096;

/// Parses the header found at the start of `head` (the first bytes of the file). Throws
/// Error(file, "header: ...") naming the problem: inconsistent FIELDS/SIZE/TYPE/COUNT, an unknown
/// TYPE, POINTS != WIDTH*HEIGHT, no x/y/z, an unknown DATA kind, a header without DATA, ...
PcdHeader parsePcdHeader(const std::filesystem::path& file, std::string_view head);

/// The header of a PCD file with these fields (COUNT 1 each), n points (WIDTH n, HEIGHT 1) and
/// DATA `data` ("ascii", "binary", "binary_compressed"): the writers' one spelling of it.
std::string pcdHeaderText(const std::vector<std::pair<std::string, FieldType>>& fields, std::size_t n,
                          const char* data);

/// PCD letter and size for a field type ('F', 4), and back (throws on an invalid pair).
char pcdTypeLetter(FieldType t);

/// Byte offset of every column of columns() inside a packed point.
std::vector<std::size_t> pcdColumnOffsets(const PcdHeader& h);

/// Reads the body of a binary or binary_compressed file whose header is `h` (checked against the
/// file length first): the columns that `options` keeps (pcd_binary.cpp).
PointCloud readPcdBinaryBody(const std::filesystem::path& file, const PcdHeader& h, std::size_t file_size,
                             const PointCloudReadOptions& options);

/// LZF (pcd_lzf.cpp). Decompress returns the number of bytes written to `out`, or 0 when the
/// stream is corrupt or would not fit in `out_len` bytes.
std::size_t lzfDecompress(const unsigned char* in, std::size_t in_len, unsigned char* out, std::size_t out_len);
std::vector<unsigned char> lzfCompress(const unsigned char* in, std::size_t n);

}  // namespace mfcalib::detail
