#pragma once
// Private: the option registry's visitors for JSON (common/options.hpp describes the protocol).
// JsonWriter writes every option of a struct; JsonReader reads the keys a JSON object gives,
// checking each value's type and range, and records which keys it consumed so the caller can
// refuse the rest by name.
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <type_traits>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::calib::options_json {

using nlohmann::json;

/// "depth_continuous|dc" -> "depth_continuous" (the first name is the one written).
inline std::string primaryName(const char* names) {
  const std::string s(names);
  return s.substr(0, s.find('|'));
}

/// Does `given` name the choice `names` ("a|b": either)?
inline bool namesChoice(const char* names, const std::string& given) {
  std::string s(names);
  std::size_t start = 0;
  while (true) {
    const std::size_t bar = s.find('|', start);
    if (s.substr(start, bar == std::string::npos ? std::string::npos : bar - start) == given) return true;
    if (bar == std::string::npos) return false;
    start = bar + 1;
  }
}

template <std::size_t N>
std::string allNames(const ChoiceNames<N>& names) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) out += (i ? ", " : "") + primaryName(names[i]);
  return out;
}

struct JsonWriter {
  json* j;
  template <class T>
  void option(const char* key, T& value, const char*, const char*) {
    (*j)[key] = value;
  }
  template <class E, std::size_t N>
  void choice(const char* key, E& value, const ChoiceNames<N>& names, const char*) {
    (*j)[key] = primaryName(names[static_cast<std::size_t>(value)]);
  }
  template <std::size_t N>
  void flags(const char* key, std::array<bool, N>& value, const ChoiceNames<N>& names, const char*) {
    json list = json::array();
    for (std::size_t i = 0; i < N; ++i)
      if (value[i]) list.push_back(primaryName(names[i]));
    (*j)[key] = list;
  }
  template <class S, class M>
  void optionalField(const char* key, std::optional<S>& value, M S::*member, const char*, const char*) {
    if (value) (*j)[key] = (*value).*member;
  }
  template <class Sub>
  void group(const char* key, Sub& sub, const char*) {
    json& g = (*j)[key];
    g = json::object();
    JsonWriter w{&g};
    sub.visit(w);
  }
};

struct JsonReader {
  const json* j;
  std::string prefix;       ///< dotted key of this level, "" or "fine."
  const std::string* source;  ///< the file, for messages
  std::set<std::string>* used;  ///< full dotted keys consumed

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(*source, "'" + prefix + key + "' " + what);
  }
  const json* find(const char* key) const {
    if (!j->contains(key)) return nullptr;
    used->insert(prefix + key);
    return &(*j)[key];
  }
  template <class T>
  void read(const std::string& key, const json& x, T& value) const {
    if constexpr (std::is_same_v<T, bool>) {
      if (!x.is_boolean()) fail(key, "must be true or false");
      value = x.get<bool>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!x.is_string()) fail(key, "must be a name (a string)");
      value = x.get<std::string>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!x.is_number_integer()) fail(key, "must be an integer");
      if (x.is_number_unsigned()) {
        const auto u = x.get<unsigned long long>();
        if (u > static_cast<unsigned long long>(std::numeric_limits<T>::max())) fail(key, "is out of range");
        value = static_cast<T>(u);
      } else {
        const auto i = x.get<long long>();
        if (std::is_unsigned_v<T> && i < 0) fail(key, "must be a non-negative integer");
        if (!std::is_unsigned_v<T> && (i < static_cast<long long>(std::numeric_limits<T>::min()) ||
                                       i > static_cast<long long>(std::numeric_limits<T>::max())))
          fail(key, "is out of range");
        value = static_cast<T>(i);
      }
    } else {
      if (!x.is_number()) fail(key, "must be a number");
      const double d = x.get<double>();
      if (!std::isfinite(d)) fail(key, "must be a finite number");
      value = d;
    }
  }
  template <class T>
  void option(const char* key, T& value, const char*, const char*) {
    if (const json* x = find(key)) read(key, *x, value);
  }
  template <class E, std::size_t N>
  void choice(const char* key, E& value, const ChoiceNames<N>& names, const char*) {
    const json* x = find(key);
    if (!x) return;
    if (x->is_string())
      for (std::size_t i = 0; i < N; ++i)
        if (namesChoice(names[i], x->get<std::string>())) {
          value = static_cast<E>(i);
          return;
        }
    fail(key, "must be one of: " + allNames(names));
  }
  template <std::size_t N>
  void flags(const char* key, std::array<bool, N>& value, const ChoiceNames<N>& names, const char*) {
    const json* x = find(key);
    if (!x) return;
    if (!x->is_array()) fail(key, "must be a list of: " + allNames(names));
    std::array<bool, N> out{};
    for (const auto& e : *x) {
      bool known = false;
      for (std::size_t i = 0; i < N; ++i)
        if (e.is_string() && namesChoice(names[i], e.get<std::string>())) out[i] = known = true;
      if (!known) fail(key, "lists an unknown name " + e.dump() + " (known: " + allNames(names) + ")");
    }
    value = out;
  }
  template <class S, class M>
  void optionalField(const char* key, std::optional<S>& value, M S::*member, const char*, const char*) {
    const json* x = find(key);
    if (!x) return;
    if (!value) value = S{};
    read(key, *x, (*value).*member);
  }
  template <class Sub>
  void group(const char* key, Sub& sub, const char*) {
    if (!j->contains(key)) return;
    const json& g = (*j)[key];
    used->insert(prefix + key);  // "key:" with nothing (or {}) under it is fine
    if (g.is_null()) return;
    if (!g.is_object()) fail(key, "must be a mapping of option names");
    JsonReader r{&g, prefix + key + ".", source, used};
    sub.visit(r);
  }
};

/// Every option of `options` as JSON text (compact).
template <class O>
std::string optionsToJsonText(const O& options) {
  O copy = options;  // visit() is not const: the readers use the same list
  json j = json::object();
  JsonWriter w{&j};
  copy.visit(w);
  return j.dump();
}

}  // namespace mfcalib::calib::options_json

namespace mfcalib::calib {
using options_json::optionsToJsonText;
}  // namespace mfcalib::calib
