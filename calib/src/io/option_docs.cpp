// The option registry as documentation (see option_docs.hpp).
#include "mfcalib/calib/io/option_docs.hpp"

#include <cctype>
#include <sstream>
#include <vector>

#include "io/option_rows.hpp"
#include "mfcalib/calib/pipeline.hpp"

namespace mfcalib::calib {

namespace {

std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out;
}

std::string meaningOf(const OptionRow& r) { return r.values.empty() ? r.meaning : r.meaning + " (" + r.values + ")"; }

// The rows directly under `prefix` ("" for the top level).
std::vector<const OptionRow*> rowsOf(const std::vector<OptionRow>& rows, const std::string& prefix) {
  std::vector<const OptionRow*> out;
  for (const auto& r : rows) {
    if (r.key.compare(0, prefix.size(), prefix) != 0) continue;
    if (r.key.find('.', prefix.size()) == std::string::npos) out.push_back(&r);
  }
  return out;
}

void table(std::ostringstream& s, const std::vector<const OptionRow*>& rows) {
  s << "| option | default | unit | meaning |\n|---|---|---|---|\n";
  for (const OptionRow* r : rows)
    s << "| `" << r->key << "` | `" << cell(r->default_text) << "` | " << cell(r->unit) << " | " << cell(meaningOf(*r)) << " |\n";
}

// A YAML file of the defaults: the registry walked once more, nested as a configuration file is.
struct YamlWriter {
  std::ostringstream* s;
  std::string indent;

  void line(const std::string& key, const std::string& value, const std::string& unit, const std::string& meaning,
            bool commented = false) {
    *s << indent << (commented ? "# " : "") << key << ": " << value << "  # " << (unit.empty() ? "" : "[" + unit + "] ")
       << meaning << "\n";
  }
  template <class T>
  void option(const char* key, T& value, const char* unit, const char* meaning) {
    std::string text;
    if constexpr (std::is_same_v<T, bool>) text = value ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>) text = "\"" + value + "\"";
    else if constexpr (std::is_integral_v<T>) text = std::to_string(value);
    else text = option_rows::number(value);
    line(key, text, unit, meaning);
  }
  template <class E, std::size_t N>
  void choice(const char* key, E& value, const ChoiceNames<N>& names, const char* meaning) {
    line(key, options_json::primaryName(names[static_cast<std::size_t>(value)]), "",
         std::string(meaning) + " (" + options_json::allNames(names) + ")");
  }
  template <std::size_t N>
  void flags(const char* key, std::array<bool, N>& value, const ChoiceNames<N>& names, const char* meaning) {
    std::string text = "[";
    for (std::size_t i = 0; i < N; ++i)
      if (value[i]) text += (text.size() > 1 ? ", " : "") + options_json::primaryName(names[i]);
    line(key, text + "]", "", std::string(meaning) + " (" + options_json::allNames(names) + ")");
  }
  template <class S, class M>
  void optionalField(const char* key, std::optional<S>& value, M S::*member, const char* unit, const char* meaning) {
    const S defaults{};
    std::ostringstream v;
    if constexpr (std::is_same_v<M, bool>) v << ((value ? *value : defaults).*member ? "true" : "false");
    else v << option_rows::number((value ? *value : defaults).*member);
    line(key, v.str(), unit, meaning, !value);
  }
  template <class Sub>
  void group(const char* key, Sub& sub, const char* meaning) {
    *s << indent << key << ":  # " << meaning << "\n";
    YamlWriter w{s, indent + "  "};
    sub.visit(w);
  }
};

}  // namespace

std::string optionTableMarkdown() {
  std::vector<OptionGroup> groups;
  const std::vector<OptionRow> rows = optionRows(PipelineOptions{}, &groups);
  std::ostringstream s;
  s << "Generated from the code by `mfcalib options --markdown`; `mfcalib options --yaml` prints the same\n"
       "as a configuration file of the defaults.\n\n";
  s << "#### Top level\n\nThe registration's own options.\n\n";
  table(s, rowsOf(rows, ""));
  for (const auto& g : groups) {
    const auto direct = rowsOf(rows, g.prefix + ".");
    if (direct.empty()) continue;  // a group of groups: its groups follow
    std::string meaning = g.meaning;
    if (!meaning.empty()) meaning[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(meaning[0])));
    s << "\n#### `" << g.prefix << "`\n\n" << meaning << ".\n\n";
    table(s, direct);
  }
  return s.str();
}

std::string defaultConfigYaml() {
  std::ostringstream s;
  s << "# Every option of mfcalib calibrate at its default (mfcalib options --yaml). Keep the keys you\n"
       "# change, delete the rest; `mfcalib calibrate --config FILE` reads it.\n";
  PipelineOptions o;
  YamlWriter w{&s, ""};
  o.visit(w);
  return s.str();
}

}  // namespace mfcalib::calib
