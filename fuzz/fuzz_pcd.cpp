// libFuzzer target: the PCD reader (ascii, binary, binary_compressed with its own LZF).
#include "fuzz_point_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mfcalib::fuzz::fuzzPointCloud("input.pcd", data, size);
  return 0;
}
