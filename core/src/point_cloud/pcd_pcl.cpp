// readPcdWithPcl: PCL's reading of a PCD file, kept only as a reference that the tests and the
// benchmark compare our reader with. It lives in its own object file so that a program that does
// not call it (mfcalib) does not link PCL's io library, which loads VTK and ~60 shared libraries at
// every process start. The header is still validated by us first: PCL trusts it (it mmaps and
// copies past the end of truncated files).
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <mutex>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "point_cloud/pcd.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

namespace {

FieldType fromPcl(const fs::path& file, const pcl::PCLPointField& f) {
  using P = pcl::PCLPointField;
  switch (f.datatype) {
    case P::INT8: return FieldType::kI8;
    case P::UINT8: return FieldType::kU8;
    case P::INT16: return FieldType::kI16;
    case P::UINT16: return FieldType::kU16;
    case P::INT32: return FieldType::kI32;
    case P::UINT32: return FieldType::kU32;
    case P::INT64: return FieldType::kI64;
    case P::UINT64: return FieldType::kU64;
    case P::FLOAT32: return FieldType::kF32;
    case P::FLOAT64: return FieldType::kF64;
    default: break;
  }
  throw Error(file, "PCL reports field '" + f.name + "' with an unknown type " + std::to_string(f.datatype));
}

}  // namespace

PointCloud readPcdWithPcl(const fs::path& file) {
  const detail::PcdHeader h = detail::parsePcdHeader(file, detail::readFileBytes(file, detail::kMaxPcdHeaderBytes).view());
  static std::once_flag quiet;
  std::call_once(quiet, [] { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); });
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  int rc = -1;
  try {
    rc = reader.read(file.string(), blob, origin, orientation, version, 0);
  } catch (const std::exception& e) {
    throw Error(file, std::string("PCL failed to read the data: ") + e.what());
  }
  if (rc != 0) throw Error(file, "PCL could not read the file");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n != h.points) throw Error(file, "PCL read " + std::to_string(n) + " points, the header says " + std::to_string(h.points));
  // Columns from PCL's own description of the layout (offsets, types, counts), not from ours.
  std::vector<detail::ColumnSpec> cols;
  std::vector<std::size_t> offsets;
  for (const pcl::PCLPointField& f : blob.fields) {
    const FieldType t = fromPcl(file, f);
    for (std::uint32_t k = 0; k < f.count; ++k) {
      detail::ColumnSpec c;
      c.type = t;
      c.name = f.count == 1 ? f.name : f.name + "_" + std::to_string(k);
      cols.push_back(c);
      offsets.push_back(f.offset + k * static_cast<std::size_t>(fieldTypeSize(t)));
    }
  }
  if (blob.data.size() != n * blob.point_step) throw Error(file, "PCL returned a body of an unexpected size");
  detail::CloudBuilder b(file, cols, n);
  for (std::size_t c = 0; c < cols.size(); ++c)
    if (!b.skipped(c)) b.gather(c, blob.data.data() + offsets[c], blob.point_step, false);
  return b.take();
}

}  // namespace mfcalib
