// libFuzzer target: readCaptureManifest (capture.yaml). The paths it returns are resolved but not
// opened: a fuzzed manifest may name any file on the machine.
#include "fuzz_common.hpp"
#include "structure_mutator.hpp"
#include "mfcalib/core/capture.hpp"

namespace {
// Keys the structure-aware mutator inserts (fuzz/structure_mutator.hpp).
const std::vector<std::string> kManifestKeys = {
    "format", "lidar_model", "cloud", "image", "camera", "initial_extrinsic", "ground_truth",
    "integration_time_s", "beam", "divergence_vertical_deg", "divergence_horizontal_deg",
    "orientation_deg", "divergence_is_fwhm", "tail_sigmas"};
}  // namespace

MFCALIB_FUZZ_STRUCTURE_MUTATOR(mfcalib::fuzz::Kind::kText, kManifestKeys)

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
