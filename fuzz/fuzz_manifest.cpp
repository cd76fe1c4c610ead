// libFuzzer target: readCaptureManifest (capture.yaml). The paths it returns are resolved but not
// opened: a fuzzed manifest may name any file on the machine.
#include "fuzz_common.hpp"
#include "mfcalib/core/capture.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mfcalib;
  fuzz::writeInput("capture.yaml", data, size);
  fuzz::expectOnlyMfcalibErrors([&] {
    const CaptureManifest m = readCaptureManifest(fuzz::scratchDir());
    (void)m.resolve(m.cloud);
    (void)m.resolve(m.camera);
  });
  return 0;
}
