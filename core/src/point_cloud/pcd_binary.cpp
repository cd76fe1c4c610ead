// Binary and binary_compressed PCD bodies, read by our own code once the header (pcd_header.cpp)
// and the file length agree.
//
// binary: packed records, read in chunks of a few MB straight into the cloud's arrays, on every
// thread. Reading
// the whole body first (as PCL does) costs a second copy of it (400 MB for a 30 s simulated Avia
// capture) and, on this kind of virtual machine, page faults cost as much as the copy.
// binary_compressed: the uint32 compressed and uncompressed sizes, then one LZF block holding the
// fields one after the other (all x, then all y, ...; a COUNT > 1 field keeps its elements
// together per point).
#include <fcntl.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <cerrno>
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

/// Reads exactly `size` bytes at `offset` with pread (safe from several threads on one descriptor).
void preadAt(int fd, const fs::path& file, std::size_t offset, unsigned char* dst, std::size_t size) {
  while (size > 0) {
    const ssize_t got = ::pread(fd, dst, size, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0)
      throw Error(file, "truncated: the file ended while reading the binary data (was it changed meanwhile?)");
    dst += got;
    offset += static_cast<std::size_t>(got);
    size -= static_cast<std::size_t>(got);
  }
}

// The chunks are independent (each fills its own rows), so they are read and gathered on every
// thread: the copy out of the page cache and the first touch of the cloud's pages are the cost,
// and neither needs an order. Each thread keeps one chunk buffer (a fresh one per chunk would be
// faulted in again each time).
PointCloud readPacked(const fs::path& file, const PcdHeader& h, const PointCloudReadOptions& options) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(file, "cannot open for reading");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  CloudBuilder b(file, h.columns(), h.points, options, false);
  b.grow(h.points);
  const std::vector<std::size_t> offsets = pcdColumnOffsets(h);
  const std::size_t chunk_points = std::max<std::size_t>(1, kChunkBytes / h.point_step);
  const std::size_t chunks = (h.points + chunk_points - 1) / chunk_points;
  tbb::enumerable_thread_specific<std::unique_ptr<unsigned char[]>> buffers;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, chunks, 1),
      [&](const tbb::blocked_range<std::size_t>& r) {
        auto& buf = buffers.local();
        if (!buf) buf.reset(new unsigned char[chunk_points * h.point_step]);  // not zero-filled
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
          const std::size_t begin = k * chunk_points, m = std::min(chunk_points, h.points - begin);
          preadAt(fd, file, h.data_offset + begin * h.point_step, buf.get(), m * h.point_step);
          b.fillPacked(buf.get(), h.point_step, offsets, begin, m);
        }
      },
      tbb::simple_partitioner());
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
  if (h.encoding == PcdEncoding::kBinary) return readPacked(file, h, options);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file, "cannot open for reading");
  return readCompressed(in, file, h, available, options);
}

}  // namespace mfcalib::detail
