#include "mfcalib/core/atomic_file.hpp"

#include <signal.h>
#include <stdio.h>  // renameat2
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

namespace {

std::atomic<unsigned> counter{0};

std::string uniqueSuffix() { return std::to_string(::getpid()) + "-" + std::to_string(counter++); }

// ".NAME.partial-PID-N" and ".NAME.old-PID-N" beside `name`: the process that made them is gone
// (it was killed between its writes and its clean-up), so nobody will ever finish or read them.
void removeStaleSiblings(const fs::path& parent, const std::string& name) {
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    for (const char* kind : {".partial-", ".old-"}) {
      const std::string prefix = "." + name + kind;
      if (entry.rfind(prefix, 0) != 0) continue;
      const std::string rest = entry.substr(prefix.size());
      const std::size_t dash = rest.find('-');
      if (dash == 0 || dash == std::string::npos) continue;
      const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
      if (pid <= 0 || pid == ::getpid()) continue;
      if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
        std::error_code rm;
        fs::remove_all(it->path(), rm);
      }
    }
  }
}

std::string errnoText(int err) { return std::strerror(err); }

}  // namespace

void writeFileAtomic(const fs::path& file, const std::function<void(const fs::path& tmp)>& write) {
  std::error_code ec;
  if (fs::is_directory(fs::status(file, ec)))
    throw Error(file, "is a folder: cannot write a file in its place");
  ec.clear();  // a file that does not exist yet is the usual case
  if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  if (ec) throw Error(file, "cannot create folder: " + ec.message());
  // Keep the extension last: some writers (OIIO) pick the format from it.
  const fs::path tmp = file.parent_path() / (".tmp-" + uniqueSuffix() + "-" + file.filename().string());
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    const int err = errno;
    fs::remove(tmp, ec);
    throw Error(file, "cannot write: " + errnoText(err));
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

std::string readText(const fs::path& file) { return readBoundedText(file, "", std::size_t{1} << 30); }

namespace {

// The folder writeFolderAtomic() will replace: `dir` with a symbolic link to a folder resolved;
// refused when it must not be replaced.
fs::path replaceableTarget(const fs::path& dir, const std::string& marker, bool* exists) {
  std::error_code ec;
  fs::path target = dir.lexically_normal();
  if (target.filename().empty() && target.has_parent_path()) target = target.parent_path();  // "out/"
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    const fs::path resolved = fs::canonical(target, ec);
    if (ec) throw Error(dir, "is a symbolic link that does not lead to a folder (" + ec.message() + ")");
    target = resolved;
  }
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..")
    throw Error(dir, "give the output folder by name (it is replaced as a whole), not '" + dir.string() + "'");
  const fs::file_status st = fs::status(target, ec);
  *exists = fs::exists(st);
  if (*exists) {
    if (!fs::is_directory(st)) throw Error(dir, "exists and is not a folder");
    const bool empty = fs::is_empty(target, ec);
    if (ec) throw Error(dir, "cannot list the folder: " + ec.message());
    if (!empty && !fs::exists(target / marker, ec))
      throw Error(dir, "is a folder of other files (it holds no " + marker +
                           "): not replaced; give a new or an empty folder");
  }
  return target;
}

}  // namespace

void checkFolderReplaceable(const fs::path& dir, const std::string& marker) {
  bool exists = false;
  (void)replaceableTarget(dir, marker, &exists);
}

fs::path writeFolderAtomic(const fs::path& dir, const std::string& marker,
                           const std::function<void(const fs::path& tmp)>& write) {
  std::error_code ec;
  bool exists = false;
  const fs::path target = replaceableTarget(dir, marker, &exists);
  const std::string name = target.filename().string();
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw Error(dir, "cannot create the parent folder: " + ec.message());
  removeStaleSiblings(parent, name);

  const fs::path tmp = parent / ("." + name + ".partial-" + uniqueSuffix());
  fs::create_directory(tmp, ec);
  if (ec) throw Error(dir, "cannot create a temporary folder beside it: " + ec.message());
  try {
    write(tmp);
  } catch (const Error& e) {
    fs::remove_all(tmp, ec);
    // Said of the final name: the temporary folder is a detail the user never sees.
    std::string what = e.what();
    const std::string from = tmp.string(), to = target.string();
    for (std::size_t at = what.find(from); at != std::string::npos; at = what.find(from, at + to.size()))
      what.replace(at, from.size(), to);
    throw Error(what, e.code());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  if (!exists) {
    if (::rename(tmp.c_str(), target.c_str()) != 0) {
      const int err = errno;
      fs::remove_all(tmp, ec);
      throw Error(dir, "cannot move the finished folder into place: " + errnoText(err));
    }
    return target;
  }
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp, ec);  // now the old contents
    return target;
  }
  const int err = errno;
  if (err != EINVAL && err != ENOSYS && err != ENOTSUP) {
    fs::remove_all(tmp, ec);
    throw Error(dir, "cannot replace the folder: " + errnoText(err));
  }
  // No atomic exchange here: the old folder steps aside, the new one takes its name.
  const fs::path old = parent / ("." + name + ".old-" + uniqueSuffix());
  if (::rename(target.c_str(), old.c_str()) != 0) {
    const int e = errno;
    fs::remove_all(tmp, ec);
    throw Error(dir, "cannot replace the folder: " + errnoText(e));
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const int e = errno;
    ::rename(old.c_str(), target.c_str());
    fs::remove_all(tmp, ec);
    throw Error(dir, "cannot move the finished folder into place: " + errnoText(e));
  }
  fs::remove_all(old, ec);
  return target;
}

}  // namespace mfcalib
