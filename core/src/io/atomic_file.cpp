#include "mfcalib/core/atomic_file.hpp"

#include <atomic>
#include <fstream>
#include <sstream>
#include <system_error>
#include <unistd.h>

#include "mfcalib/core/error.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

void writeFileAtomic(const fs::path& file, const std::function<void(const fs::path& tmp)>& write) {
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  if (ec) throw Error(file, "cannot create folder: " + ec.message());
  // Keep the extension last: some writers (OIIO) pick the format from it.
  const fs::path tmp = file.parent_path() / (".tmp-" + std::to_string(::getpid()) + "-" +
                                             std::to_string(counter++) + "-" + file.filename().string());
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(file, "cannot write: " + ec.message());
  }
}

void writeTextAtomic(const fs::path& file, const std::string& text) {
  writeFileAtomic(file, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(file, "cannot open for writing");
    out << text;
    out.close();
    if (!out) throw Error(file, "write failed (disk full?)");
  });
}

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file, fs::exists(file) ? "cannot open for reading" : "file does not exist");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace mfcalib
