#include "import/wire.hpp"

#include <cstring>

#include "mfcalib/core/error.hpp"

namespace mfcalib::bag {

WireReader::WireReader(const std::uint8_t* data, std::size_t size, Dialect dialect)
    : data_(data), size_(size), dialect_(dialect) {
  if (dialect_ != Dialect::kCdr) return;
  if (size_ < 4) throw Error("message of " + std::to_string(size_) + " bytes has no CDR encapsulation header");
  // Byte 1 is the representation: 0 big-endian CDR, 1 little-endian CDR (others: XCDR2 and PL_CDR).
  if (data_[0] != 0 || data_[1] > 1) throw Error("message is not in plain CDR (encapsulation " + std::to_string(data_[0]) + " " + std::to_string(data_[1]) + ")");
  if (data_[1] == 0) throw Error("message is big-endian CDR, which is not read");
  pos_ = origin_ = 4;
}

void WireReader::need(std::size_t n) const {
  if (n > size_ - pos_)
    throw Error("message ends early: " + std::to_string(n) + " bytes wanted at offset " + std::to_string(pos_) + " of " +
                std::to_string(size_) + " (the bag's type does not match its data)");
}

void WireReader::align(std::size_t n) {
  if (dialect_ != Dialect::kCdr) return;
  const std::size_t off = (pos_ - origin_) % n;
  if (off == 0) return;
  need(n - off);
  pos_ += n - off;
}

std::uint8_t WireReader::u8() {
  need(1);
  return data_[pos_++];
}

// Little-endian on the wire and on every machine this builds for (x86-64, aarch64): memcpy is exact.
std::uint32_t WireReader::u32() {
  align(4);
  need(4);
  std::uint32_t v;
  std::memcpy(&v, data_ + pos_, 4);
  pos_ += 4;
  return v;
}

std::uint64_t WireReader::u64() {
  align(8);
  need(8);
  std::uint64_t v;
  std::memcpy(&v, data_ + pos_, 8);
  pos_ += 8;
  return v;
}

float WireReader::f32() {
  const std::uint32_t bits = u32();
  float v;
  std::memcpy(&v, &bits, 4);
  return v;
}

double WireReader::f64() {
  const std::uint64_t bits = u64();
  double v;
  std::memcpy(&v, &bits, 8);
  return v;
}

std::string WireReader::string() {
  std::uint32_t n = u32();
  need(n);
  const char* p = reinterpret_cast<const char*>(data_ + pos_);
  pos_ += n;
  if (dialect_ == Dialect::kCdr) {
    if (n == 0 || p[n - 1] != '\0') throw Error("CDR string without its terminating NUL at offset " + std::to_string(pos_ - n));
    --n;
  }
  return std::string(p, n);
}

std::uint32_t WireReader::sequence(std::size_t min_element_bytes) {
  const std::uint32_t n = u32();
  if (min_element_bytes > 0 && n > remaining() / min_element_bytes)
    throw Error("message ends early: an array of " + std::to_string(n) + " elements at offset " + std::to_string(pos_) +
                " does not fit in the " + std::to_string(remaining()) + " bytes left (the bag's type does not match its data)");
  return n;
}

const std::uint8_t* WireReader::bytes(std::size_t n) {
  need(n);
  const std::uint8_t* p = data_ + pos_;
  pos_ += n;
  return p;
}

MessageHeader WireReader::header() {
  MessageHeader h;
  if (dialect_ == Dialect::kRos1) {
    u32();  // seq: not kept
    h.stamp.sec = u32();
  } else {
    h.stamp.sec = i32();
  }
  h.stamp.nsec = u32();
  h.frame_id = string();
  return h;
}

void WireReader::expectEnd(const char* type) const {
  const std::size_t slack = dialect_ == Dialect::kCdr ? 3 : 0;
  if (remaining() > slack)
    throw Error(std::string("message is ") + std::to_string(remaining()) + " bytes longer than a " + type +
                " (the bag's type definition differs from the one read here)");
}

}  // namespace mfcalib::bag
