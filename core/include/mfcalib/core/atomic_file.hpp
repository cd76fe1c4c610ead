#pragma once
// Never leave a partly written output: write to a temporary name in the same folder, then rename.
#include <filesystem>
#include <functional>
#include <string>

namespace mfcalib {

/// Calls write(tmp_path), then renames tmp_path to `file`. If write throws, the temporary is
/// removed and the exception propagates; `file` is untouched. Creates the parent folder.
void writeFileAtomic(const std::filesystem::path& file,
                     const std::function<void(const std::filesystem::path& tmp)>& write);
/// Convenience: atomically writes a string.
void writeTextAtomic(const std::filesystem::path& file, const std::string& text);
/// Reads a whole file; throws mfcalib::Error("FILE: cannot open") when it cannot.
std::string readText(const std::filesystem::path& file);

}  // namespace mfcalib
