// Bad bags get one line naming the bag and the problem, never a crash: truncated, unindexed, wrong
// types, compressed storage that is not read, MCAP, and random damage.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "import/bag.hpp"
#include "import/bag_import.hpp"
#include "mfcalib/core/error.hpp"
#include "synthetic_rig.hpp"

using namespace mfcalib;
using namespace testbag;
namespace fs = std::filesystem;

namespace {

const fs::path& dir() {
  static const fs::path d = tempDir("bad");
  return d;
}

const RigStreams& streams() {
  static const RigStreams s = syntheticStreams(dir(), 0.3);
  return s;
}

bag::ImportOptions customAndRaw() {
  bag::ImportOptions o;
  o.lidar_topic = Topics{}.custom;
  o.image_topic = Topics{}.image;
  return o;
}

/// The import (and before it `info`) fails with one line that names the bag and contains `what`.
void expectRefused(const fs::path& bag, const std::string& what, const bag::ImportOptions& o = customAndRaw()) {
  try {
    const auto b = bag::openBag(bag);
    bag::formatBagInfo(*b);
    bag::importBag(*b, dir() / "out", o);
    FAIL() << bag << ": imported, expected a refusal containing '" << what << "'";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(bag.string(), 0), 0u) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(dir() / "out" / "capture.yaml"));
}

void writeBytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace

#ifdef MFCALIB_HAVE_ROSBAG

namespace {
fs::path goodRos1(rosbag::compression::CompressionType c = rosbag::compression::Uncompressed) {
  const fs::path p = dir() / (c == rosbag::compression::LZ4 ? "good_lz4.bag" : "good.bag");
  if (!fs::exists(p)) writeRos1(p, streams(), c);
  return p;
}
}  // namespace

TEST(BadBags, Ros1Truncated) {
  const auto good = fileBytes(goodRos1());
  for (double f : {0.001, 0.1, 0.5, 0.9, 0.99}) {
    const auto n = static_cast<std::size_t>(f * static_cast<double>(good.size()));
    const fs::path p = dir() / ("truncated_" + std::to_string(n) + ".bag");
    writeBytes(p, std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
    expectRefused(p, "truncated ROS 1 bag");
  }
}

TEST(BadBags, Ros1Unindexed) {
  // A recording cut short: the bag header's index_pos is still 0, and the index was never written.
  auto b = fileBytes(goodRos1());
  const std::string key = "index_pos=";
  const auto at = std::search(b.begin(), b.end(), key.begin(), key.end());
  ASSERT_NE(at, b.end());
  const std::size_t field = static_cast<std::size_t>(at - b.begin()) + key.size();
  std::uint64_t index_pos;
  std::memcpy(&index_pos, &b[field], 8);
  std::fill(b.begin() + static_cast<std::ptrdiff_t>(field), b.begin() + static_cast<std::ptrdiff_t>(field + 8), 0);
  b.resize(index_pos);
  writeBytes(dir() / "unindexed.bag", b);
  expectRefused(dir() / "unindexed.bag", "not indexed");
}

TEST(BadBags, Ros1WrongTypes) {
  const auto& s = streams();
  const Topics tp;
  // An Image's bytes on a topic that says PointCloud2 (with PointCloud2's MD5): the data does not fit.
  {
    rosbag::Bag bag((dir() / "wrong_data.bag").string(), rosbag::bagmode::Write);
    RawMessage m{"sensor_msgs/PointCloud2", "1158d486dd51d683ce2f1be655c3c181", "",
                 encodeImage(s.image, kT0, Wire::kRos1, false)};
    bag.write(tp.points, rosTime(kT0), m);
    bag.write(tp.image, rosTime(kT0), RawMessage{"sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743", "",
                                                 encodeImage(s.image, kT0, Wire::kRos1, false)});
    bag.write(tp.info, rosTime(kT0), RawMessage{"sensor_msgs/CameraInfo", "c9a58c1b0b154e0e6da7578cb991d214", "",
                                                encodeCameraInfo(s.camera, kT0, Wire::kRos1)});
  }
  bag::ImportOptions o;
  expectRefused(dir() / "wrong_data.bag", "topic /livox/points, message 0:", o);
  // Another definition under a known name (its MD5 differs): refused before decoding.
  {
    rosbag::Bag bag((dir() / "wrong_md5.bag").string(), rosbag::bagmode::Write);
    auto m = customMsg(encodeCustomMsg(s.frames[0], kT0, kT0, Wire::kRos1));
    m.md5 = "0123456789abcdef0123456789abcdef";
    bag.write(tp.custom, rosTime(kT0), m);
    bag.write(tp.image, rosTime(kT0), RawMessage{"sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743", "",
                                                 encodeImage(s.image, kT0, Wire::kRos1, false)});
    bag.write(tp.info, rosTime(kT0), RawMessage{"sensor_msgs/CameraInfo", "c9a58c1b0b154e0e6da7578cb991d214", "",
                                                encodeCameraInfo(s.camera, kT0, Wire::kRos1)});
  }
  expectRefused(dir() / "wrong_md5.bag", "with MD5 0123456789abcdef0123456789abcdef", o);
}

TEST(BadBags, Ros1IndexEntryOffTheMessageRecord) {
  // The first index data record (op 4, after the first chunk): its first entry's offset moved by
  // one byte, still inside the chunk. rosbag_storage would read a record header from the middle of
  // a record there.
  auto b = fileBytes(goodRos1());
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, &b[at], 4);
    return v;
  };
  std::size_t pos = 13;
  bool patched = false;
  while (!patched && pos + 8 < b.size()) {
    const std::uint32_t hlen = u32(pos);
    const std::string header(b.begin() + static_cast<std::ptrdiff_t>(pos + 4), b.begin() + static_cast<std::ptrdiff_t>(pos + 4 + hlen));
    const std::size_t data = pos + 4 + hlen + 4;
    if (header.find(std::string("op=\x04", 4)) != std::string::npos) {
      std::uint32_t offset = u32(data + 8);
      ++offset;
      std::memcpy(&b[data + 8], &offset, 4);
      patched = true;
    }
    pos = data + u32(data - 4);
  }
  ASSERT_TRUE(patched);
  writeBytes(dir() / "entry_off.bag", b);
  expectRefused(dir() / "entry_off.bag", "does not point at one of its messages");
}

