// libFuzzer target: the KITTI velodyne .bin reader (float32 x y z intensity, packed).
#include "fuzz_point_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mfcalib::fuzz::fuzzPointCloud("input.bin", data, size);
  return 0;
}
