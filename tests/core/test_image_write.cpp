// Image writers (core/image_io.hpp) give the same bytes for the same pixels: OpenEXR's writer
// stamps the write time into its header unless told otherwise, which made two simulations of one
// scene and seed differ in depth.exr and object_id.exr.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <random>
#include <regex>
#include <utility>
#include <string>

#include "mfcalib/core/image_io.hpp"
#include "temp_dir_fixture.hpp"

using namespace mfcalib;

namespace {

class ImageWriteTest : public test::TempDirTest {
 protected:
  ImageWriteTest() : TempDirTest("image_write") {}
};

std::string bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_F(ImageWriteTest, AnExrCarriesNoWriteTime) {
  ImageF img;
  img.width = 5;
  img.height = 3;
  img.channels = 1;
  for (int i = 0; i < 15; ++i) img.data.push_back(0.5f * static_cast<float>(i));
  const auto a = dir_ / "a.exr", b = dir_ / "b.exr";
  writeImageF(a, img);
  // The pixels read back, and a second write is byte for byte the first.
  const ImageF back = readImageF(a);
  EXPECT_EQ(back.data, img.data);
  writeImageF(b, img);
  EXPECT_EQ(bytes(a), bytes(b));
  // No date in the header: a stamped "capDate" holds "YYYY:MM:DD hh:mm:ss".
  EXPECT_FALSE(std::regex_search(bytes(a), std::regex("[0-9]{4}:[0-9]{2}:[0-9]{2} [0-9]{2}:[0-9]{2}")));
}

// What the codec module writes (libpng's adaptive row filters at every compression level), core's
// own PNG decoder reads back pixel for pixel; RGBA and 16-bit PNGs still go through the codec.
TEST_F(ImageWriteTest, PlainPngsWrittenByTheCodecReadBackExactly) {
  std::mt19937 rng(11);
  for (const int channels : {1, 3}) {
    for (const int level : {0, 1, 6, 9}) {
      for (const auto& [w, h] : {std::pair{1, 1}, std::pair{7, 9}, std::pair{301, 17}}) {
        Image8 img;
        img.width = w;
        img.height = h;
        img.channels = channels;
        for (int i = 0; i < w * h * channels; ++i)  // half noise, half smooth gradient: every filter pays somewhere
          img.data.push_back(static_cast<std::uint8_t>(i % (w * channels) < w * channels / 2 ? rng() & 0xFF : (i / 3) & 0xFF));
        const auto f = dir_ / "plain.png";
        writeImage8(f, img, level);
        const Image8 back = readImage8(f);
        EXPECT_EQ(back.width, w);
        EXPECT_EQ(back.height, h);
        EXPECT_EQ(back.channels, channels);
        EXPECT_EQ(back.data, img.data) << channels << " channels, level " << level << ", " << w << "x" << h;
      }
    }
  }
  Image8 rgba;
  rgba.width = 4;
  rgba.height = 2;
  rgba.channels = 4;
  rgba.data.assign(32, 255);
  writeImage8(dir_ / "rgba.png", rgba);
  EXPECT_EQ(readImage8(dir_ / "rgba.png").data, rgba.data);
  writeImage16(dir_ / "grey16.png", 3, 2, 1, {0, 1000, 65535, 2, 3, 4});
  const ImageInfo info = readImageInfo(dir_ / "grey16.png");
  EXPECT_EQ(info.bits_per_channel, 16);
  EXPECT_EQ(info.width, 3);
}
