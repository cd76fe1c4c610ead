#pragma once
// Private: the PCD header, parsed and validated by us before PCL sees the file, because PCL's
// reader trusts the header (it mmaps and copies past the end of truncated files, and prints to
// the console instead of failing cleanly).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "pc_internal.hpp"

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

/// Parses the header found at the start of `head` (the first bytes of the file). Throws
/// Error(file, "header: ...") naming the problem: inconsistent FIELDS/SIZE/TYPE/COUNT, an unknown
/// TYPE, POINTS != WIDTH*HEIGHT, no x/y/z, an unknown DATA kind, a header without DATA, ...
PcdHeader parsePcdHeader(const std::filesystem::path& file, std::string_view head);

/// PCD letter and size for a field type ('F', 4), and back (throws on an invalid pair).
char pcdTypeLetter(FieldType t);

}  // namespace mfcalib::detail
