#pragma once
// The bundled scenes' folder: --scenes-dir, else $MFCALIB_SCENES_DIR, else the source tree's scenes/.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace mfcalib::cli {
inline std::filesystem::path scenesDir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* env = std::getenv("MFCALIB_SCENES_DIR")) return env;
  return MFCALIB_SCENES_DIR;
}
}  // namespace mfcalib::cli
