#include "import/ros1_check.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <cstring>
#include <fstream>

#include "mfcalib/core/error.hpp"

namespace mfcalib::bag {

namespace fs = std::filesystem;

namespace {

constexpr std::uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpIndex = 0x04, kOpChunk = 0x05, kOpChunkInfo = 0x06,
                       kOpConnection = 0x07;

std::uint32_t le32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
std::uint64_t le64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
std::int64_t timeNs(const std::uint8_t* p) { return static_cast<std::int64_t>(le32(p)) * 1000000000LL + le32(p + 4); }

using Fields = std::map<std::string, std::string>;

// Header fields of a record: uint32 length, "name=value". False when they do not fit exactly.
bool parseFields(const std::uint8_t* p, std::size_t n, Fields* out) {
  std::size_t i = 0;
  while (i < n) {
    if (n - i < 4) return false;
    const std::uint32_t len = le32(p + i);
    i += 4;
    if (len > n - i) return false;
    const char* f = reinterpret_cast<const char*>(p + i);
    const void* eq = std::memchr(f, '=', len);
    if (!eq) return false;
    const std::size_t k = static_cast<const char*>(eq) - f;
    (*out)[std::string(f, k)] = std::string(f + k + 1, len - k - 1);
    i += len;
  }
  return true;
}

struct Record {
  std::uint64_t pos = 0, end = 0;  ///< [pos, end) in the file (or chunk)
  Fields fields;
  std::uint64_t data_pos = 0;
  std::uint32_t data_len = 0;
  std::uint8_t op() const {
    const auto it = fields.find("op");
    return it != fields.end() && it->second.size() == 1 ? static_cast<std::uint8_t>(it->second[0]) : 0;
  }
};

class File {
 public:
  explicit File(const fs::path& p) : path_(p), in_(p, std::ios::binary) {
    if (!in_) throw Error(p, "cannot open");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
  }
  std::uint64_t size() const { return size_; }
  [[noreturn]] void damaged(std::uint64_t at, const std::string& what) const {
    throw Error(path_, "damaged ROS 1 bag at byte " + std::to_string(at) + ": " + what);
  }
  std::vector<std::uint8_t> read(std::uint64_t pos, std::uint64_t n) {
    if (pos > size_ || n > size_ - pos) throw Error(path_, "truncated ROS 1 bag: " + std::to_string(n) + " bytes wanted at byte " +
                                                      std::to_string(pos) + " of " + std::to_string(size_));
    std::vector<std::uint8_t> b(n);
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(n));
    if (!in_) throw Error(path_, "read error at byte " + std::to_string(pos));
    return b;
  }
  /// The record at `pos`, its data not read; must end by `limit`.
  Record record(std::uint64_t pos, std::uint64_t limit, const char* what) {
    Record r;
    r.pos = pos;
    if (limit > size_) limit = size_;
    if (pos + 4 > limit) truncatedOr(pos, limit, what);
    const std::uint32_t hlen = le32(read(pos, 4).data());
    if (hlen > limit - pos - 4) truncatedOr(pos, limit, what);
    const auto h = read(pos + 4, hlen);
    if (!parseFields(h.data(), h.size(), &r.fields)) damaged(pos, std::string("malformed header of ") + what);
    const std::uint64_t dl = pos + 4 + hlen;
    if (dl + 4 > limit) truncatedOr(pos, limit, what);
    r.data_len = le32(read(dl, 4).data());
    r.data_pos = dl + 4;
    if (r.data_len > limit - r.data_pos) truncatedOr(pos, limit, what);
    r.end = r.data_pos + r.data_len;
    return r;
  }

