#include "import/bag.hpp"

#include <cstring>
#include <fstream>

#include "import/ros1_bag.hpp"
#include "import/ros2_bag.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::bag {

namespace fs = std::filesystem;

namespace {

std::string head(const fs::path& p, std::size_t n) {
  std::ifstream in(p, std::ios::binary);
  std::string b(n, '\0');
  in.read(b.data(), static_cast<std::streamsize>(n));
  b.resize(static_cast<std::size_t>(in.gcount()));
  return b;
}

const char kMcapMagic[] = "\x89MCAP0\r\n";

// Never throws: a folder that cannot be read, or whose capture.yaml is a dangling link or a link
// loop, is not a bag, and the capture reader then says what is wrong with it.
bool folderIsBag(const fs::path& p) {
  std::error_code ec;
  if (fs::exists(p / "metadata.yaml", ec)) return true;
  if (fs::symlink_status(p / "capture.yaml", ec).type() != fs::file_type::not_found) return false;
  for (fs::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".db3" || it->path().extension() == ".mcap") return true;
  return false;
}

}  // namespace

const BagTopic* Bag::topic(const std::string& name) const {
  for (const auto& t : topics())
    if (t.name == name) return &t;
  return nullptr;
}

std::int64_t Bag::startNs() const {
  bool any = false;
  std::int64_t t = 0;
  for (const auto& tp : topics())
    if (tp.count) {
      t = any ? std::min(t, tp.first_ns) : tp.first_ns;
      any = true;
    }
  return t;
}

std::int64_t Bag::endNs() const {
  bool any = false;
  std::int64_t t = 0;
  for (const auto& tp : topics())
    if (tp.count) {
      t = any ? std::max(t, tp.last_ns) : tp.last_ns;
      any = true;
    }
  return t;
}

bool looksLikeBag(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return folderIsBag(path);
  if (!fs::is_regular_file(path, ec)) return false;
  const std::string h = head(path, 16);
  return h.rfind("#ROSBAG V", 0) == 0 || h.rfind("SQLite format 3", 0) == 0 || h.rfind(std::string(kMcapMagic, 8), 0) == 0 ||
         path.extension() == ".bag" || path.extension() == ".db3" || path.extension() == ".mcap";
}

std::unique_ptr<Bag> openBag(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    for (const auto& e : fs::directory_iterator(path))
      if (e.path().extension() == ".mcap" && !fs::exists(path / "metadata.yaml"))
        throw Error(e.path(), "ROS 2 bag in MCAP storage is not read (no MCAP reader is packaged for Debian 12); "
                              "`ros2 bag convert` writes it as sqlite3");
    return openRos2Bag(path);
  }
  if (!fs::exists(path, ec)) throw Error(path, "does not exist");
  const std::string h = head(path, 16);
  if (h.rfind("#ROSBAG V", 0) == 0) return openRos1Bag(path);
  if (h.rfind(std::string(kMcapMagic, 8), 0) == 0)
    throw Error(path, "MCAP bag is not read (no MCAP reader is packaged for Debian 12); `ros2 bag convert` writes it as sqlite3");
  if (h.rfind("SQLite format 3", 0) == 0) return openRos2Bag(path);
  if (h.size() >= 4 && std::memcmp(h.data(), "\x28\xB5\x2F\xFD", 4) == 0)
    throw Error(path, "is zstd-compressed (a ROS 2 bag compressed in file mode), which is not read; "
                      "`ros2 bag convert` writes it uncompressed");
  if (h.empty()) throw Error(path, "is empty");
  throw Error(path, "is not a bag (neither a ROS 1 bag, an sqlite3 ROS 2 bag, nor MCAP)");
}

}  // namespace mfcalib::bag
