// Binary PCD written row block by row block (pcd_stream.hpp).
#include "mfcalib/core/pcd_stream.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "mfcalib/core/error.hpp"
#include "point_cloud/pcd.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

PcdStreamWriter::PcdStreamWriter(const fs::path& path, std::vector<std::pair<std::string, FieldType>> fields,
                                 std::size_t expected_points, const fs::path& name_for_errors)
    : path_(path), name_(name_for_errors.empty() ? path : name_for_errors), fields_(std::move(fields)) {
  if (fields_.size() < 3 || fields_[0].first != "x" || fields_[1].first != "y" || fields_[2].first != "z")
    throw Error(name_, "cannot write: a PCD's first fields must be x y z");
  for (const auto& f : fields_) step_ += static_cast<std::size_t>(fieldTypeSize(f.second));
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(name_, std::string("cannot open for writing: ") + std::strerror(errno));
  const std::string header = detail::pcdHeaderText(fields_, expected_points, "binary");
  header_size_ = header.size();
  writeAt(0, header.data(), header.size());
}

PcdStreamWriter::~PcdStreamWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void PcdStreamWriter::writeAt(std::uint64_t offset, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::pwrite(fd_, p, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error(name_, std::string("write failed: ") + (n < 0 ? std::strerror(errno) : "disk full?"));
    p += n;
    size -= static_cast<std::size_t>(n);
    offset += static_cast<std::uint64_t>(n);
  }
}

void PcdStreamWriter::append(const unsigned char* rows, std::size_t count) {
  if (fd_ < 0) throw Error(name_, "cannot write: the PCD is already finished");
  writeAt(header_size_ + static_cast<std::uint64_t>(points_) * step_, rows, count * step_);
  points_ += count;
}

void PcdStreamWriter::finish() {
  if (fd_ < 0) throw Error(name_, "cannot write: the PCD is already finished");
  const std::string header = detail::pcdHeaderText(fields_, points_, "binary");
  const std::uint64_t body = static_cast<std::uint64_t>(points_) * step_;
  if (header.size() != header_size_) {
    // The count has another number of digits than the draft's: move the rows (from the end when
    // they move towards it, so that nothing is overwritten before it is read).
    const std::size_t chunk = std::size_t{1} << 22;
    std::vector<char> buf(chunk);
    const bool forward = header.size() > header_size_;
    const std::uint64_t blocks = (body + chunk - 1) / chunk;
    for (std::uint64_t k = 0; k < blocks; ++k) {
      const std::uint64_t b = forward ? blocks - 1 - k : k;
      const std::uint64_t begin = b * chunk, size = std::min<std::uint64_t>(chunk, body - begin);
      std::size_t got = 0;
      while (got < size) {
        const ssize_t n = ::pread(fd_, buf.data() + got, size - got, static_cast<off_t>(header_size_ + begin + got));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw Error(name_, std::string("cannot read back: ") + (n < 0 ? std::strerror(errno) : "short file"));
        got += static_cast<std::size_t>(n);
      }
      writeAt(header.size() + begin, buf.data(), size);
    }
    if (::ftruncate(fd_, static_cast<off_t>(header.size() + body)) != 0)
      throw Error(name_, std::string("write failed: ") + std::strerror(errno));
    header_size_ = header.size();
  }
  writeAt(0, header.data(), header.size());
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw Error(name_, std::string("write failed: ") + std::strerror(errno));
}

}  // namespace mfcalib
