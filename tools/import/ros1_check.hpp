#pragma once
// A structural check of a ROS 1 bag (format v2.0) before rosbag_storage reads it. rosbag_storage
// follows the file's index wherever it points: an index entry damaged by a single byte makes it read
// outside its chunk buffer and crash. This walks the records the index names, checks every length
// and offset against the file, and, for the chunks an import reads, decompresses them and checks
// that each index entry lands on a message record of its connection. Problems throw
// mfcalib::Error("BAG: problem") in one line: not indexed (a recording cut short), truncated,
// damaged at byte N, unknown compression.
//
// The format: "#ROSBAG V2.0\n", a bag header record (op 3: index_pos, conn_count, chunk_count), the
// chunks (op 5, each followed by one index data record per connection, op 4), and from index_pos
// the connection records (op 7) and chunk info records (op 6). A record is uint32 header length,
// header fields ("name=value", each with a uint32 length), uint32 data length, data.
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace mfcalib::bag {

struct Ros1IndexEntry {
  std::int64_t time_ns = 0;
  std::uint32_t offset = 0;  ///< of the message record in the decompressed chunk
};

struct Ros1Chunk {
  std::uint64_t pos = 0;            ///< of the chunk record in the file
  std::string compression;          ///< "none", "bz2", "lz4"
  std::uint32_t size = 0;           ///< decompressed bytes
  std::uint64_t data_pos = 0;       ///< of the (compressed) data in the file
  std::uint32_t data_len = 0;
  std::map<std::uint32_t, std::vector<Ros1IndexEntry>> entries;  ///< per connection id
};

struct Ros1Structure {
  std::uint64_t file_size = 0;
  std::uint64_t index_pos = 0;
  std::map<std::uint32_t, std::string> connection_topics;  ///< connection id -> topic
  std::vector<Ros1Chunk> chunks;
  std::set<std::string> compressions;
};

/// The file-level check: header, index section, chunk headers and their index records.
Ros1Structure checkRos1Structure(const std::filesystem::path& bag);

/// The deep check of the chunks holding entries of `connections` in [begin_ns, end_ns).
void checkRos1Chunks(const std::filesystem::path& bag, const Ros1Structure& s, const std::set<std::uint32_t>& connections,
                     std::int64_t begin_ns, std::int64_t end_ns);

}  // namespace mfcalib::bag
