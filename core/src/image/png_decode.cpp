// Core's own decoder of plain PNGs (8-bit grey or RGB, not interlaced: what the simulator writes
// and most camera exports are), so that reading a capture's image needs no codec library. The
// structure check (png_check.cpp) has already walked the chunks, verified every CRC and inflated
// the image data to exactly the size the header implies; what is left is undoing the row filters.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "image/internal.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::detail {

namespace {

// The Paeth predictor (PNG specification, section 9.4): the neighbour closest to a + b - c.
inline int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

}  // namespace

bool isPlainPng(const PngHeader& png) {
  return png.bit_depth == 8 && (png.colour_type == 0 || png.colour_type == 2) && png.interlace == 0;
}

void decodePlainPng(const std::filesystem::path& file, const PngHeader& png, const std::vector<unsigned char>& inflated,
                    Image8* out) {
  const int bpp = png.colour_type == 2 ? 3 : 1;  // bytes per pixel
  const std::size_t row = static_cast<std::size_t>(png.width) * bpp;
  const std::size_t rows = static_cast<std::size_t>(png.height);
  if (inflated.size() != rows * (row + 1)) throw Error(file, "corrupt PNG: the image data has the wrong size");
  out->width = png.width;
  out->height = png.height;
  out->channels = bpp;
  out->data.resize(rows * row);
  const unsigned char* src = inflated.data();
  std::uint8_t* prev = nullptr;  // the row above, already unfiltered (none for the first row)
  for (std::size_t y = 0; y < rows; ++y, src += row + 1) {
    std::uint8_t* cur = out->data.data() + y * row;
    const unsigned char* f = src + 1;
    switch (src[0]) {
      case 0:  // None
        std::memcpy(cur, f, row);
        break;
      case 1:  // Sub: + the byte one pixel to the left
        for (std::size_t i = 0; i < row; ++i) cur[i] = static_cast<std::uint8_t>(f[i] + (i >= std::size_t(bpp) ? cur[i - bpp] : 0));
        break;
      case 2:  // Up: + the byte above
        for (std::size_t i = 0; i < row; ++i) cur[i] = static_cast<std::uint8_t>(f[i] + (prev ? prev[i] : 0));
        break;
      case 3:  // Average of left and above
        for (std::size_t i = 0; i < row; ++i) {
          const int a = i >= std::size_t(bpp) ? cur[i - bpp] : 0, b = prev ? prev[i] : 0;
          cur[i] = static_cast<std::uint8_t>(f[i] + ((a + b) >> 1));
        }
        break;
      case 4:  // Paeth
        for (std::size_t i = 0; i < row; ++i) {
          const int a = i >= std::size_t(bpp) ? cur[i - bpp] : 0, b = prev ? prev[i] : 0;
          const int c = (prev && i >= std::size_t(bpp)) ? prev[i - bpp] : 0;
          cur[i] = static_cast<std::uint8_t>(f[i] + paeth(a, b, c));
        }
        break;
      default:
        throw Error(file, "corrupt PNG: row " + std::to_string(y) + " has the unknown filter type " + std::to_string(src[0]));
    }
    prev = cur;
  }
}

}  // namespace mfcalib::detail
