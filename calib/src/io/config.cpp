// Configuration files <-> options, through the option registry (see config.hpp).
#include "mfcalib/calib/io/config.hpp"

#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "common/option_json.hpp"
#include "io/option_rows.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"

namespace mfcalib::calib {

using nlohmann::json;

namespace {

// A configuration is a few hundred keys, a few levels deep. The limits refuse hostile files
// (a mapping nested thousands deep overflows a recursive walk; YAML aliases can expand a small file
// into billions of nodes) with a message instead of a crash or a hang.
constexpr int kMaxDepth = 32;
constexpr std::size_t kMaxNodes = 100000;

json yamlToJson(const YAML::Node& n, const std::string& source, int depth, std::size_t* nodes) {
  if (depth > kMaxDepth) throw Error(source, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
  if (++*nodes > kMaxNodes) throw Error(source, "more than " + std::to_string(kMaxNodes) + " values (are aliases expanding?)");
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      json j = json::object();
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) throw Error(source, "a key must be a plain name");
        j[kv.first.Scalar()] = yamlToJson(kv.second, source, depth + 1, nodes);
      }
      return j;
    }
    case YAML::NodeType::Sequence: {
      json j = json::array();
      for (const auto& e : n) j.push_back(yamlToJson(e, source, depth + 1, nodes));
      return j;
    }
    case YAML::NodeType::Scalar: {
      const std::string s = n.Scalar();
      if (n.Tag() == "!") return s;  // quoted: a string
      if (s == "true" || s == "True" || s == "yes") return true;
      if (s == "false" || s == "False" || s == "no") return false;
      try {
        std::size_t pos = 0;
        const long long i = std::stoll(s, &pos);
        if (pos == s.size()) return i;
        const double d = std::stod(s, &pos);
        if (pos == s.size()) return d;
      } catch (const std::exception&) {
      }
      return s;
    }
    default: return nullptr;
  }
}

json parseConfig(const std::string& text, const std::string& source) {
  try {
    // The expanded size is bounded from the parser's events before any tree walk (billion laughs,
    // deep nesting); the walk below keeps its own counters as a second line.
    TextLimits limits;
    limits.max_depth = kMaxDepth;
    limits.max_nodes = kMaxNodes;
    const YAML::Node root = loadYamlBounded(text, source, limits);
    if (root.IsNull()) return json::object();
    if (!root.IsMap()) throw Error(source, "a configuration must be a mapping of option names");
    std::size_t nodes = 0;
    return yamlToJson(root, source, 0, &nodes);
  } catch (const YAML::Exception& e) {
    throw Error(source, std::string("not valid YAML: ") + e.what());
  }
}

void leaves(const json& j, const std::string& prefix, std::vector<std::string>* out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix + it.key();
    if (it->is_object() && !it->empty()) leaves(*it, key + ".", out);
    else out->push_back(key);
  }
}

// Every key of an options struct, for the "did you mean" of an unknown key.
template <class O>
std::vector<std::string> optionKeys(O defaults) {
  std::vector<std::string> keys;
  for (const auto& row : optionRows(defaults)) keys.push_back(row.key);
  return keys;
}

std::string lastPart(const std::string& key) { return key.substr(key.rfind('.') + 1); }

// Reads `j` into a copy of *options; refuses keys no option took; checks; then commits.
template <class O>
void apply(const json& j, const std::string& source, const std::string& prefix, O* options,
           const std::vector<std::string>& known) {
  O o = *options;
  std::set<std::string> used;
  options_json::JsonReader reader{&j, "", &source, &used};
  o.visit(reader);
  std::vector<std::string> given;
  leaves(j, "", &given);
  for (const auto& k : given) {
    if (used.count(k)) continue;
    std::string hint;
    for (const auto& c : known)
      if (lastPart(c) == lastPart(k)) hint = "; did you mean '" + prefix + c + "'?";
    throw Error(source, "unknown option '" + prefix + k + "'" + hint);
  }
  try {
    o.check();
  } catch (const Error& e) {
    throw Error(source, e.what());
  }
  *options = o;
}

}  // namespace

std::array<bool, kNumEdgeTypes> parseEdgeTypeList(const std::string& list) {
  std::array<bool, kNumEdgeTypes> use{false, false, false};
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    bool known = false;
    for (int t = 0; t < kNumEdgeTypes; ++t)
      if (options_json::namesChoice(kEdgeTypeNames[static_cast<std::size_t>(t)], item)) use[static_cast<std::size_t>(t)] = known = true;
    if (!known)
      throw Error("unknown edge type '" + item + "' (known: dc, dd, int, or depth_continuous, depth_discontinuous, intensity)");
  }
  if (!use[0] && !use[1] && !use[2]) throw Error("no edge type selected in '" + list + "'");
  return use;
}

std::string optionsToJson(const PipelineOptions& options) { return optionsToJsonText(options); }
std::string optionsToJson(const CalibratorOptions& options) { return optionsToJsonText(options); }
std::string optionsToJson(const LidarEdgeOptions& options) { return optionsToJsonText(options); }

void applyConfigText(const std::string& text, const std::string& source, PipelineOptions* options) {
  apply(parseConfig(text, source), source, "", options, optionKeys(PipelineOptions{}));
}

void applyConfigText(const std::string& text, const std::string& source, CalibratorOptions* options) {
  apply(parseConfig(text, source), source, "", options, optionKeys(CalibratorOptions{}));
}

void applyConfigText(const std::string& text, const std::string& source, LidarEdgeOptions* options) {
  apply(parseConfig(text, source), source, "lidar_edges.", options, optionKeys(LidarEdgeOptions{}));
}

void applyConfigFile(const std::filesystem::path& file, PipelineOptions* options) {
  applyConfigText(readBoundedText(file, "a calibrator configuration"), file.string(), options);
}

}  // namespace mfcalib::calib
