// ROS 2 bags in rosbag2's sqlite3 storage. The schema read is the one every rosbag2 version shares:
//   topics(id, name, type, serialization_format, ...)    messages(id, topic_id, timestamp, data)
// with timestamp the receive time in nanoseconds and data the CDR bytes. A bag folder's
// metadata.yaml names the storage (sqlite3 or mcap), the files and the compression.
#include "import/ros2_bag.hpp"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <map>

#include "mfcalib/core/error.hpp"

namespace mfcalib::bag {

namespace fs = std::filesystem;

namespace {

class Db {
 public:
  explicit Db(const fs::path& file) : file_(file) {
    if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw Error(file, "cannot open as sqlite3: " + msg);
    }
  }
  ~Db() { sqlite3_close(db_); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  class Statement {
   public:
    Statement(Db& db, const char* sql) : db_(db) {
      if (sqlite3_prepare_v2(db.db_, sql, -1, &st_, nullptr) != SQLITE_OK) db.fail("query");
    }
    ~Statement() { sqlite3_finalize(st_); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;
    Statement& bind(int i, std::int64_t v) {
      sqlite3_bind_int64(st_, i, v);
      return *this;
    }
    /// False at the end; throws on errors (a damaged or truncated file).
    bool step() {
      const int rc = sqlite3_step(st_);
      if (rc == SQLITE_ROW) return true;
      if (rc == SQLITE_DONE) return false;
      db_.fail("read");
    }
    std::int64_t i64(int c) { return sqlite3_column_int64(st_, c); }
    std::string text(int c) {
      const unsigned char* t = sqlite3_column_text(st_, c);
      return t ? reinterpret_cast<const char*>(t) : "";
    }
    const std::uint8_t* blob(int c, std::size_t* n) {
      const void* p = sqlite3_column_blob(st_, c);
      *n = static_cast<std::size_t>(sqlite3_column_bytes(st_, c));
      return static_cast<const std::uint8_t*>(p);
    }

   private:
    Db& db_;
    sqlite3_stmt* st_ = nullptr;
  };

  [[noreturn]] void fail(const char* what) {
    const int rc = sqlite3_errcode(db_);
    const std::string msg = sqlite3_errmsg(db_);
    if (rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB)
      throw Error(file_, std::string("damaged or truncated ROS 2 bag (sqlite3: ") + msg + ")");
    if (msg.find("no such table") != std::string::npos || msg.find("no such column") != std::string::npos)
      throw Error(file_, "is an sqlite3 file but not a ROS 2 bag (" + msg + ")");
    throw Error(file_, std::string("sqlite3 ") + what + " failed: " + msg);
  }
  const fs::path& file() const { return file_; }

 private:
  fs::path file_;
  sqlite3* db_ = nullptr;
};

struct TopicRow {
  std::int64_t id = 0;
  std::string format;
};

bool hasMagic(const fs::path& p, const char* magic, std::size_t n) {
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (!f) return false;
  std::string b(n, '\0');
  const bool ok = std::fread(b.data(), 1, n, f) == n && std::memcmp(b.data(), magic, n) == 0;
  std::fclose(f);
  return ok;
}

// The .db3 files of a bag folder, after refusing what is not read.
std::vector<fs::path> bagFiles(const fs::path& dir) {
  const fs::path meta = dir / "metadata.yaml";
  std::vector<fs::path> files;
  if (fs::exists(meta)) {
    YAML::Node info;
    try {
      info = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
    } catch (const YAML::Exception& e) {
      throw Error(meta, std::string("cannot parse: ") + e.what());
    }
    if (!info) throw Error(meta, "is not a rosbag2 metadata file (no rosbag2_bagfile_information)");
    const std::string storage = info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "sqlite3";
    if (storage == "mcap")
      throw Error(dir, "ROS 2 bag in MCAP storage is not read (no MCAP reader is packaged for Debian 12); "
                       "`ros2 bag convert` writes it as sqlite3");
    if (storage != "sqlite3") throw Error(dir, "ROS 2 bag storage '" + storage + "' is not read (sqlite3 is)");
    const std::string compression = info["compression_format"] ? info["compression_format"].as<std::string>() : "";
    if (!compression.empty()) {
      const std::string mode = info["compression_mode"] ? info["compression_mode"].as<std::string>() : "";
      throw Error(dir, "ROS 2 bag is compressed (" + compression + (mode.empty() ? "" : ", " + mode + " mode") +
                           "), which is not read; `ros2 bag convert` writes it uncompressed");
    }
    if (info["relative_file_paths"])
      for (const auto& f : info["relative_file_paths"]) files.push_back(dir / f.as<std::string>());
  } else {
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".db3") files.push_back(e.path());
    std::sort(files.begin(), files.end());
  }
  if (files.empty()) throw Error(dir, "holds no ROS 2 bag files (.db3)");
  for (const auto& f : files)
    if (!fs::exists(f)) throw Error(f, "is listed in metadata.yaml but missing");
  return files;
}

class Ros2Bag : public Bag {
 public:
  explicit Ros2Bag(const fs::path& path) : Bag(path) {
    const std::vector<fs::path> files = fs::is_directory(path) ? bagFiles(path) : std::vector<fs::path>{path};
    std::map<std::string, BagTopic> topics;
    for (const auto& f : files) {
      if (hasMagic(f, "\x28\xB5\x2F\xFD", 4))
        throw Error(f, "is zstd-compressed (a ROS 2 bag compressed in file mode), which is not read; "
                       "`ros2 bag convert` writes it uncompressed");
      if (!hasMagic(f, "SQLite format 3", 16)) throw Error(f, "is not an sqlite3 file");
      auto db = std::make_unique<Db>(f);
      auto& ids = topic_ids_.emplace_back();
      {
        Db::Statement st(*db, "SELECT id, name, type, serialization_format FROM topics");
        while (st.step()) {
          const std::string name = st.text(1), type = st.text(2);
          auto [it, inserted] = topics.try_emplace(name);
          if (inserted) {
            it->second.name = name;
            it->second.type = type;
          } else if (it->second.type != type) {
            throw Error(path, "topic " + name + " is recorded with two types (" + it->second.type + ", " + type + ")");
          }
          ids[name] = {st.i64(0), st.text(3)};
        }
      }
      {
        Db::Statement st(*db, "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id");
        while (st.step())
          for (const auto& [name, row] : ids)
            if (row.id == st.i64(0)) {
              BagTopic& t = topics[name];
              const std::int64_t lo = st.i64(2), hi = st.i64(3);
              t.first_ns = t.count ? std::min(t.first_ns, lo) : lo;
              t.last_ns = t.count ? std::max(t.last_ns, hi) : hi;
              t.count += static_cast<std::uint64_t>(st.i64(1));
            }
      }
      dbs_.push_back(std::move(db));
    }
    for (auto& [name, t] : topics) topics_.push_back(t);
  }

