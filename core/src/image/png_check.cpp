// A structural check of PNG files before OpenImageIO sees them. libpng prints its own message to
// stderr before OIIO reports the failure, so a truncated or corrupt PNG gave two lines, one of them
// not naming the file (CONTRIBUTING.md: libraries never print). Walking the chunks (length, type,
// CRC) finds truncation and corruption of the chunk structure here, with our own one-line error;
// only damage inside the compressed pixel data still reaches libpng.
#include <algorithm>
#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "image/internal.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::detail {

namespace {

const std::array<std::uint32_t, 256>& crcTable() {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  return table;
}

// PNG's CRC-32 (ISO 3309, the one zlib computes) over the chunk type and data.
std::uint32_t crc32(const unsigned char* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = crcTable()[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

bool isLetter(unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

}  // namespace

bool hasPngSignature(const std::filesystem::path& file) {
  unsigned char sig[8] = {};
  std::ifstream in(file, std::ios::binary);
  in.read(reinterpret_cast<char*>(sig), 8);
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return in.gcount() == 8 && std::equal(sig, sig + 8, kSig);
}

void checkPngStructure(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 8;  // after the signature
  int index = 0;
  bool ended = false;
  while (!ended) {
    if (pos + 12 > b.size())
      throw Error(file, "truncated PNG: the file ends inside chunk " + std::to_string(index) + " (" +
                            std::to_string(b.size()) + " bytes)");
    const std::uint32_t length = be32(&b[pos]);
    const unsigned char* type = &b[pos + 4];
    const std::string name(reinterpret_cast<const char*>(type), 4);
    if (!(isLetter(type[0]) && isLetter(type[1]) && isLetter(type[2]) && isLetter(type[3])))
      throw Error(file, "corrupt PNG: chunk " + std::to_string(index) + " has no valid type");
    if (index == 0 && (name != "IHDR" || length != 13)) throw Error(file, "corrupt PNG: does not start with an IHDR chunk");
    if (length > 0x7FFFFFFFu || pos + 12 + length > b.size())
      throw Error(file, "truncated PNG: chunk " + name + " declares " + std::to_string(length) + " bytes, the file ends first");
    if (crc32(type, 4 + std::size_t(length)) != be32(&b[pos + 8 + length]))
      throw Error(file, "corrupt PNG: CRC mismatch in chunk " + name);
    ended = name == "IEND";
    pos += 12 + length;
    ++index;
  }
}

}  // namespace mfcalib::detail
