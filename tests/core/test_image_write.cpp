// Image writers (core/image_io.hpp) give the same bytes for the same pixels: OpenEXR's writer
// stamps the write time into its header unless told otherwise, which made two simulations of one
// scene and seed differ in depth.exr and object_id.exr.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <regex>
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
