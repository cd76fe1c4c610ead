// A structural check of PNG files before OpenImageIO sees them (and of every PNG we write). libpng
// prints its own message to stderr before OIIO reports a failure, so a truncated or corrupt PNG gave
// two lines, one of them not naming the file (CONTRIBUTING.md: libraries never print), and a PNG
// whose compressed pixel data is short still passed a header-only reading. Walking the chunks
// (length, type, CRC) and inflating the IDAT stream to the exact size the IHDR implies finds both
// here, with our own one-line error, at the cost of one zlib pass (~10 ms for 1280 x 1024 RGB).
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "image/internal.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"

namespace mfcalib::detail {

namespace {

// PNG's CRC-32 (ISO 3309) over the chunk type and data: zlib's, which works a word at a time
// (a byte-wise table took about 70 ms for a 1280 x 1024 image). A chunk is at most 2^31 - 1 bytes,
// so its length fits zlib's unsigned int.
std::uint32_t chunkCrc(const unsigned char* p, std::size_t n) {
  return static_cast<std::uint32_t>(::crc32(::crc32(0L, Z_NULL, 0), p, static_cast<uInt>(n)));
}

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

bool isLetter(unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

struct Ihdr {
  std::uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = 0, interlace = 0;
};

int samplesPerPixel(int colour_type) {
  switch (colour_type) {
    case 0: return 1;  // grey
    case 2: return 3;  // RGB
    case 3: return 1;  // palette index
    case 4: return 2;  // grey + alpha
    case 6: return 4;  // RGBA
    default: return 0;
  }
}

bool validDepth(int colour_type, int depth) {
  switch (colour_type) {
    case 0: return depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16;
    case 3: return depth == 1 || depth == 2 || depth == 4 || depth == 8;
    case 2:
    case 4:
    case 6: return depth == 8 || depth == 16;
    default: return false;
  }
}

// Filtered bytes of a w x h pass: one filter byte per row plus the packed samples.
std::uint64_t passBytes(std::uint64_t w, std::uint64_t h, std::uint64_t bits_per_pixel) {
  if (w == 0 || h == 0) return 0;
  return h * (1 + (w * bits_per_pixel + 7) / 8);
}

// What the IDAT stream must inflate to (PNG specification, section 8: Adam7 has 7 passes).
std::uint64_t expectedImageBytes(const Ihdr& h) {
  const std::uint64_t bpp = static_cast<std::uint64_t>(samplesPerPixel(h.colour_type)) * h.bit_depth;
  if (h.interlace == 0) return passBytes(h.width, h.height, bpp);
  static const int kX0[7] = {0, 4, 0, 2, 0, 1, 0}, kY0[7] = {0, 0, 4, 0, 2, 0, 1};
  static const int kDx[7] = {8, 8, 4, 4, 2, 2, 1}, kDy[7] = {8, 8, 8, 4, 4, 2, 2};
  std::uint64_t total = 0;
  for (int p = 0; p < 7; ++p) {
    const std::uint64_t w = h.width > std::uint32_t(kX0[p]) ? (h.width - kX0[p] + kDx[p] - 1) / kDx[p] : 0;
    const std::uint64_t ht = h.height > std::uint32_t(kY0[p]) ? (h.height - kY0[p] + kDy[p] - 1) / kDy[p] : 0;
    total += passBytes(w, ht, bpp);
  }
  return total;
}

// Inflates the concatenated IDAT data, counting the output (and keeping it in `keep` if given).
void checkImageData(const std::filesystem::path& file, const std::vector<unsigned char>& idat, std::uint64_t expected,
                    std::vector<unsigned char>* keep) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) throw Error(file, "cannot check the PNG data (zlib)");
  std::vector<unsigned char> scratch(1u << 16);
  z.next_in = const_cast<unsigned char*>(idat.data());
  z.avail_in = static_cast<uInt>(idat.size());
  std::uint64_t produced = 0;
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = scratch.data();
    z.avail_out = static_cast<uInt>(scratch.size());
    rc = inflate(&z, Z_NO_FLUSH);
    const std::size_t got = scratch.size() - z.avail_out;
    if (keep && produced + got <= expected) keep->insert(keep->end(), scratch.data(), scratch.data() + got);
    produced += got;
    if (produced > expected) break;
    if (rc == Z_BUF_ERROR && z.avail_in == 0) break;  // the input ended inside the stream
  }
  inflateEnd(&z);
  if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR)
    throw Error(file, "corrupt PNG: the compressed image data does not decode");
  if (produced > expected)
    throw Error(file, "corrupt PNG: the image data holds more than the " + std::to_string(expected) +
                          " bytes its size implies");
  if (rc != Z_STREAM_END || produced < expected)
    throw Error(file, "truncated PNG: the image data ends after " + std::to_string(produced) + " of " +
                          std::to_string(expected) + " bytes");
}

}  // namespace

