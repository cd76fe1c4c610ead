// readPointCloud: the format comes from the extension and is checked against the content, so a
// mislabelled file gets a message that says what it really is. Also the KITTI .bin reader.
#include "mfcalib/core/point_cloud_io.hpp"

#include <cctype>

#include "mfcalib/core/error.hpp"
#include "point_cloud/internal.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

namespace detail {

// KITTI velodyne scans: packed little-endian float32 x y z reflectance, 16 bytes per point.
PointCloud readKittiBin(const fs::path& file, const PointCloudReadOptions& options, PointCloudReadReport* report) {
  const FileBytes bytes = readFileBytes(file);
  if (bytes.size() % 16 != 0)
    throw Error(file, "KITTI .bin size " + std::to_string(bytes.size()) +
                          " bytes is not a multiple of 16 (float32 x y z intensity per point)");
  const std::size_t n = bytes.size() / 16;
  const std::vector<ColumnSpec> cols = {{"x", FieldType::kF32, ""}, {"y", FieldType::kF32, ""},
                                        {"z", FieldType::kF32, ""}, {"intensity", FieldType::kF32, ""}};
  CloudBuilder b(file, cols, n, options);
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  for (std::size_t c = 0; c < 4; ++c)
    if (!b.skipped(c)) b.gather(c, data + 4 * c, 16, false);
  return finishRead(b.take(), "kitti bin", n, {"x", "y", "z", "intensity"}, report);
}

PointCloud readByExtension(const fs::path& file, const PointCloudReadOptions& options, PointCloudReadReport* report) {
  std::string ext = file.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext != ".pcd" && ext != ".ply" && ext != ".bin")
    throw Error(file, "unknown point cloud extension '" + ext + "' (expected .pcd, .ply or .bin)");
  const ContentKind kind = sniffContent(readFileBytes(file, 4096).view());
  const ContentKind expected = ext == ".pcd"   ? ContentKind::kPcd
                               : ext == ".ply" ? ContentKind::kPly
                                               : ContentKind::kOther;
  if (kind != expected) {
    if (kind != ContentKind::kOther)
      throw Error(file, std::string("the extension says ") + ext.substr(1) + " but the content is " +
                            contentKindName(kind) + " (rename the file)");
    throw Error(file, std::string("not a ") + (ext == ".pcd" ? "PCD" : "PLY") + " file (no " +
                          (ext == ".pcd" ? "VERSION/FIELDS header" : "'ply' magic line") + ")");
  }
  if (ext == ".pcd") return readPcd(file, options, report);
  if (ext == ".ply") return readPly(file, options, report);
  return readKittiBin(file, options, report);
}

}  // namespace detail

void PointCloudReadOptions::check() const {
  if (!fields) return;
  for (const std::string& f : *fields)
    if (f.empty()) throw Error("PointCloudReadOptions", "fields: a field name is empty");
}

PointCloud readPointCloud(const fs::path& file, PointCloudReadReport* report) {
  return readPointCloud(file, PointCloudReadOptions{}, report);
}

PointCloud readPointCloud(const fs::path& file, const PointCloudReadOptions& options, PointCloudReadReport* report) {
  options.check();
  // A header can declare more than fits in memory before any check sees it: std::bad_alloc then
  // still becomes one line naming the file.
  return withFileErrors(file, [&] { return detail::readByExtension(file, options, report); });
}

}  // namespace mfcalib
