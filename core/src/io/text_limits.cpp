// Bounded reading and parsing of untrusted text files (text_limits.hpp).
#include "mfcalib/core/text_limits.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <unordered_map>
#include <vector>
#include <nlohmann/json.hpp>

#include "mfcalib/core/error.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

namespace {

std::string expected(const std::string& what) { return what.empty() ? "" : " (expected " + what + ")"; }

std::string kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "is a folder, not a file";
  if (S_ISFIFO(mode)) return "is a named pipe (FIFO), not a regular file";
  if (S_ISCHR(mode)) return "is a character device (like /dev/zero), not a regular file";
  if (S_ISBLK(mode)) return "is a block device, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  return "is not a regular file";
}

[[noreturn]] void refuseErrno(const fs::path& file, int err, const std::string& what) {
  switch (err) {
    case ENOENT: {
      struct stat l {};
      if (::lstat(file.c_str(), &l) == 0 && S_ISLNK(l.st_mode))
        throw Error(file, "is a symbolic link to a file that does not exist" + expected(what));
      throw Error(file, "file does not exist" + expected(what));
    }
    case ELOOP: throw Error(file, "is a symbolic link loop (the links never reach a file)");
    case EACCES: throw Error(file, "permission denied");
    case ENOTDIR: throw Error(file, "a part of the path is a file, not a folder");
    case ENAMETOOLONG: throw Error(file, "the path is too long");
    default: throw Error(file, std::string("cannot open: ") + std::strerror(err));
  }
}

std::string humanBytes(std::uintmax_t b) {
  if (b >= (std::uintmax_t{1} << 20)) return std::to_string(b >> 20) + " MB";
  if (b >= 1024) return std::to_string(b >> 10) + " KB";
  return std::to_string(b) + " bytes";
}

// The size of a YAML document once its aliases are expanded, computed from the parser's events in
// one pass: an alias adds the size and height its anchor's node had, so a document of a few hundred
// bytes that would expand to 9^12 nodes costs no more to measure than its text. A walk over the tree
// would cost the expansion itself. Nodes are counted as a walk over the loaded tree visits them
// (keys included); an alias to a collection still open (a node containing itself) is refused.
class ExpansionCounter : public YAML::EventHandler {
 public:
  ExpansionCounter(const fs::path& source, const TextLimits& limits) : source_(source), limits_(limits) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    leaf(mark, anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = done_.find(anchor);
    if (it == done_.end())
      throw Error(source_, "YAML alias refers to a node that contains it" + where(mark) + " (a cycle)");
    add(mark, it->second.first, it->second.second);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::Mark mark;
    YAML::anchor_t anchor;
    std::size_t nodes;  ///< of the subtree so far, itself included
    int height;         ///< levels below it so far
  };
  static std::string where(const YAML::Mark& m) {
    return m.is_null() ? "" : " at line " + std::to_string(m.line + 1);
  }
  std::size_t cap(std::size_t n) const { return std::min(n, limits_.max_nodes + 1); }
  // A finished subtree of `nodes` nodes and `height` levels below its root, at the current depth.
  void add(const YAML::Mark& mark, std::size_t nodes, int height) {
    const int depth = static_cast<int>(stack_.size());
    if (depth + height > limits_.max_depth)
      throw Error(source_, "YAML nested deeper than " + std::to_string(limits_.max_depth) + " levels" + where(mark));
    total_ = cap(total_ + nodes);
    if (total_ > limits_.max_nodes)
      throw Error(source_, "YAML expands to more than " + std::to_string(limits_.max_nodes) +
                               " nodes (aliases referring to anchors many times over?)" + where(mark));
    if (!stack_.empty()) {
      stack_.back().nodes = cap(stack_.back().nodes + nodes);
      stack_.back().height = std::max(stack_.back().height, height + 1);
    }
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    add(mark, 1, 0);
    if (anchor != YAML::NullAnchor) done_[anchor] = {1, 0};
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (static_cast<int>(stack_.size()) > limits_.max_depth)  // this collection's own depth
      throw Error(source_, "YAML nested deeper than " + std::to_string(limits_.max_depth) + " levels" + where(mark));
    stack_.push_back({mark, anchor, 1, 0});
    total_ = cap(total_ + 1);  // the collection itself; its children are added as they finish
  }
  void close() {
    const Open o = stack_.back();
    stack_.pop_back();
    if (o.anchor != YAML::NullAnchor) done_[o.anchor] = {o.nodes, o.height};
    if (!stack_.empty()) {
      stack_.back().nodes = cap(stack_.back().nodes + o.nodes);
      stack_.back().height = std::max(stack_.back().height, o.height + 1);
    }
  }

