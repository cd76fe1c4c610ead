#pragma once
// Shared by the fuzz targets: every reader takes a path, so the input goes into a file in a private
// temporary folder (under $TMPDIR, never the repository), named so that the reader under test
// accepts it. A reader may only fail with mfcalib::Error (one line naming the file); any other
// exception escaping it is a finding, and so is a crash, a sanitizer report, a hang or an absurd
// allocation (libFuzzer's -rss_limit_mb / -malloc_limit_mb).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "mfcalib/core/error.hpp"

namespace mfcalib::fuzz {

namespace fs = std::filesystem;

/// The folder of this process, created on first use and removed at exit.
inline const fs::path& scratchDir() {
  static const fs::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/mfcalib-fuzz-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(scratchDir(), ec);
    });
    return fs::path(tmpl);
  }();
  return dir;
}

/// Writes the input to scratchDir()/name and returns that path.
inline fs::path writeInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const fs::path file = scratchDir() / name;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", file.c_str());
    std::abort();
  }
  return file;
}

/// Runs `read`; mfcalib::Error is the expected way to refuse an input, anything else aborts (so
/// that libFuzzer saves the input) after printing what escaped.
template <typename F>
void expectOnlyMfcalibErrors(F&& read) {
  try {
    read();
  } catch (const mfcalib::Error&) {
    // refused with a message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: a non-mfcalib exception escaped the reader: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: an unknown exception escaped the reader\n");
    std::abort();
  }
}

}  // namespace mfcalib::fuzz