TEST(BadBags, Ros1RandomDamageIsAnErrorOrAnImportNeverACrash) {
  // Bytes changed at random anywhere after the magic: rosbag_storage alone crashes on some of these
  // (an index entry pointing outside its chunk); every one must end in an import or an Error.
  for (const auto c : {rosbag::compression::Uncompressed, rosbag::compression::LZ4}) {
    const auto good = fileBytes(goodRos1(c));
    std::mt19937 rng(11);
    int refused = 0, imported = 0;
    for (int trial = 0; trial < 150; ++trial) {
      auto b = good;
      for (int k = 0; k < 3; ++k) b[13 + rng() % (b.size() - 13)] = static_cast<std::uint8_t>(rng());
      const fs::path p = dir() / "damaged.bag";
      writeBytes(p, b);
      try {
        bag::importBag(p, dir() / "damaged_out", customAndRaw());
        ++imported;
      } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).rfind(p.string(), 0), 0u) << e.what();
        ++refused;
      }
    }
    // Uncompressed, most changed bytes land in point data, which any value fits (145 of 150
    // import); compressed, every change breaks the chunk's decompression.
    EXPECT_GT(refused, 0);
    if (c == rosbag::compression::Uncompressed) {
      EXPECT_GT(imported, 0);
    }
  }
}

TEST(BadBags, CommandLineSaysWhatIsWrongInOneLine) {
  const auto good = fileBytes(goodRos1());
  const fs::path p = dir() / "cut.bag";
  writeBytes(p, std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2)));
  const std::string cmd = std::string(MFCALIB_BINARY) + " import " + p.string() + " -o " + (dir() / "cli").string() + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_TRUE(pipe);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof(buf), pipe)) out += buf;
  const int status = pclose(pipe);
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_EQ(out.rfind("mfcalib: error: " + p.string() + ": truncated ROS 1 bag: its index starts at byte ", 0), 0u) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

#endif  // MFCALIB_HAVE_ROSBAG

TEST(BadBags, Ros2TruncatedOrDamaged) {
  const fs::path good = dir() / "ros2_good";
  writeRos2(good, streams());
  const auto bytes = fileBytes(good / "ros2_good_0.db3");
  const fs::path cut = dir() / "ros2_cut";
  fs::create_directories(cut);
  writeBytes(cut / "cut.db3", std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(bytes.size() / 2)));
  expectRefused(cut / "cut.db3", "damaged or truncated ROS 2 bag");
  // Random damage: sqlite3 detects what it can; what it cannot is CDR that fails its bounds checks.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    auto b = bytes;
    for (int k = 0; k < 3; ++k) b[100 + rng() % (b.size() - 100)] = static_cast<std::uint8_t>(rng());
    writeBytes(cut / "damaged.db3", b);
    try {
      bag::importBag(cut / "damaged.db3", dir() / "ros2_damaged_out", customAndRaw());
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind((cut / "damaged.db3").string(), 0), 0u) << e.what();
    }
  }
}

