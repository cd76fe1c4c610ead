// This test process's temporary folders (process_temp.hpp).
#include "support/process_temp.hpp"

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace mfcalib::test {

void removeThisProcessTempDirs() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path tmp = fs::temp_directory_path(ec);
  if (ec) return;
  const std::string pid = "_" + std::to_string(::getpid());
  std::vector<fs::path> mine;
  for (fs::directory_iterator it(tmp, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("mfcalib_", 0) != 0) continue;
    for (std::size_t at = name.find(pid); at != std::string::npos; at = name.find(pid, at + 1)) {
      const std::size_t after = at + pid.size();
      if (after == name.size() || name[after] == '_') {
        mine.push_back(it->path());
        break;
      }
    }
  }
  for (const fs::path& p : mine) fs::remove_all(p, ec);
}

}  // namespace mfcalib::test