  std::string format() const override {
    return "ROS 2 bag (sqlite3, " + std::to_string(dbs_.size()) + (dbs_.size() == 1 ? " file)" : " files)");
  }
  Dialect dialect() const override { return Dialect::kCdr; }
  const std::vector<BagTopic>& topics() const override { return topics_; }

  std::vector<std::int64_t> times(const std::string& topic) override {
    std::vector<std::int64_t> out;
    forEachDb(topic, [&](Db& db, std::int64_t id) {
      Db::Statement st(db, "SELECT timestamp FROM messages WHERE topic_id = ? ORDER BY timestamp, id");
      st.bind(1, id);
      while (st.step()) out.push_back(st.i64(0));
    });
    std::sort(out.begin(), out.end());
    return out;
  }

  void read(const std::string& topic, std::int64_t begin_ns, std::int64_t end_ns, const MessageFn& fn) override {
    forEachDb(topic, [&](Db& db, std::int64_t id) {
      Db::Statement st(db, "SELECT timestamp, data FROM messages WHERE topic_id = ? AND timestamp >= ? AND timestamp < ? "
                           "ORDER BY timestamp, id");
      st.bind(1, id).bind(2, begin_ns).bind(3, end_ns);
      while (st.step()) {
        std::size_t n = 0;
        const std::uint8_t* data = st.blob(1, &n);
        if (n >= 4 && std::memcmp(data, "\x28\xB5\x2F\xFD", 4) == 0)
          throw Error(db.file(), "messages of " + topic + " are zstd-compressed (a ROS 2 bag compressed in message mode), "
                                 "which is not read; `ros2 bag convert` writes it uncompressed");
        fn(st.i64(0), data, n);
      }
    });
  }

 private:
  template <class F>
  void forEachDb(const std::string& name, F&& f) {
    if (!topic(name)) throw Error(path(), "has no topic " + name);
    for (std::size_t i = 0; i < dbs_.size(); ++i) {
      const auto it = topic_ids_[i].find(name);
      if (it == topic_ids_[i].end()) continue;
      if (it->second.format != "cdr")
        throw Error(dbs_[i]->file(), "topic " + name + " is serialized as '" + it->second.format + "', not CDR");
      f(*dbs_[i], it->second.id);
    }
  }
  std::vector<std::unique_ptr<Db>> dbs_;
  std::vector<std::map<std::string, TopicRow>> topic_ids_;  ///< per file: topic -> (id, serialization)
  std::vector<BagTopic> topics_;
};

}  // namespace

std::unique_ptr<Bag> openRos2Bag(const fs::path& path) { return std::make_unique<Ros2Bag>(path); }

}  // namespace mfcalib::bag