TEST(BadBags, Ros2WrongTypes) {
  const auto& s = streams();
  const fs::path p = dir() / "ros2_wrong";
  Ros2Writer w(p);
  const int l = w.topic("/lidar", "sensor_msgs/msg/PointCloud2");
  const int i = w.topic("/image", "sensor_msgs/msg/Image");
  const int c = w.topic("/camera_info", "sensor_msgs/msg/CameraInfo");
  w.write(l, kT0, encodeCameraInfo(s.camera, kT0, Wire::kCdr));  // not a PointCloud2
  w.write(i, kT0, encodeImage(s.image, kT0, Wire::kCdr, false));
  w.write(c, kT0, encodeCameraInfo(s.camera, kT0, Wire::kCdr));
  w.close();
  expectRefused(p, "topic /lidar, message 0:", bag::ImportOptions{});
  // ROS 1 serialization in a ROS 2 bag is not CDR.
  const fs::path q = dir() / "ros2_not_cdr";
  Ros2Writer v(q);
  const int l2 = v.topic("/lidar", "livox_ros_driver2/msg/CustomMsg", "ros1");
  v.write(l2, kT0, encodeCustomMsg(s.frames[0], kT0, kT0, Wire::kRos1));
  v.write(v.topic("/image", "sensor_msgs/msg/Image"), kT0, encodeImage(s.image, kT0, Wire::kCdr, false));
  v.write(v.topic("/camera_info", "sensor_msgs/msg/CameraInfo"), kT0, encodeCameraInfo(s.camera, kT0, Wire::kCdr));
  v.close();
  expectRefused(q, "is serialized as 'ros1', not CDR", bag::ImportOptions{});
}

TEST(BadBags, CompressedAndMcapStorageAreRefusedByName) {
  // metadata.yaml saying zstd (message mode): refused before any message is read.
  const fs::path z = dir() / "ros2_zstd";
  {
    Ros2Writer w(z);
    w.topic("/lidar", "livox_ros_driver2/msg/CustomMsg");
    w.close("sqlite3", "zstd");
  }
  expectRefused(z, "compressed (zstd, MESSAGE mode)");
  // The same without metadata.yaml: the messages themselves are zstd frames.
  const fs::path m = dir() / "ros2_zstd_messages";
  {
    Ros2Writer w(m);
    const int l = w.topic("/lidar", "livox_ros_driver2/msg/CustomMsg");
    w.write(w.topic("/image", "sensor_msgs/msg/Image"), kT0, encodeImage(streams().image, kT0, Wire::kCdr, false));
    w.write(w.topic("/camera_info", "sensor_msgs/msg/CameraInfo"), kT0, encodeCameraInfo(streams().camera, kT0, Wire::kCdr));
    w.write(l, kT0, {0x28, 0xB5, 0x2F, 0xFD, 0, 0, 0, 0});
    w.close();
  }
  fs::remove(m / "metadata.yaml");
  expectRefused(m, "zstd-compressed (a ROS 2 bag compressed in message mode)", bag::ImportOptions{});
  // A file-mode compressed .db3.zstd.
  writeBytes(dir() / "bag_0.db3.zstd", {0x28, 0xB5, 0x2F, 0xFD, 1, 2, 3, 4});
  expectRefused(dir() / "bag_0.db3.zstd", "zstd-compressed");
  // MCAP, as a file and as a bag folder.
  writeBytes(dir() / "rig.mcap", {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n', 0, 0});
  expectRefused(dir() / "rig.mcap", "MCAP bag is not read");
  const fs::path mc = dir() / "ros2_mcap";
  {
    Ros2Writer w(mc);
    w.close("mcap");
  }
  expectRefused(mc, "MCAP storage is not read");
}

TEST(BadBags, NotABag) {
  const fs::path p = dir() / "notes.bag";
  std::ofstream(p) << "just some text\n";
  expectRefused(p, "is not a bag");
  std::ofstream(dir() / "empty.bag").close();
  expectRefused(dir() / "empty.bag", "is empty");
  std::ofstream(dir() / "old.bag") << "#ROSBAG V1.2\nxxxxxxxx";
  expectRefused(dir() / "old.bag", "format 1.2 is not read");
}
