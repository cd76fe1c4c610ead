#pragma once
// Structure-aware mutation for the nested formats (JSON, YAML, the JSON chunk of a GLB): the input
// is parsed, one node of the tree is changed (replaced, nested deeper, duplicated, aliased, removed,
// given a known key or an extreme number), and the tree is written back. Byte flips rarely keep a
// YAML or JSON file parseable; these mutations keep it parseable and aim at what the limits guard
// (deep nesting, alias expansion, huge counts, path escapes). One mutation in four, and any input
// that does not parse, goes to libFuzzer's own byte-level mutator instead.
//
// A target includes this header and defines its keys, then
//   MFCALIB_FUZZ_STRUCTURE_MUTATOR(kind, keys)   kind: Kind::kText (JSON or YAML by content) or Kind::kGltf
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mfcalib/core/text_limits.hpp"

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace mfcalib::fuzz {

/// The mutator nests at most this deep itself (the readers' limit is 64): deeper trees would make
/// nlohmann's and yaml-cpp's writers recurse in the fuzzer process.
constexpr int kMutatorMaxDepth = 200;

class Rng {
 public:
  explicit Rng(unsigned seed) : s_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  std::uint64_t next() {
    s_ ^= s_ << 13;
    s_ ^= s_ >> 7;
    s_ ^= s_ << 17;
    return s_;
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t s_;
};

inline const std::vector<std::string>& extremeNumbers() {
  static const std::vector<std::string> v = {"0", "-0", "1", "-1", "3", "4", "16", "255", "65536", "4294967295",
                                             "4294967296", "9007199254740993", "18446744073709551615",
                                             "1152921504606846977", "1e30", "-1e30", "1e308", "1e-320", "0.5", "nan",
                                             ".inf", "-.nan", "2147483647", "1e6", "1000001"};
  return v;
}

inline const std::vector<std::string>& hostileStrings() {
  static const std::vector<std::string> v = {"", "../../../../etc/passwd", "/etc/passwd", "/dev/zero", "data:,",
                                             "data:application/octet-stream;base64,AAAA", "%YAML:1.0", "*a", "&a",
                                             "cloud.pcd", "image.png", "camera.yaml", "custom", "avia",
                                             "plumb_bob", "x"};
  return v;
}

// ---- JSON ---------------------------------------------------------------------------------------

inline nlohmann::json randomJsonScalar(Rng& r, const std::vector<std::string>& keys) {
  switch (r.below(5)) {
    case 0: {
      const std::string& s = extremeNumbers()[r.below(extremeNumbers().size())];
      nlohmann::json v = nlohmann::json::parse(s, nullptr, false);
      return v.is_discarded() ? nlohmann::json(s) : v;  // "nan", ".inf": as text
    }
    case 1: return hostileStrings()[r.below(hostileStrings().size())];
    case 2: return keys.empty() ? nlohmann::json("x") : nlohmann::json(keys[r.below(keys.size())]);
    case 3: return static_cast<double>(static_cast<std::int64_t>(r.next() % 2000001) - 1000000) / 8.0;
    default: return r.below(2) == 0 ? nlohmann::json(nullptr) : nlohmann::json(r.below(2) == 0);
  }
}

/// Every node of the tree (iteratively: the tree may be deep), at most `cap`.
inline std::vector<nlohmann::json*> jsonNodes(nlohmann::json& root, std::size_t cap = 20000) {
  std::vector<nlohmann::json*> out, stack = {&root};
  while (!stack.empty() && out.size() < cap) {
    nlohmann::json* n = stack.back();
    stack.pop_back();
    out.push_back(n);
    if (n->is_object() || n->is_array())
      for (auto& child : *n) stack.push_back(&child);
  }
  return out;
}

inline void mutateJsonTree(nlohmann::json& root, Rng& r, const std::vector<std::string>& keys) {
  auto nodes = jsonNodes(root);
  nlohmann::json& n = *nodes[r.below(nodes.size())];
  switch (r.below(9)) {
    case 0: n = randomJsonScalar(r, keys); break;
    case 1: {  // nest deeper: past the readers' limit now and then
      const std::size_t k = 1 + (r.below(4) == 0 ? r.below(90) : r.below(4));
      nlohmann::json v = n;
      for (std::size_t i = 0; i < k; ++i) {
        if (r.below(2) == 0) v = nlohmann::json::array({v});
        else v = nlohmann::json{{keys.empty() ? std::string("k") : keys[r.below(keys.size())], v}};
      }
      n = std::move(v);
      break;
    }
    case 2: n = *nodes[r.below(nodes.size())]; break;  // a copy of another subtree
    case 3:
      if (n.is_object() && !n.empty()) {
        auto it = n.begin();
        std::advance(it, static_cast<long>(r.below(n.size())));
        n.erase(it);
      } else if (n.is_array() && !n.empty()) {
        n.erase(n.begin() + static_cast<long>(r.below(n.size())));
      }
      break;
    case 4:
      if (n.is_object() && !keys.empty()) {
        nlohmann::json v = r.below(2) == 0 ? randomJsonScalar(r, keys) : *nodes[r.below(nodes.size())];
        n[keys[r.below(keys.size())]] = std::move(v);
      }
      break;
    case 5:
      if (n.is_number()) {
        const auto v = nlohmann::json::parse(extremeNumbers()[r.below(extremeNumbers().size())], nullptr, false);
        n = v.is_discarded() ? nlohmann::json(std::numeric_limits<double>::max()) : v;
      }
      break;
    case 6:
      if (n.is_array() && !n.empty()) {
        const nlohmann::json e = n[r.below(n.size())];
        for (std::size_t i = 0, m = 1 + r.below(64); i < m; ++i) n.push_back(e);
      }
      break;
    case 7:
      if (n.is_string()) n = hostileStrings()[r.below(hostileStrings().size())];
      break;
    default:
      if (n.is_array()) n.push_back(randomJsonScalar(r, keys));
      else if (n.is_object()) n[std::to_string(r.below(100))] = randomJsonScalar(r, keys);
      break;
  }
}

/// Mutated JSON text, or "" when `text` is not JSON the mutator can work on.
inline std::string mutateJsonText(const std::string& text, Rng& r, const std::vector<std::string>& keys) {
  if (jsonNestingDepth(text, kMutatorMaxDepth) > kMutatorMaxDepth) return "";
  nlohmann::json root = nlohmann::json::parse(text, nullptr, false);
  if (root.is_discarded()) return "";
  for (std::size_t i = 0, m = 1 + r.below(3); i < m; ++i) mutateJsonTree(root, r, keys);
  std::string out = root.dump();
  if (jsonNestingDepth(out, kMutatorMaxDepth) > kMutatorMaxDepth) return "";
  return out;
}

// ---- YAML ---------------------------------------------------------------------------------------

inline std::vector<YAML::Node> yamlNodes(const YAML::Node& root, std::size_t cap = 5000) {
  std::vector<YAML::Node> out, stack = {root};
  while (!stack.empty() && out.size() < cap) {  // the cap also stops at aliases expanding
    YAML::Node n = stack.back();
    stack.pop_back();
    out.push_back(n);
    if (n.IsMap())
      for (auto it = n.begin(); it != n.end(); ++it) stack.push_back(it->second);
    else if (n.IsSequence())
      for (auto it = n.begin(); it != n.end(); ++it) stack.push_back(*it);
  }
  return out;
}

/// A deep copy of a node that is small once expanded (Clone follows aliases), else a scalar: never
/// a node of the tree itself, so that no mutation can make the tree refer to its own ancestor.
inline YAML::Node detachedCopy(const YAML::Node& n) {
  if (yamlNodes(n, 2000).size() >= 2000) return YAML::Node("1");
  return YAML::Clone(n);
}

inline void mutateYamlTree(YAML::Node& root, Rng& r, const std::vector<std::string>& keys) {
  std::vector<YAML::Node> nodes = yamlNodes(root);
  YAML::Node n = nodes[r.below(nodes.size())];
  const auto key = [&] { return keys.empty() ? std::string("k") : keys[r.below(keys.size())]; };
  const auto scalar = [&] {
    return r.below(2) == 0 ? extremeNumbers()[r.below(extremeNumbers().size())]
                           : hostileStrings()[r.below(hostileStrings().size())];
  };
  switch (r.below(8)) {
    case 0:
      if (n.IsMap()) n[key()] = scalar();
      else if (n.IsSequence()) n.push_back(scalar());
      break;
    case 1: {  // aliases: one copy referred to many times (written back as &anchor / *anchor)
      const YAML::Node shared = detachedCopy(nodes[r.below(nodes.size())]);
      YAML::Node seq(YAML::NodeType::Sequence);
      for (std::size_t i = 0, m = 2 + r.below(9); i < m; ++i) seq.push_back(shared);
      if (n.IsMap()) n[key()] = seq;
      else if (n.IsSequence()) n.push_back(seq);
      break;
    }
    case 2:
      if (n.IsMap()) {
        YAML::Node v = detachedCopy(n);
        for (std::size_t i = 0, m = 1 + (r.below(4) == 0 ? r.below(80) : r.below(3)); i < m; ++i) {
          YAML::Node w(YAML::NodeType::Sequence);
          w.push_back(v);
          v = w;
        }
        n[key()] = v;
      }
      break;
    case 3:
      if (n.IsMap() && n.size() > 0) {
        auto it = n.begin();
        std::advance(it, static_cast<long>(r.below(n.size())));
        const YAML::Node k = it->first;
        n.remove(k);
      }
      break;
    case 4:
      if (n.IsMap()) n[key()] = detachedCopy(nodes[r.below(nodes.size())]);
      break;
    case 5:
      if (n.IsSequence() && n.size() > 0) {
        const YAML::Node e = n[r.below(n.size())];
        for (std::size_t i = 0, m = 1 + r.below(32); i < m; ++i) n.push_back(e);
      }
      break;
    case 6:
      if (n.IsMap()) {
        YAML::Node seq(YAML::NodeType::Sequence);
        for (int i = 0; i < 9; ++i) seq.push_back(scalar());
        n[key()] = seq;
      }
      break;
    default:
      if (n.IsMap()) n[key()] = YAML::Node(YAML::NodeType::Map);
      break;
  }
}

inline std::string mutateYamlText(const std::string& text, Rng& r, const std::vector<std::string>& keys) {
  YAML::Node root;
  try {
    if (jsonNestingDepth(text, 64) > 64) return "";  // yaml-cpp's own writer recurses
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return "";
  }
  if (!root.IsMap() && !root.IsSequence()) return "";
  try {
    for (std::size_t i = 0, m = 1 + r.below(3); i < m; ++i) mutateYamlTree(root, r, keys);
    YAML::Emitter out;
    out << root;
    return out.good() ? std::string(out.c_str()) : "";
  } catch (const YAML::Exception&) {
    return "";
  }
}

// ---- GLB ----------------------------------------------------------------------------------------

inline std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}
inline void putLe32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
}