bool hasPngSignature(const std::filesystem::path& file) {
  unsigned char sig[8] = {};
  std::ifstream in(file, std::ios::binary);  // the caller made sure it is a regular file
  in.read(reinterpret_cast<char*>(sig), 8);
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return in.gcount() == 8 && std::equal(sig, sig + 8, kSig);
}

bool pngHeader(const std::filesystem::path& file, int* width, int* height, int* channels) {
  unsigned char b[33] = {};
  std::ifstream in(file, std::ios::binary);  // the caller made sure it is a regular file
  in.read(reinterpret_cast<char*>(b), sizeof(b));
  if (in.gcount() != static_cast<std::streamsize>(sizeof(b)) || std::memcmp(b + 12, "IHDR", 4) != 0) return false;
  const std::uint32_t w = be32(b + 16), h = be32(b + 20);
  if (w == 0 || h == 0 || w > 0x7FFFFFFFu || h > 0x7FFFFFFFu || samplesPerPixel(b[25]) == 0) return false;
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
  *channels = b[25] == 3 ? 3 : samplesPerPixel(b[25]);  // a palette decodes to RGB
  return true;
}

void checkPngStructure(const std::filesystem::path& file, double max_pixels, PngHeader* header,
                       std::vector<unsigned char>* inflated) {
  const std::string bytes = readBoundedText(file, "a PNG image", std::size_t{1} << 31);
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t size = bytes.size();
  std::size_t pos = 8;  // after the signature
  int index = 0;
  bool ended = false;
  Ihdr ihdr;
  std::vector<unsigned char> idat;
  while (!ended) {
    if (pos + 12 > size)
      throw Error(file, "truncated PNG: the file ends inside chunk " + std::to_string(index) + " (" +
                            std::to_string(size) + " bytes)");
    const std::uint32_t length = be32(&b[pos]);
    const unsigned char* type = &b[pos + 4];
    const std::string name(reinterpret_cast<const char*>(type), 4);
    if (!(isLetter(type[0]) && isLetter(type[1]) && isLetter(type[2]) && isLetter(type[3])))
      throw Error(file, "corrupt PNG: chunk " + std::to_string(index) + " has no valid type");
    if (index == 0 && (name != "IHDR" || length != 13))
      throw Error(file, "corrupt PNG: does not start with an IHDR chunk");
    if (length > 0x7FFFFFFFu || pos + 12 + length > size)
      throw Error(file, "truncated PNG: chunk " + name + " declares " + std::to_string(length) +
                            " bytes, the file ends first");
    if (chunkCrc(type, 4 + std::size_t(length)) != be32(&b[pos + 8 + length]))
      throw Error(file, "corrupt PNG: CRC mismatch in chunk " + name);
    const unsigned char* data = &b[pos + 8];
    if (index == 0) {
      ihdr.width = be32(data);
      ihdr.height = be32(data + 4);
      ihdr.bit_depth = data[8];
      ihdr.colour_type = data[9];
      ihdr.interlace = data[12];
      if (ihdr.width == 0 || ihdr.height == 0) throw Error(file, "corrupt PNG: the image has no pixels");
      if (!validDepth(ihdr.colour_type, ihdr.bit_depth) || data[10] != 0 || data[11] != 0 || ihdr.interlace > 1)
        throw Error(file, "corrupt PNG: invalid IHDR (colour type " + std::to_string(ihdr.colour_type) +
                              ", bit depth " + std::to_string(ihdr.bit_depth) + ")");
      // Before inflating: a header may declare any size (the caller's limit, in pixels).
      if (double(ihdr.width) * double(ihdr.height) > max_pixels)
        throw Error(file, "image declares " + std::to_string(ihdr.width) + "x" + std::to_string(ihdr.height) +
                              " pixels: too large for a camera image");
    }
    if (name == "IDAT") idat.insert(idat.end(), data, data + length);
    ended = name == "IEND";
    pos += 12 + length;
    ++index;
  }
  if (idat.empty()) throw Error(file, "corrupt PNG: no image data (IDAT chunk)");
  const std::uint64_t expected = expectedImageBytes(ihdr);
  if (header) *header = {static_cast<int>(ihdr.width), static_cast<int>(ihdr.height), ihdr.bit_depth, ihdr.colour_type, ihdr.interlace};
  if (inflated) {
    inflated->clear();
    inflated->reserve(static_cast<std::size_t>(expected));
  }
  checkImageData(file, idat, expected, inflated);
}

}  // namespace mfcalib::detail
