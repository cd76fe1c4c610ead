// Image input limits (core/image_io.hpp): a PNG's compressed data is inflated to exactly the size
// its header implies before libpng sees it (short data passed a header-only look and made libpng
// print to stderr), for every colour type, bit depth and Adam7 interlacing; a small file that
// declares a huge image is refused as a decompression bomb; real images of the same size pass.
#include <gtest/gtest.h>
#include <zlib.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/image_io.hpp"
#include "temp_dir_fixture.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

class ImageLimitsTest : public test::TempDirTest {
 protected:
  ImageLimitsTest() : TempDirTest("image_limits") {}
};

void be32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out += static_cast<char>((v >> s) & 0xFF);
}

std::string chunk(const std::string& type, const std::string& data) {
  std::string c;
  be32(c, static_cast<std::uint32_t>(data.size()));
  c += type + data;
  const std::string td = type + data;
  be32(c, static_cast<std::uint32_t>(::crc32(0, reinterpret_cast<const Bytef*>(td.data()), static_cast<uInt>(td.size()))));
  return c;
}

std::string deflate(const std::string& raw) {
  uLongf n = ::compressBound(static_cast<uLong>(raw.size()));
  std::string out(n, '\0');
  ::compress2(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(raw.data()),
              static_cast<uLong>(raw.size()), 9);
  out.resize(n);
  return out;
}

/// A PNG whose filtered scanlines (filter byte 0 per row) are `raw`; colour type, depth, interlace.
std::string png(std::uint32_t w, std::uint32_t h, int depth, int colour, int interlace, const std::string& raw,
                const std::string& extra_chunks = "") {
  std::string ihdr;
  be32(ihdr, w);
  be32(ihdr, h);
  ihdr += static_cast<char>(depth);
  ihdr += static_cast<char>(colour);
  ihdr += '\0';
  ihdr += '\0';
  ihdr += static_cast<char>(interlace);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + extra_chunks + chunk("IDAT", deflate(raw)) +
         chunk("IEND", "");
}

/// Scanlines of a w x h image of `bits` bits per pixel, value f(x, y) in each byte.
std::string rows(std::uint32_t w, std::uint32_t h, int bits) {
  std::string raw;
  const std::uint32_t bytes = (w * static_cast<std::uint32_t>(bits) + 7) / 8;
  for (std::uint32_t y = 0; y < h; ++y) {
    raw += '\0';
    for (std::uint32_t x = 0; x < bytes; ++x) raw += static_cast<char>((x * 7 + y * 13) & 0xFF);
  }
  return raw;
}

/// Adam7: the seven passes of a w x h image, each a small non-interlaced image of its own.
std::string adam7(std::uint32_t w, std::uint32_t h, int bits) {
  static const std::array<std::uint32_t, 7> x0{0, 4, 0, 2, 0, 1, 0}, y0{0, 0, 4, 0, 2, 0, 1};
  static const std::array<std::uint32_t, 7> dx{8, 8, 4, 4, 2, 2, 1}, dy{8, 8, 8, 4, 4, 2, 2};
  std::string raw;
  for (int p = 0; p < 7; ++p) {
    const std::uint32_t pw = w > x0[p] ? (w - x0[p] + dx[p] - 1) / dx[p] : 0;
    const std::uint32_t ph = h > y0[p] ? (h - y0[p] + dy[p] - 1) / dy[p] : 0;
    if (pw > 0 && ph > 0) raw += rows(pw, ph, bits);
  }
  return raw;
}

}  // namespace

