// LZF, the compression of binary_compressed PCD bodies, written here so that reading and writing
// PCD needs no PCL (whose io library drags VTK and ~60 shared libraries into every process start).
//
// The stream is a sequence of runs, each opened by a control byte c:
//   c < 32         a literal run: the next c + 1 bytes are copied as they are;
//   c >= 32        a back-reference: length L = c >> 5 (7 means "7 + the next byte"), then one more
//                  byte; the L + 2 bytes at distance ((c & 31) << 8 | that byte) + 1 before the
//                  output position are copied (they may overlap the bytes being written).
// So a reference reaches back at most 8192 bytes and copies 3 to 264 bytes.
#include <cstring>

#include "point_cloud/pcd.hpp"

namespace mfcalib::detail {

namespace {

constexpr std::size_t kMaxLiteral = 32;
constexpr std::size_t kMaxOffset = 1u << 13;
constexpr std::size_t kMaxMatch = 7 + 255 + 2;
constexpr int kHashBits = 16;

inline std::uint32_t hash3(const unsigned char* p) {
  const std::uint32_t v = static_cast<std::uint32_t>(p[0]) << 16 | static_cast<std::uint32_t>(p[1]) << 8 | p[2];
  return (v * 2654435761u) >> (32 - kHashBits);
}

}  // namespace

std::size_t lzfDecompress(const unsigned char* in, std::size_t in_len, unsigned char* out, std::size_t out_len) {
  const unsigned char* ip = in;
  const unsigned char* const in_end = in + in_len;
  unsigned char* op = out;
  unsigned char* const out_end = out + out_len;
  while (ip < in_end) {
    const std::size_t ctrl = *ip++;
    if (ctrl < kMaxLiteral) {
      const std::size_t len = ctrl + 1;
      if (static_cast<std::size_t>(in_end - ip) < len || static_cast<std::size_t>(out_end - op) < len) return 0;
      std::memcpy(op, ip, len);
      ip += len;
      op += len;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in_end) return 0;
      len += *ip++;
    }
    len += 2;
    if (ip >= in_end) return 0;
    const std::size_t distance = ((ctrl & 31) << 8 | *ip++) + 1;
    if (distance > static_cast<std::size_t>(op - out) || static_cast<std::size_t>(out_end - op) < len) return 0;
    const unsigned char* ref = op - distance;
    if (distance >= len) {
      std::memcpy(op, ref, len);
      op += len;
    } else {
      for (std::size_t k = 0; k < len; ++k) *op++ = *ref++;  // overlapping: byte by byte, in order
    }
  }
  return static_cast<std::size_t>(op - out);
}

std::vector<unsigned char> lzfCompress(const unsigned char* in, std::size_t n) {
  std::vector<unsigned char> out;
  out.reserve(n + n / kMaxLiteral + 16);
  std::vector<std::size_t> table(std::size_t{1} << kHashBits, static_cast<std::size_t>(-1));
  std::size_t lit_start = 0;  // first byte of the pending literal run
  auto flushLiterals = [&](std::size_t end) {
    while (lit_start < end) {
      const std::size_t len = std::min(kMaxLiteral, end - lit_start);
      out.push_back(static_cast<unsigned char>(len - 1));
      out.insert(out.end(), in + lit_start, in + lit_start + len);
      lit_start += len;
    }
  };
  std::size_t i = 0;
  while (i + 2 < n) {
    const std::uint32_t h = hash3(in + i);
    const std::size_t cand = table[h];
    table[h] = i;
    if (cand != static_cast<std::size_t>(-1) && i - cand <= kMaxOffset && std::memcmp(in + cand, in + i, 3) == 0) {
      std::size_t len = 3;
      const std::size_t max_len = std::min(kMaxMatch, n - i);
      while (len < max_len && in[cand + len] == in[i + len]) ++len;
      flushLiterals(i);
      const std::size_t distance = i - cand - 1;
      const std::size_t l = len - 2;
      if (l < 7) {
        out.push_back(static_cast<unsigned char>(l << 5 | distance >> 8));
      } else {
        out.push_back(static_cast<unsigned char>(7 << 5 | distance >> 8));
        out.push_back(static_cast<unsigned char>(l - 7));
      }
      out.push_back(static_cast<unsigned char>(distance & 0xff));
      // Index the bytes inside the match too, so that the next repeat is found (cheap: a few stores).
      for (std::size_t k = i + 1; k + 2 < i + len && k + 2 < n; ++k) table[hash3(in + k)] = k;
      i += len;
      lit_start = i;
    } else {
      ++i;
    }
  }
  flushLiterals(n);
  return out;
}

}  // namespace mfcalib::detail
