#pragma once
// Decoding the two wire formats ROS bags store messages in, without any ROS library:
//   ROS 1  little-endian, packed (no alignment); strings and variable arrays are a uint32 length
//          and the bytes; the header is seq, stamp (uint32 sec, uint32 nsec), frame_id.
//   CDR    (ROS 2) a 4-byte encapsulation header (00 01 = little-endian CDR), then every primitive
//          aligned to its own size counted from the end of that header; strings are a uint32 length
//          that includes a terminating NUL; the header is stamp (int32 sec, uint32 nanosec), frame_id.
// Every read checks the bounds: a message shorter than its type says throws mfcalib::Error, so a
// wrong type or a damaged record is a one-line error and never a read past the buffer.
#include <cstddef>
#include <cstdint>
#include <string>

namespace mfcalib::bag {

enum class Dialect { kRos1, kCdr };

struct Stamp {
  std::int64_t sec = 0;
  std::uint32_t nsec = 0;
  std::int64_t ns() const { return sec * 1000000000LL + nsec; }
};

struct MessageHeader {
  Stamp stamp;
  std::string frame_id;
};

class WireReader {
 public:
  /// For CDR, consumes and checks the encapsulation header (big-endian CDR is refused).
  WireReader(const std::uint8_t* data, std::size_t size, Dialect dialect);

  std::uint8_t u8();
  bool boolean() { return u8() != 0; }
  std::uint32_t u32();
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::uint64_t u64();
  float f32();
  double f64();
  std::string string();
  /// A variable-length array's element count; checks that `count * min_element_bytes` bytes remain.
  std::uint32_t sequence(std::size_t min_element_bytes);
  /// `n` raw bytes (a uint8[] array's payload).
  const std::uint8_t* bytes(std::size_t n);
  MessageHeader header();
  /// CDR: skip to the next multiple of `n` (a struct member's alignment). ROS 1: nothing.
  void align(std::size_t n);

  std::size_t remaining() const { return size_ - pos_; }
  /// Throws unless the message was read whole (CDR may end in up to 3 bytes of padding).
  void expectEnd(const char* type) const;
  Dialect dialect() const { return dialect_; }

 private:
  void need(std::size_t n) const;
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0, origin_ = 0;
  Dialect dialect_;
};

}  // namespace mfcalib::bag