  const fs::path& source_;
  const TextLimits& limits_;
  std::vector<Open> stack_;
  std::unordered_map<YAML::anchor_t, std::pair<std::size_t, int>> done_;
  std::size_t total_ = 0;
};

// Deepest nesting of YAML flow collections ([...] and {...}), quoted scalars and comments skipped.
// yaml-cpp recurses once per level while it parses and refuses deep documents with a message that
// does not say why ("bad file"), so deep flow nesting is counted here first.
int yamlFlowNestingDepth(std::string_view text, int stop) {
  int depth = 0, deepest = 0;
  char quote = 0;
  bool comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (comment) {
      comment = c != '\n';
      continue;
    }
    if (quote == '"') {
      if (c == '\\') ++i;
      else if (c == '"') quote = 0;
      continue;
    }
    if (quote == '\'') {
      if (c == '\'') quote = 0;  // '' (an escaped quote) reopens at once
      continue;
    }
    if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '\n')) {
      comment = true;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest) deepest = depth;
      if (deepest > stop) return stop + 1;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

}  // namespace

void TextLimits::check() const {
  if (max_bytes == 0 || max_depth <= 0 || max_nodes == 0)
    throw Error("TextLimits", "max_bytes, max_depth and max_nodes must be positive");
}

std::uintmax_t regularFileSize(const fs::path& file, const std::string& what) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) refuseErrno(file, errno, what);
  if (!S_ISREG(st.st_mode)) throw Error(file, kindOf(st.st_mode) + expected(what));
  return static_cast<std::uintmax_t>(st.st_size);
}

std::string readBoundedText(const fs::path& file, const std::string& what, std::size_t max_bytes) {
  const std::uintmax_t size = regularFileSize(file, what);
  const std::string for_what = what.empty() ? "" : " for " + what;
  if (size > max_bytes)
    throw Error(file, "too large" + for_what + " (" + humanBytes(size) + ", at most " + humanBytes(max_bytes) +
                          "): is it the right file?");
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) refuseErrno(file, errno, what);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(file, (S_ISREG(st.st_mode) ? std::string("cannot read") : kindOf(st.st_mode)) + expected(what));
  }
  std::string text;
  text.resize(static_cast<std::size_t>(size) + 1);  // one more: a file that grew is noticed
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw Error(file, std::string("read failed: ") + std::strerror(err));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
    if (got > max_bytes) {
      ::close(fd);
      throw Error(file, "too large" + for_what + " (over " + humanBytes(max_bytes) + ", it grew while read)");
    }
    if (got == text.size()) text.resize(std::min(text.size() * 2, max_bytes + 1));
  }
  ::close(fd);
  text.resize(got);
  return text;
}

int jsonNestingDepth(std::string_view text, int stop) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest) deepest = depth;
      if (deepest > stop) return stop + 1;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

nlohmann::json parseJsonBounded(const std::string& text, const fs::path& source, const TextLimits& limits) {
  limits.check();
  if (text.size() > limits.max_bytes)
    throw Error(source, "JSON text too large (" + humanBytes(text.size()) + ", at most " +
                            humanBytes(limits.max_bytes) + ")");
  if (jsonNestingDepth(text, limits.max_depth) > limits.max_depth)
    throw Error(source, "JSON nested deeper than " + std::to_string(limits.max_depth) + " levels");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    std::string msg = e.what();
    // "[json.exception.parse_error.101] parse error at line 3, column 5: ..." -> drop the prefix.
    const std::size_t p = msg.find("] ");
    if (p != std::string::npos) msg = msg.substr(p + 2);
    throw Error(source, "JSON syntax error: " + msg);
  }
}

YAML::Node loadYamlBounded(const std::string& text, const fs::path& source, const TextLimits& limits) {
  limits.check();
  if (text.size() > limits.max_bytes)
    throw Error(source, "YAML text too large (" + humanBytes(text.size()) + ", at most " +
                            humanBytes(limits.max_bytes) + ")");
  if (yamlFlowNestingDepth(text, limits.max_depth) > limits.max_depth)
    throw Error(source, "YAML nested deeper than " + std::to_string(limits.max_depth) + " levels");
  try {
    // First the size the tree will have once expanded, from the parser's events; then the tree.
    std::istringstream in(text);
    YAML::Parser parser(in);
    ExpansionCounter counter(source, limits);
    parser.HandleNextDocument(counter);
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source, "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace mfcalib