TEST_F(ImageLimitsTest, EveryKindOfValidPngPassesTheDataCheckAndDecodes) {
  struct Kind {
    int depth, colour, channels;
  };
  const std::string palette = chunk("PLTE", std::string(3 * 256, '\x40'));
  for (const Kind k : {Kind{8, 0, 1}, Kind{1, 0, 1}, Kind{4, 0, 1}, Kind{16, 0, 1}, Kind{8, 2, 3}, Kind{16, 2, 3},
                       Kind{8, 4, 2}, Kind{8, 6, 4}, Kind{16, 6, 4}, Kind{8, 3, 1}, Kind{2, 3, 1}}) {
    for (const int interlace : {0, 1}) {
      for (const std::uint32_t w : {1u, 7u, 13u}) {
        const std::uint32_t h = w + 2;
        SCOPED_TRACE("depth " + std::to_string(k.depth) + ", colour " + std::to_string(k.colour) + ", interlace " +
                     std::to_string(interlace) + ", " + std::to_string(w) + "x" + std::to_string(h));
        const int bits = k.depth * k.channels;
        const std::string raw = interlace ? adam7(w, h, bits) : rows(w, h, bits);
        const fs::path f = write("ok.png", png(w, h, k.depth, k.colour, interlace, raw, k.colour == 3 ? palette : ""));
        try {
          const Image8 im = readImage8(f);
          EXPECT_EQ(im.width, static_cast<int>(w));
          EXPECT_EQ(im.height, static_cast<int>(h));
        } catch (const Error& e) {
          ADD_FAILURE() << e.what();
        }
      }
    }
  }
}

TEST_F(ImageLimitsTest, CompressedDataShorterOrLongerThanTheHeaderSaysIsRefused) {
  const std::string raw = rows(64, 48, 8);
  // Short: every chunk and CRC valid, the data ends early (libpng printed two lines, info said fine).
  const std::string short_png = png(64, 48, 8, 0, 0, raw.substr(0, raw.size() / 3));
  const fs::path s = write("short.png", short_png);
  expectOneLineError(s, "truncated PNG: the image data ends after", [](const fs::path& p) { return readImageInfo(p); });
  expectOneLineError(s, "truncated PNG", [](const fs::path& p) { return readImage8(p); });
  const fs::path l = write("long.png", png(64, 48, 8, 0, 0, raw + std::string(500, '\0')));
  expectOneLineError(l, "more than the 3120 bytes", [](const fs::path& p) { return readImageInfo(p); });
  // Interlacing changes the size the data must have: a non-interlaced body under an Adam7 header.
  const fs::path i = write("interlace.png", png(64, 48, 8, 0, 1, raw));
  expectOneLineError(i, "PNG", [](const fs::path& p) { return readImageInfo(p); });
  const fs::path z = write("garbage.png", std::string("\x89PNG\r\n\x1a\n", 8) +
                                              chunk("IHDR", std::string("\0\0\0\x40\0\0\0\x30\x08\0\0\0\0", 13)) +
                                              chunk("IDAT", "not zlib at all") + chunk("IEND", ""));
  expectOneLineError(z, "does not decode", [](const fs::path& p) { return readImageInfo(p); });
}

TEST_F(ImageLimitsTest, ASmallFileDeclaringAHugeImageIsADecompressionBomb) {
  // 4096 x 4096 grey of one value: 16.8 M samples from about 17 KB.
  const std::string flat_rows = [] {
    std::string r;
    for (int y = 0; y < 4096; ++y) r += std::string(4097, '\0');
    return r;
  }();
  const fs::path bomb = write("bomb.png", png(4096, 4096, 8, 0, 0, flat_rows));
  ASSERT_LT(fs::file_size(bomb), 100000u);
  expectOneLineError(bomb, "decompression bomb", [](const fs::path& p) { return readImageInfo(p); });
  // Below 2^23 samples a flat image is fine (synthetic test images compress that well too).
  const std::string small_rows = [] {
    std::string r;
    for (int y = 0; y < 2048; ++y) r += std::string(2049, '\0');
    return r;
  }();
  EXPECT_EQ(readImage8(write("flat.png", png(2048, 2048, 8, 0, 0, small_rows))).width, 2048);
  // An image of the bomb's size that does not compress (like a photograph): passes.
  Image8 noise{4096, 4096, 1, std::vector<std::uint8_t>(4096u * 4096u)};
  std::mt19937 rng(3);
  for (auto& v : noise.data) v = static_cast<std::uint8_t>(rng() >> 24);
  writeImage8(dir_ / "noise.png", noise);
  EXPECT_EQ(readImageInfo(dir_ / "noise.png").width, 4096);
}

