// libFuzzer target: the bounded parsers every text reader goes through (core/text_limits.hpp),
// with structure-aware mutation of JSON and YAML. A document they accept must keep their promise:
// a walk over it with aliases expanded visits at most TextLimits::max_nodes nodes, no deeper than
// max_depth. A refusal must be an mfcalib::Error; a crash, a hang or a blow-up is a finding.
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>

#include "fuzz_common.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "structure_mutator.hpp"

namespace {

const std::vector<std::string> kKeys = {"a", "b", "camera_matrix", "T_camera_lidar", "cloud", "data", "rows",
                                        "cols", "matcher", "beam", "lidar_edges", "lidar", "translation"};

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "fuzz: %s\n", what);
  std::abort();
}

// Independent recount of what loadYamlBounded promised (stops one past the limit).
void checkYaml(const YAML::Node& root, const mfcalib::TextLimits& limits) {
  std::vector<std::pair<YAML::Node, int>> stack = {{root, 0}};
  std::size_t nodes = 0;
  while (!stack.empty()) {
    const auto [n, depth] = stack.back();
    stack.pop_back();
    if (depth > limits.max_depth) broken("an accepted YAML document nests deeper than the limit");
    if (++nodes > limits.max_nodes) broken("an accepted YAML document expands beyond the node limit");
    if (n.IsMap()) {
      for (auto it = n.begin(); it != n.end(); ++it) {
        stack.push_back({it->first, depth + 1});
        stack.push_back({it->second, depth + 1});
      }
    } else if (n.IsSequence()) {
      for (auto it = n.begin(); it != n.end(); ++it) stack.push_back({*it, depth + 1});
    }
  }
}

void checkJson(const nlohmann::json& root, const mfcalib::TextLimits& limits) {
  std::vector<std::pair<const nlohmann::json*, int>> stack = {{&root, 0}};
  while (!stack.empty()) {
    const auto [n, depth] = stack.back();
    stack.pop_back();
    if (depth > limits.max_depth) broken("an accepted JSON document nests deeper than the limit");
    if (n->is_object() || n->is_array())
      for (const auto& c : *n) stack.push_back({&c, depth + 1});
  }
}

}  // namespace

MFCALIB_FUZZ_STRUCTURE_MUTATOR(mfcalib::fuzz::Kind::kText, kKeys)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mfcalib;
  const std::string text(reinterpret_cast<const char*>(data), size);
  TextLimits limits;
  limits.max_nodes = 100000;  // smaller than the readers' 1 M: many more inputs per second
  fuzz::expectOnlyMfcalibErrors([&] { checkYaml(loadYamlBounded(text, "input.yaml", limits), limits); });
  fuzz::expectOnlyMfcalibErrors([&] { checkJson(parseJsonBounded(text, "input.json", limits), limits); });
  return 0;
}
