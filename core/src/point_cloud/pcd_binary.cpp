// Binary and binary_compressed PCD bodies, read by our own code once the header (pcd_header.cpp)
// and the file length agree.
//
// binary: packed records, read in chunks of a few MB straight into the cloud's arrays. Reading
// the whole body first (as PCL does) costs a second copy of it (400 MB for a 30 s simulated Avia
// capture) and, on this kind of virtual machine, page faults cost as much as the copy.
// binary_compressed: the uint32 compressed and uncompressed sizes, then one LZF block holding the
// fields one after the other (all x, then all y, ...; a COUNT > 1 field keeps its elements
// together per point).
#include <fstream>
#include <memory>

#include "mfcalib/core/error.hpp"
#include "point_cloud/pcd.hpp"

namespace mfcalib::detail {

namespace {

constexpr std::size_t kChunkBytes = 4u << 20;

/// Reads exactly `size` bytes at `offset`, or throws saying what the file lacks.
void readAt(std::ifstream& in, const fs::path& file, std::size_t offset, unsigned char* dst, std::size_t size,
            const char* what) {
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size)
    throw Error(file, std::string("truncated: the file ended while reading ") + what + " (was it changed meanwhile?)");
}

/// The compressed and uncompressed sizes, checked against the header and the file length.
std::pair<std::size_t, std::size_t> compressedSizes(std::ifstream& in, const fs::path& file, const PcdHeader& h,
                                                    std::size_t available) {
  if (available < 8) throw Error(file, "truncated: binary_compressed data has no block sizes");
  std::uint32_t sizes[2] = {0, 0};
  readAt(in, file, h.data_offset, reinterpret_cast<unsigned char*>(sizes), sizeof(sizes), "the block sizes");
  const std::size_t compressed = sizes[0], uncompressed = sizes[1];
  const std::size_t needed = h.points * h.point_step;
  if (uncompressed != needed)
    throw Error(file, "binary_compressed block says " + std::to_string(uncompressed) +
                          " uncompressed bytes, the header implies " + std::to_string(needed));
  if (compressed == 0) throw Error(file, "binary_compressed block is empty");
  if (compressed > available - 8)
    throw Error(file, "truncated: compressed block of " + std::to_string(compressed) + " bytes, only " +
                          std::to_string(available - 8) + " bytes follow the header");
  // LZF expands at most 264 bytes from a 3-byte back-reference: a larger ratio is corruption.
  if (uncompressed > 90 * compressed + 64)
    throw Error(file, "binary_compressed block sizes are implausible (" + std::to_string(compressed) + " -> " +
                          std::to_string(uncompressed) + " bytes)");
  return {compressed, uncompressed};
}

PointCloud readPacked(std::ifstream& in, const fs::path& file, const PcdHeader& h, const PointCloudReadOptions& options) {
  CloudBuilder b(file, h.columns(), h.points, options, false);
  const std::vector<std::size_t> offsets = pcdColumnOffsets(h);
  const std::size_t chunk_points = std::max<std::size_t>(1, kChunkBytes / h.point_step);
  std::unique_ptr<unsigned char[]> buf(new unsigned char[chunk_points * h.point_step]);  // not zero-filled
  for (std::size_t begin = 0; begin < h.points; begin += chunk_points) {
    const std::size_t m = std::min(chunk_points, h.points - begin);
    readAt(in, file, h.data_offset + begin * h.point_step, buf.get(), m * h.point_step, "the binary data");
    b.appendPacked(buf.get(), h.point_step, offsets, m);
  }
  return b.take();
}

PointCloud readCompressed(std::ifstream& in, const fs::path& file, const PcdHeader& h, std::size_t available,
                          const PointCloudReadOptions& options) {
  const auto [compressed, uncompressed] = compressedSizes(in, file, h, available);
  std::unique_ptr<unsigned char[]> packed(new unsigned char[compressed]);
  readAt(in, file, h.data_offset + 8, packed.get(), compressed, "the compressed block");
  std::unique_ptr<unsigned char[]> raw(new unsigned char[uncompressed]);
  if (lzfDecompress(packed.get(), compressed, raw.get(), uncompressed) != uncompressed)
    throw Error(file, "the compressed data is corrupt (LZF decoding failed or gave the wrong size)");
  packed.reset();
  CloudBuilder b(file, h.columns(), h.points, options, true);
  std::size_t column = 0, base = 0;
  for (const PcdField& f : h.fields) {
    const std::size_t size = static_cast<std::size_t>(fieldTypeSize(f.type));
    for (std::size_t k = 0; k < f.count; ++k, ++column)
      if (!b.skipped(column)) b.gather(column, raw.get() + base + k * size, f.count * size, false);
    base += h.points * f.count * size;
  }
  return b.take();
}

}  // namespace

PointCloud readPcdBinaryBody(const fs::path& file, const PcdHeader& h, std::size_t file_size,
                             const PointCloudReadOptions& options) {
  const std::size_t available = file_size - h.data_offset;
  const std::size_t needed = h.points * h.point_step;
  if (h.encoding == PcdEncoding::kBinary && available < needed)
    throw Error(file, "truncated: binary data needs " + std::to_string(needed) + " bytes after the header, the file has " +
                          std::to_string(available));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file, "cannot open for reading");
  return h.encoding == PcdEncoding::kBinary ? readPacked(in, file, h, options)
                                            : readCompressed(in, file, h, available, options);
}

}  // namespace mfcalib::detail