 private:
  [[noreturn]] void truncatedOr(std::uint64_t pos, std::uint64_t limit, const char* what) {
    if (limit >= size_) throw Error(path_, std::string("truncated ROS 1 bag: the file ends inside ") + what + " at byte " +
                                               std::to_string(pos) + " (" + std::to_string(size_) + " bytes)");
    damaged(pos, std::string(what) + " overruns its section");
  }
  fs::path path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

const std::string& field(const File& f, const Record& r, const char* name, std::size_t size, const char* what) {
  const auto it = r.fields.find(name);
  if (it == r.fields.end() || (size && it->second.size() != size))
    f.damaged(r.pos, std::string(what) + " without a valid '" + name + "' field");
  return it->second;
}
std::uint32_t field32(const File& f, const Record& r, const char* name, const char* what) {
  return le32(reinterpret_cast<const std::uint8_t*>(field(f, r, name, 4, what).data()));
}
std::uint64_t field64(const File& f, const Record& r, const char* name, const char* what) {
  return le64(reinterpret_cast<const std::uint8_t*>(field(f, r, name, 8, what).data()));
}

}  // namespace

namespace {

struct ChunkInfo {
  std::uint64_t pos;
  std::uint32_t messages;
};

struct BagHeader {
  Record record;
  std::uint32_t conn_count, chunk_count;
};

/// The magic line and the bag header record: the index's position and what it announces.
BagHeader readBagHeader(File& f, const fs::path& bag, Ros1Structure* s) {
  if (f.size() < 13) throw Error(bag, "not a ROS 1 bag (" + std::to_string(f.size()) + " bytes)");
  const auto magic = f.read(0, 13);
  const std::string m(magic.begin(), magic.end());
  if (m.rfind("#ROSBAG V", 0) != 0) throw Error(bag, "not a ROS 1 bag");
  if (m != "#ROSBAG V2.0\n") throw Error(bag, "ROS 1 bag format " + m.substr(9, 3) + " is not read (only 2.0; `rosbag fix` upgrades it)");

  const Record header = f.record(13, f.size(), "the bag header");
  if (header.op() != kOpBagHeader) f.damaged(13, "the first record is not the bag header");
  s->index_pos = field64(f, header, "index_pos", "bag header");
  const std::uint32_t conn_count = field32(f, header, "conn_count", "bag header");
  const std::uint32_t chunk_count = field32(f, header, "chunk_count", "bag header");
  if (s->index_pos == 0)
    throw Error(bag, "ROS 1 bag is not indexed (its recording did not finish); `rosbag reindex` rebuilds the index");
  if (s->index_pos > f.size())
    throw Error(bag, "truncated ROS 1 bag: its index starts at byte " + std::to_string(s->index_pos) + " but the file has " +
                         std::to_string(f.size()) + " bytes");
  if (s->index_pos < header.end) f.damaged(13, "index_pos points into the bag header");
  return {header, conn_count, chunk_count};
}

/// The index section: connections, then chunk infos, as many as the header announces.
std::vector<ChunkInfo> readIndex(File& f, const BagHeader& header, Ros1Structure* s) {
  std::vector<ChunkInfo> infos;
  for (std::uint64_t pos = s->index_pos; pos < f.size();) {
    const Record r = f.record(pos, f.size(), "an index record");
    if (r.op() == kOpConnection) {
      const std::uint32_t conn = field32(f, r, "conn", "connection record");
      const std::string topic = field(f, r, "topic", 0, "connection record");
      Fields info;
      const auto data = f.read(r.data_pos, r.data_len);
      if (!parseFields(data.data(), data.size(), &info) || !info.count("type"))
        f.damaged(r.pos, "malformed connection header of topic " + topic);
      s->connection_topics[conn] = topic;
    } else if (r.op() == kOpChunkInfo) {
      if (field32(f, r, "ver", "chunk info") != 1) f.damaged(r.pos, "chunk info of an unknown version");
      const std::uint64_t chunk_pos = field64(f, r, "chunk_pos", "chunk info");
      const std::uint32_t count = field32(f, r, "count", "chunk info");
      field64(f, r, "start_time", "chunk info");
      field64(f, r, "end_time", "chunk info");
      if (r.data_len != 8ull * count) f.damaged(r.pos, "chunk info of the wrong size");
      const auto data = f.read(r.data_pos, r.data_len);
      std::uint64_t messages = 0;
      for (std::uint32_t i = 0; i < count; ++i) messages += le32(data.data() + 8 * i + 4);
      if (chunk_pos < header.record.end || chunk_pos >= s->index_pos) f.damaged(r.pos, "chunk info points outside the chunks");
      infos.push_back({chunk_pos, static_cast<std::uint32_t>(messages)});
    } else {
      f.damaged(r.pos, "unexpected record (op " + std::to_string(r.op()) + ") in the index");
    }
    pos = r.end;
  }
  if (s->connection_topics.size() != header.conn_count)
    f.damaged(s->index_pos, "the header announces " + std::to_string(header.conn_count) + " connections, the index holds " +
                                std::to_string(s->connection_topics.size()));
  if (infos.size() != header.chunk_count)
    f.damaged(s->index_pos, "the header announces " + std::to_string(header.chunk_count) + " chunks, the index holds " +
                                std::to_string(infos.size()));
  return infos;
}

/// One chunk record and the index data records after it, checked against its chunk info.
Ros1Chunk readChunk(File& f, const fs::path& bag, const ChunkInfo& info, Ros1Structure* s) {
  const Record c = f.record(info.pos, s->index_pos, "a chunk");
  if (c.op() != kOpChunk) f.damaged(info.pos, "chunk info points at a record that is not a chunk");
  Ros1Chunk chunk;
  chunk.pos = info.pos;
  chunk.compression = field(f, c, "compression", 0, "chunk");
  chunk.size = field32(f, c, "size", "chunk");
  chunk.data_pos = c.data_pos;
  chunk.data_len = c.data_len;
  if (chunk.compression != "none" && chunk.compression != "bz2" && chunk.compression != "lz4")
    throw Error(bag, "ROS 1 bag chunk at byte " + std::to_string(info.pos) + " is compressed with '" + chunk.compression +
                         "', which is not read (none, bz2 and lz4 are)");
  if (chunk.compression == "none" && chunk.size != chunk.data_len) f.damaged(info.pos, "uncompressed chunk of the wrong size");
  // A recorder closes a chunk at about 768 KB; one message may make it larger, but not 1 GiB.
  if (chunk.size > (1u << 30)) f.damaged(info.pos, "chunk states " + std::to_string(chunk.size) + " bytes");
  s->compressions.insert(chunk.compression);
  std::uint64_t entries = 0;
  for (std::uint64_t pos = c.end; pos < s->index_pos;) {
    const Record r = f.record(pos, s->index_pos, "an index data record");
    if (r.op() != kOpIndex) break;  // the next chunk
    if (field32(f, r, "ver", "index data") != 1) f.damaged(r.pos, "index data of an unknown version");
    const std::uint32_t conn = field32(f, r, "conn", "index data");
    const std::uint32_t count = field32(f, r, "count", "index data");
    if (r.data_len != 12ull * count) f.damaged(r.pos, "index data of the wrong size");
    if (!s->connection_topics.count(conn)) f.damaged(r.pos, "index data of an unknown connection");
    const auto data = f.read(r.data_pos, r.data_len);
    auto& list = chunk.entries[conn];
    for (std::uint32_t i = 0; i < count; ++i) {
      const Ros1IndexEntry e{timeNs(data.data() + 12 * i), le32(data.data() + 12 * i + 8)};
      if (e.offset >= chunk.size) f.damaged(r.pos, "index entry points beyond its chunk");
      list.push_back(e);
    }
    entries += count;
    pos = r.end;
  }
  if (entries != info.messages) f.damaged(info.pos, "the chunk's index and its chunk info disagree on its messages");
  return chunk;
}

}  // namespace

Ros1Structure checkRos1Structure(const fs::path& bag) {
  File f(bag);
  Ros1Structure s;
  s.file_size = f.size();
  const BagHeader header = readBagHeader(f, bag, &s);
  for (const auto& info : readIndex(f, header, &s)) s.chunks.push_back(readChunk(f, bag, info, &s));
  return s;
}

void checkRos1Chunks(const fs::path& bag, const Ros1Structure& s, const std::set<std::uint32_t>& connections,
                     std::int64_t begin_ns, std::int64_t end_ns) {
  File f(bag);
  for (const auto& c : s.chunks) {
    bool wanted = false;
    for (const auto conn : connections) {
      const auto it = c.entries.find(conn);
      if (it != c.entries.end())
        for (const auto& e : it->second) wanted |= e.time_ns >= begin_ns && e.time_ns < end_ns;
    }
    if (!wanted) continue;
    const auto raw = f.read(c.data_pos, c.data_len);
    std::vector<std::uint8_t> data;
    if (c.compression == "none") {
      data = raw;
    } else {
      data.resize(c.size);
      unsigned int n = c.size;
      const int rc = c.compression == "bz2"
                         ? BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(data.data()), &n,
                                                      const_cast<char*>(reinterpret_cast<const char*>(raw.data())),
                                                      static_cast<unsigned int>(raw.size()), 0, 0)
                         : roslz4_buffToBuffDecompress(const_cast<char*>(reinterpret_cast<const char*>(raw.data())),
                                                       static_cast<unsigned int>(raw.size()),
                                                       reinterpret_cast<char*>(data.data()), &n);
      if (rc != 0 || n != c.size) f.damaged(c.pos, c.compression + " chunk does not decompress to its stated size");
    }
    // The records inside: message data (op 2) and connection (op 7) records, exactly filling the chunk.
    std::map<std::uint32_t, std::uint32_t> message_conn;  // offset -> connection
    for (std::size_t pos = 0; pos < data.size();) {
      const auto bad = [&](const char* what) { f.damaged(c.pos, std::string(what) + " at offset " + std::to_string(pos) + " of a chunk"); };
      if (data.size() - pos < 4) bad("a record overruns the chunk");
      const std::uint32_t hlen = le32(data.data() + pos);
      if (hlen > data.size() - pos - 4) bad("a record overruns the chunk");
      Fields fields;
      if (!parseFields(data.data() + pos + 4, hlen, &fields)) bad("a malformed record header");
      const std::size_t dl = pos + 4 + hlen;
      if (data.size() - dl < 4) bad("a record overruns the chunk");
      const std::uint32_t dlen = le32(data.data() + dl);
      if (dlen > data.size() - dl - 4) bad("a record overruns the chunk");
      const auto op = fields.count("op") && fields["op"].size() == 1 ? static_cast<std::uint8_t>(fields["op"][0]) : 0;
      if (op == kOpMessage) {
        if (!fields.count("conn") || fields["conn"].size() != 4) bad("a message record without its connection");
        message_conn[static_cast<std::uint32_t>(pos)] = le32(reinterpret_cast<const std::uint8_t*>(fields["conn"].data()));
      } else if (op != kOpConnection) {
        bad("an unexpected record");
      }
      pos = dl + 4 + dlen;
    }
    for (const auto conn : connections) {
      const auto it = c.entries.find(conn);
      if (it == c.entries.end()) continue;
      for (const auto& e : it->second) {
        const auto m = message_conn.find(e.offset);
        if (m == message_conn.end() || m->second != conn)
          f.damaged(c.pos, "an index entry of topic " + s.connection_topics.at(conn) + " does not point at one of its messages");
      }
    }
  }
}

}  // namespace mfcalib::bag