/// A GLB with its JSON chunk mutated (the binary chunk kept), lengths recomputed; now and then
/// one length is made to lie.
inline std::string mutateGlb(const std::uint8_t* data, std::size_t size, Rng& r, const std::vector<std::string>& keys) {
  if (size < 20 || std::memcmp(data, "glTF", 4) != 0) return "";
  const std::size_t json_len = le32(data + 12);
  if (json_len > size - 20) return "";
  std::string json = mutateJsonText(std::string(reinterpret_cast<const char*>(data) + 20, json_len), r, keys);
  if (json.empty()) return "";
  while (json.size() % 4 != 0) json += ' ';
  const std::string rest(reinterpret_cast<const char*>(data) + 20 + json_len, size - 20 - json_len);
  std::string out = "glTF";
  putLe32(out, 2);
  putLe32(out, static_cast<std::uint32_t>(20 + json.size() + rest.size()));
  putLe32(out, static_cast<std::uint32_t>(json.size()));
  out += "JSON";
  out += json + rest;
  if (r.below(16) == 0) {  // a length that lies
    const std::size_t at = r.below(2) == 0 ? 8 : 12;
    const std::uint32_t v = le32(reinterpret_cast<const std::uint8_t*>(out.data()) + at) + static_cast<std::uint32_t>(r.below(64)) - 32;
    for (int k = 0; k < 4; ++k) out[at + static_cast<std::size_t>(k)] = static_cast<char>((v >> (8 * k)) & 0xFF);
  }
  return out;
}

enum class Kind { kText, kGltf };

inline std::size_t structureMutate(Kind kind, const std::vector<std::string>& keys, std::uint8_t* data, std::size_t size,
                                   std::size_t max_size, unsigned seed) {
  Rng r(seed);
  std::string out;
  if (r.below(4) != 0 && size > 0) {
    try {
      if (kind == Kind::kGltf && size >= 4 && std::memcmp(data, "glTF", 4) == 0) {
        out = mutateGlb(data, size, r, keys);
      } else {
        const std::string text(reinterpret_cast<const char*>(data), size);
        const std::size_t first = text.find_first_not_of(" \t\r\n");
        const bool json = first != std::string::npos && (text[first] == '{' || text[first] == '[');
        out = json ? mutateJsonText(text, r, keys) : mutateYamlText(text, r, keys);
      }
    } catch (const std::exception&) {
      out.clear();
    }
  }
  if (out.empty() || out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

}  // namespace mfcalib::fuzz

#define MFCALIB_FUZZ_STRUCTURE_MUTATOR(kind, keys)                                                           \
  extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) { \
    return ::mfcalib::fuzz::structureMutate(kind, keys, data, size, max_size, seed);                        \
  }
