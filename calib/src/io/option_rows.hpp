#pragma once
// Private: the option registry as rows (key, default, unit, meaning), for the docs' option table,
// the commented default configuration and the "did you mean" of unknown keys.
#include <charconv>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "common/option_json.hpp"
#include "mfcalib/calib/common/options.hpp"

namespace mfcalib::calib {

struct OptionRow {
  std::string key;           ///< full dotted key, e.g. "fine.min_matches"
  std::string default_text;  ///< as a configuration file would write it
  std::string unit;
  std::string meaning;
  std::string values;        ///< choices and flags: the names it takes
};

/// A group of options: its dotted prefix (empty: the top level) and its meaning.
struct OptionGroup {
  std::string prefix;
  std::string meaning;
  int depth = 0;
};

namespace option_rows {

/// Shortest text that reads back as the same double ("30", "0.005", "1e-12").
inline std::string number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

struct Collector {
  std::string prefix;
  int depth = 0;
  std::vector<OptionRow>* rows;
  std::vector<OptionGroup>* groups;

  template <class T>
  void option(const char* key, T& value, const char* unit, const char* meaning) {
    std::string text;
    if constexpr (std::is_same_v<T, bool>) text = value ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>) text = value;
    else if constexpr (std::is_integral_v<T>) text = std::to_string(value);
    else text = number(value);
    rows->push_back({prefix + key, text, unit, meaning, ""});
  }
  template <class E, std::size_t N>
  void choice(const char* key, E& value, const ChoiceNames<N>& names, const char* meaning) {
    rows->push_back({prefix + key, options_json::primaryName(names[static_cast<std::size_t>(value)]), "", meaning,
                     options_json::allNames(names)});
  }
  template <std::size_t N>
  void flags(const char* key, std::array<bool, N>& value, const ChoiceNames<N>& names, const char* meaning) {
    std::string text = "[";
    for (std::size_t i = 0; i < N; ++i)
      if (value[i]) text += (text.size() > 1 ? ", " : "") + options_json::primaryName(names[i]);
    rows->push_back({prefix + key, text + "]", "", meaning, options_json::allNames(names)});
  }
  template <class S, class M>
  void optionalField(const char* key, std::optional<S>& value, M S::*, const char* unit, const char* meaning) {
    rows->push_back({prefix + key, value ? "(given)" : "(unset)", unit, meaning, ""});
  }
  template <class Sub>
  void group(const char* key, Sub& sub, const char* meaning) {
    groups->push_back({prefix + key, meaning, depth + 1});
    Collector c{prefix + key + ".", depth + 1, rows, groups};
    sub.visit(c);
  }
};

}  // namespace option_rows

/// Every option of `defaults`, in registry order; `groups` (optional) receives the groups.
template <class O>
std::vector<OptionRow> optionRows(O defaults, std::vector<OptionGroup>* groups = nullptr) {
  std::vector<OptionRow> rows;
  std::vector<OptionGroup> g;
  option_rows::Collector c{"", 0, &rows, &g};
  defaults.visit(c);
  if (groups) *groups = std::move(g);
  return rows;
}

}  // namespace mfcalib::calib
