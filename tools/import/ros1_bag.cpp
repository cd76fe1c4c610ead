// ROS 1 bags through Debian's rosbag_storage (no ROS installation, no master), after the structural
// check of ros1_check.hpp. Messages are copied out as their serialized bytes (MessageInstance::write),
// so no generated message type is needed; the types are checked by name and MD5 sum.
#include "import/ros1_bag.hpp"

#include "mfcalib/core/error.hpp"

#ifdef MFCALIB_HAVE_ROSBAG
#include <console_bridge/console.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <map>

#include "import/messages.hpp"
#include "import/ros1_check.hpp"

namespace mfcalib::bag {

namespace {

// MD5 sums of the definitions decoded in messages.cpp (ROS 1 names a definition by its sum).
const char* knownMd5(const std::string& type) {
  static const std::map<std::string, const char*> sums = {
      {"sensor_msgs/PointCloud2", "1158d486dd51d683ce2f1be655c3c181"},
      {"sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743"},
      {"sensor_msgs/CompressedImage", "8f7a12909da2c9d3332d540a0977563f"},
      {"sensor_msgs/CameraInfo", "c9a58c1b0b154e0e6da7578cb991d214"},
      {"livox_ros_driver/CustomMsg", "e4d6829bdfe657cb6c21a746c86b21a6"},
      {"livox_ros_driver2/CustomMsg", "e4d6829bdfe657cb6c21a746c86b21a6"},
  };
  const auto it = sums.find(type);
  return it == sums.end() ? nullptr : it->second;
}

class Ros1Bag : public Bag {
 public:
  explicit Ros1Bag(const std::filesystem::path& path) : Bag(path), structure_(checkRos1Structure(path)) {
    // rosbag_storage logs through console_bridge; a library does not print.
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
    try {
      bag_.open(path.string(), rosbag::bagmode::Read);
      rosbag::View all(bag_);
      for (const rosbag::ConnectionInfo* c : all.getConnections()) {
        connections_[c->topic].push_back(c->id);
        auto& info = types_[c->topic];
        if (!info.first.empty() && (info.first != c->datatype || info.second != c->md5sum))
          throw Error(path, "topic " + c->topic + " is recorded with two types (" + info.first + ", " + c->datatype + ")");
        info = {c->datatype, c->md5sum};
      }
    } catch (const rosbag::BagException& e) {
      throw Error(path, std::string("ROS 1 bag cannot be read: ") + e.what());
    }
    for (const auto& [name, ids] : connections_) {
      BagTopic t;
      t.name = name;
      t.type = types_[name].first;
      bool first = true;
      for (const auto& chunk : structure_.chunks)
        for (const auto id : ids) {
          const auto it = chunk.entries.find(id);
          if (it == chunk.entries.end()) continue;
          for (const auto& e : it->second) {
            t.first_ns = first ? e.time_ns : std::min(t.first_ns, e.time_ns);
            t.last_ns = first ? e.time_ns : std::max(t.last_ns, e.time_ns);
            first = false;
            ++t.count;
          }
        }
      topics_.push_back(t);
    }
    std::sort(topics_.begin(), topics_.end(), [](const BagTopic& a, const BagTopic& b) { return a.name < b.name; });
  }

  std::string format() const override {
    std::string c;
    for (const auto& k : structure_.compressions) c += (c.empty() ? "" : ", ") + (k == "none" ? std::string("uncompressed") : k);
    return "ROS 1 bag v2.0 (" + (c.empty() ? std::string("no") : c) + " chunks)";
  }
  Dialect dialect() const override { return Dialect::kRos1; }
  const std::vector<BagTopic>& topics() const override { return topics_; }

  std::vector<std::int64_t> times(const std::string& topic) override {
    std::vector<std::int64_t> out;
    for (const auto& chunk : structure_.chunks)
      for (const auto id : idsOf(topic)) {
        const auto it = chunk.entries.find(id);
        if (it != chunk.entries.end())
          for (const auto& e : it->second) out.push_back(e.time_ns);
      }
    std::sort(out.begin(), out.end());
    return out;
  }

  void read(const std::string& topic, std::int64_t begin_ns, std::int64_t end_ns, const MessageFn& fn) override {
    const auto& [type, md5] = types_.at(topic);
    const char* expected = knownMd5(typeKey(type));
    if (expected && md5 != "*" && md5 != expected)
      throw Error(path(), "topic " + topic + " has type " + type + " with MD5 " + md5 + ", not the definition read here (" +
                              expected + ")");
    const auto& ids = idsOf(topic);
    checkRos1Chunks(path(), structure_, std::set<std::uint32_t>(ids.begin(), ids.end()), begin_ns, end_ns);
    if (end_ns <= begin_ns || end_ns <= 0) return;
    ros::Time begin, end;
    begin.fromNSec(static_cast<std::uint64_t>(std::max<std::int64_t>(begin_ns, 0)));
    end.fromNSec(static_cast<std::uint64_t>(end_ns - 1));  // View's range is closed
    try {
      rosbag::View view(bag_, rosbag::TopicQuery(topic), begin, end);
      std::vector<std::uint8_t> buffer;
      for (const rosbag::MessageInstance& m : view) {
        buffer.resize(m.size());
        ros::serialization::OStream s(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
        m.write(s);
        fn(static_cast<std::int64_t>(m.getTime().toNSec()), buffer.data(), buffer.size());
      }
    } catch (const rosbag::BagException& e) {
      throw Error(path(), std::string("ROS 1 bag cannot be read: ") + e.what());
    } catch (const ros::Exception& e) {
      throw Error(path(), std::string("ROS 1 bag cannot be read: ") + e.what());
    }
  }

 private:
  const std::vector<std::uint32_t>& idsOf(const std::string& topic) const {
    const auto it = connections_.find(topic);
    if (it == connections_.end()) throw Error(path(), "has no topic " + topic);
    return it->second;
  }
  Ros1Structure structure_;
  rosbag::Bag bag_;
  std::vector<BagTopic> topics_;
  std::map<std::string, std::vector<std::uint32_t>> connections_;
  std::map<std::string, std::pair<std::string, std::string>> types_;  // topic -> (type, md5)
};

}  // namespace

bool haveRos1Reader() { return true; }

std::unique_ptr<Bag> openRos1Bag(const std::filesystem::path& path) { return std::make_unique<Ros1Bag>(path); }

}  // namespace mfcalib::bag

#else

namespace mfcalib::bag {
bool haveRos1Reader() { return false; }
std::unique_ptr<Bag> openRos1Bag(const std::filesystem::path& path) {
  throw Error(path, "is a ROS 1 bag, and this build has no ROS 1 reader (install librosbag-storage-dev and rebuild)");
}
}  // namespace mfcalib::bag

#endif
