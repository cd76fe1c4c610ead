// Loads the image-codec module on first use (codecs_api.hpp says why it is a module).
#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "image/codecs_api.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::detail {

namespace {

namespace fs = std::filesystem;

constexpr const char* kModuleName = "libmfcalib_codecs.so";

// Where the module may be, first found wins: MFCALIB_CODECS_MODULE (a path, for a relocated
// build), the build tree's own module (its absolute path is compiled in), then next to the
// executable and in ../lib/mfcalib beside it.
std::vector<fs::path> candidates() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("MFCALIB_CODECS_MODULE"); env && *env) return {fs::path(env)};
#ifdef MFCALIB_CODECS_MODULE_PATH
  out.emplace_back(MFCALIB_CODECS_MODULE_PATH);
#endif
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    out.push_back(exe.parent_path() / kModuleName);
    out.push_back(exe.parent_path() / ".." / "lib" / "mfcalib" / kModuleName);
  }
  return out;
}

const CodecsApi* load() {
  std::string tried;
  for (const fs::path& p : candidates()) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      tried += (tried.empty() ? "" : ", ") + p.string();
      continue;
    }
    void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      throw Error(p, std::string("cannot load the image-codec module (") + (why ? why : "unknown reason") + ")");
    }
    auto entry = reinterpret_cast<CodecsEntry>(dlsym(handle, "mfcalib_codecs_api"));
    const CodecsApi* api = entry ? entry() : nullptr;
    if (!api || api->abi_version != kCodecsAbiVersion)
      throw Error(p, "is not the image-codec module of this build (rebuild, or set MFCALIB_CODECS_MODULE)");
    return api;  // never unloaded: the codecs' own static state lives until exit
  }
  throw Error(std::string("image codecs: ") + kModuleName + " not found (looked at " + tried +
              "; set MFCALIB_CODECS_MODULE to its path)");
}

}  // namespace

const CodecsApi& codecs() {
  static const CodecsApi* api = load();  // thread-safe once; a failure throws again next time
  return *api;
}

}  // namespace mfcalib::detail

