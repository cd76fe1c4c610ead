#pragma once
// Private: binding option structs to dotted JSON keys, one list per struct serving both directions
// (calibrator_config.cpp, lidar_edge_config.cpp).
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib::config {

using nlohmann::json;

inline json::json_pointer pointer(const std::string& dotted) {
  std::string p = "/" + dotted;
  for (char& c : p)
    if (c == '.') c = '/';
  return json::json_pointer(p);
}

struct Writer {
  json* j;
  template <class T>
  void operator()(const char* key, T& v) const { (*j)[pointer(key)] = v; }
};

struct Reader {
  const json* j;
  const std::string* source;
  int* used;
  template <class T>
  void operator()(const char* key, T& v) const {
    const auto p = pointer(key);
    if (!j->contains(p)) return;
    ++*used;
    const json& x = (*j)[p];
    if constexpr (std::is_same_v<T, bool>) {
      if (!x.is_boolean()) throw Error(*source, std::string("'") + key + "' must be true or false");
    } else {
      if (!x.is_number()) throw Error(*source, std::string("'") + key + "' must be a number");
      if constexpr (std::is_integral_v<T>)
        if (!x.is_number_integer() || (std::is_unsigned_v<T> && x.get<long long>() < 0))
          throw Error(*source, std::string("'") + key + "' must be a non-negative integer");
    }
    v = x.get<T>();
  }
};


// Counts the leaves of a JSON object, so keys that no option consumed can be reported.
inline void leaves(const json& j, const std::string& prefix, std::vector<std::string>* out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) leaves(*it, key, out);
    else out->push_back(key);
  }
}


}  // namespace mfcalib::calib::config
