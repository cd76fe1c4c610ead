#pragma once
// Never leave a partly written output: write to a temporary name in the same folder, then rename.
// A folder of files that belong together (a capture, a calibration result) is written the same
// way as a whole, so that a reader never sees new files beside old ones.
#include <filesystem>
#include <functional>
#include <string>

namespace mfcalib {

/// Calls write(tmp_path), then renames tmp_path to `file`. If write throws, the temporary is
/// removed and the exception propagates; `file` is untouched. Creates the parent folder. A folder
/// standing where the file should go is refused by name.
void writeFileAtomic(const std::filesystem::path& file,
                     const std::function<void(const std::filesystem::path& tmp)>& write);
/// Convenience: atomically writes a string.
void writeTextAtomic(const std::filesystem::path& file, const std::string& text);
/// Reads a whole regular file (at most 1 GB); throws mfcalib::Error("FILE: ...") when it cannot
/// (missing, a folder, a FIFO or a device, too large).
std::string readText(const std::filesystem::path& file);

/// Writes the folder `dir` as a whole: write(tmp) fills a fresh temporary folder beside it
/// (".NAME.partial-PID-N"), which then takes the place of `dir` in one step: a rename when `dir`
/// does not exist, an atomic exchange of the two folders (Linux renameat2 RENAME_EXCHANGE) when it
/// does, after which the old contents are removed. At every moment `dir` is either the whole old
/// folder or the whole new one, whenever the process is killed. Where the file system cannot
/// exchange, the old folder is renamed aside first, so that `dir` is briefly absent, never mixed.
///
/// An existing `dir` is replaced only when it is empty or holds `marker` (e.g. "capture.yaml"):
/// a folder of other files is refused, never deleted. If write throws, the temporary folder is
/// removed and `dir` is untouched. Temporary folders left by killed processes (their PID is gone)
/// are removed by the next write beside them. Returns the final path (symbolic links resolved).
std::filesystem::path writeFolderAtomic(const std::filesystem::path& dir, const std::string& marker,
                                        const std::function<void(const std::filesystem::path& tmp)>& write);

/// Throws mfcalib::Error naming `dir` when writeFolderAtomic(dir, marker, ...) would refuse it
/// (not a folder, a folder of other files, "." or ".."): lets a tool say so before its work.
void checkFolderReplaceable(const std::filesystem::path& dir, const std::string& marker);

}  // namespace mfcalib
