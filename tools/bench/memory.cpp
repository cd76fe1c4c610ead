// Peak resident memory over a stretch (memory.hpp).
#include "bench/memory.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace mfcalib::bench {
namespace {

bool writeClearRefs() {
  std::FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (f == nullptr) return false;
  const bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

}  // namespace

PeakMemory::PeakMemory() : resettable_(writeClearRefs()) {}

void PeakMemory::reset() {
  if (resettable_) resettable_ = writeClearRefs();
}

double PeakMemory::peakMb() const {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return -1.0;
  char line[256];
  double kb = -1.0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, "VmHWM:", 6) == 0) {
      kb = std::strtod(line + 6, nullptr);
      break;
    }
  }
  std::fclose(f);
  return kb < 0 ? -1.0 : kb * 1024.0 / 1e6;
}

}  // namespace mfcalib::bench