TEST_F(ImageLimitsTest, LoadCaptureDecodesTheImageSoThatInfoRefusesDamagedPixels) {
  const std::string raw = rows(64, 48, 8);
  write("short.png", png(64, 48, 8, 0, 0, raw.substr(0, raw.size() / 2)));
  write("camera.yaml", "format: mfcalib-camera/1\nmodel: none\nwidth: 64\nheight: 48\nfx: 40\nfy: 40\ncx: 31.5\n"
                       "cy: 23.5\ndistortion: {}\n");
  write("cloud.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n"
                     "DATA ascii\n1 2 3\n");
  write("capture.yaml", "format: mfcalib-capture/1\ncloud: cloud.pcd\nimage: short.png\ncamera: camera.yaml\n");
  expectOneLineError(dir_ / "short.png", "truncated PNG", [&](const fs::path&) {
    return loadCapture(readCaptureManifest(dir_));
  });
}

namespace {

// Filters one row as the PNG specification (section 9) defines: what an encoder stores.
std::string filterRow(int type, const std::vector<std::uint8_t>& cur, const std::vector<std::uint8_t>* prev, int bpp) {
  std::string out(1, static_cast<char>(type));
  for (std::size_t i = 0; i < cur.size(); ++i) {
    const int a = i >= std::size_t(bpp) ? cur[i - bpp] : 0, b = prev ? (*prev)[i] : 0;
    const int c = (prev && i >= std::size_t(bpp)) ? (*prev)[i - bpp] : 0;
    int pred = 0;
    if (type == 1) pred = a;
    if (type == 2) pred = b;
    if (type == 3) pred = (a + b) / 2;
    if (type == 4) {
      const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
      pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
    }
    out += static_cast<char>((cur[i] - pred) & 0xFF);
  }
  return out;
}

}  // namespace

// Plain PNGs (8-bit grey or RGB, not interlaced) are decoded by core itself: every row filter of
// the specification undone exactly, on random pixels (which exercise every Paeth branch).
TEST_F(ImageLimitsTest, EveryRowFilterOfAPlainPngIsUndoneExactly) {
  std::mt19937 rng(7);
  for (const int colour : {0, 2}) {
    const int bpp = colour == 2 ? 3 : 1;
    const std::uint32_t w = 13, h = 16;
    std::vector<std::vector<std::uint8_t>> img(h, std::vector<std::uint8_t>(w * bpp));
    std::string raw;
    for (std::uint32_t y = 0; y < h; ++y) {
      for (auto& v : img[y]) v = static_cast<std::uint8_t>(rng() & 0xFF);
      raw += filterRow(static_cast<int>(y % 5), img[y], y ? &img[y - 1] : nullptr, bpp);
    }
    const fs::path f = write("filters.png", png(w, h, 8, colour, 0, raw));
    const Image8 im = readImage8(f);
    ASSERT_EQ(im.width, static_cast<int>(w));
    ASSERT_EQ(im.height, static_cast<int>(h));
    ASSERT_EQ(im.channels, bpp);
    for (std::uint32_t y = 0; y < h; ++y)
      for (std::uint32_t i = 0; i < w * bpp; ++i)
        ASSERT_EQ(im.data[y * w * bpp + i], img[y][i]) << "colour " << colour << ", row " << y << " (filter " << y % 5
                                                       << "), byte " << i;
    const ImageInfo info = readImageInfo(f);
    EXPECT_EQ(info.channels, bpp);
    EXPECT_EQ(info.bits_per_channel, 8);
    EXPECT_EQ(info.format, "png");
  }
}

TEST_F(ImageLimitsTest, AnUnknownRowFilterIsACorruptPng) {
  std::string raw = rows(16, 4, 8);
  raw[17] = '\x05';  // the second row's filter byte: types are 0-4
  const fs::path f = write("filter5.png", png(16, 4, 8, 0, 0, raw));
  expectOneLineError(f, "corrupt PNG: row 1 has the unknown filter type 5", [](const fs::path& p) { return readImage8(p); });
}
