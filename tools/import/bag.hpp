#pragma once
// A recorded bag, whatever its storage: the topics it holds and their messages' bytes, in time order.
//   ROS 1 bags (v2.0, chunks uncompressed, bz2 or lz4) through Debian's librosbag-storage-dev, after
//     a structural check of our own (ros1_check.hpp): rosbag_storage trusts the file's index and
//     reads wherever a damaged one points;
//   ROS 2 bags in sqlite3 storage (a .db3 file, or the bag folder with metadata.yaml and its .db3
//     files) through sqlite3, the messages in CDR.
// Refused by name, one line each: MCAP storage, compressed ROS 2 bags, ROS 1 bags older than v2.0,
// unindexed ROS 1 bags (a recording that was cut short) and truncated or damaged files.
// Times are the recorder's receive times in nanoseconds (ROS 1 record time, ROS 2 `timestamp`).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "import/wire.hpp"

namespace mfcalib::bag {

struct BagTopic {
  std::string name, type;
  std::uint64_t count = 0;
  std::int64_t first_ns = 0, last_ns = 0;  ///< receive times of its first and last message
};

/// fn(time_ns, data, size) for one message. The bytes are valid during the call only.
using MessageFn = std::function<void(std::int64_t, const std::uint8_t*, std::size_t)>;

class Bag {
 public:
  virtual ~Bag() = default;
  const std::filesystem::path& path() const { return path_; }
  /// "ROS 1 bag v2.0 (lz4 chunks)", "ROS 2 bag (sqlite3, 2 files)".
  virtual std::string format() const = 0;
  virtual Dialect dialect() const = 0;
  /// Every topic, sorted by name.
  virtual const std::vector<BagTopic>& topics() const = 0;
  /// Receive times of a topic's messages, ascending.
  virtual std::vector<std::int64_t> times(const std::string& topic) = 0;
  /// The topic's messages received in [begin_ns, end_ns), in time order.
  virtual void read(const std::string& topic, std::int64_t begin_ns, std::int64_t end_ns, const MessageFn& fn) = 0;

  const BagTopic* topic(const std::string& name) const;
  std::int64_t startNs() const;  ///< the first message's time (0 for an empty bag)
  std::int64_t endNs() const;

 protected:
  explicit Bag(std::filesystem::path path) : path_(std::move(path)) {}

 private:
  std::filesystem::path path_;
};

/// True when `path` looks like a bag by its content: a ROS 1 bag, an sqlite3 file, an MCAP file, or a
/// folder holding metadata.yaml (for `mfcalib info` to tell a bag from a capture folder).
bool looksLikeBag(const std::filesystem::path& path);

/// Opens a bag; throws mfcalib::Error("BAG: problem") for what is not read (see above).
std::unique_ptr<Bag> openBag(const std::filesystem::path& path);

/// Built with the ROS 1 reader (librosbag-storage-dev was found).
bool haveRos1Reader();

}  // namespace mfcalib::bag
