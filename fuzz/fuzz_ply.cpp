// libFuzzer target: the PLY reader (ascii, binary little and big endian).
#include "fuzz_point_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mfcalib::fuzz::fuzzPointCloud("input.ply", data, size);
  return 0;
}
