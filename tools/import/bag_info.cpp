// `mfcalib info BAG`: what a bag holds, and which topics an import would read.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "import/bag.hpp"
#include "import/bag_import.hpp"
#include "import/messages.hpp"

namespace mfcalib::bag {

namespace {

double spanS(const BagTopic& t) { return 1e-9 * static_cast<double>(t.last_ns - t.first_ns); }
double rateHz(const BagTopic& t) { return t.count > 1 && t.last_ns > t.first_ns ? (t.count - 1) / spanS(t) : 0.0; }

}  // namespace

std::string formatBagInfo(Bag& bag) {
  std::ostringstream os;
  char buf[512];
  os << "bag         " << bag.path().string() << "\n";
  os << "format      " << bag.format() << "\n";
  std::snprintf(buf, sizeof(buf), "duration    %.3f s (from %.3f s, receive time)\n", 1e-9 * static_cast<double>(bag.endNs() - bag.startNs()),
                1e-9 * static_cast<double>(bag.startNs()));
  os << buf;
  std::size_t wn = 5, wt = 4;
  for (const auto& t : bag.topics()) {
    wn = std::max(wn, t.name.size());
    wt = std::max(wt, t.type.size());
  }
  std::snprintf(buf, sizeof(buf), "%-*s  %-*s  %-11s %9s %11s %9s %10s\n", static_cast<int>(wn), "topic", static_cast<int>(wt), "type",
                "import as", "messages", "duration", "rate", "first at");
  os << buf;
  for (const auto& t : bag.topics()) {
    std::snprintf(buf, sizeof(buf), "%-*s  %-*s  %-11s %9llu %9.3f s %6.2f Hz %8.3f s\n", static_cast<int>(wn), t.name.c_str(),
                  static_cast<int>(wt), t.type.c_str(), roleName(roleOfType(t.type)), static_cast<unsigned long long>(t.count),
                  spanS(t), rateHz(t), 1e-9 * static_cast<double>(t.first_ns - bag.startNs()));
    os << buf;
  }
  return os.str();
}

std::string bagInfoJson(Bag& bag) {
  nlohmann::ordered_json j;
  j["bag"] = bag.path().string();
  j["format"] = bag.format();
  j["start_ns"] = bag.startNs();
  j["duration_s"] = 1e-9 * static_cast<double>(bag.endNs() - bag.startNs());
  j["topics"] = nlohmann::json::array();
  for (const auto& t : bag.topics())
    j["topics"].push_back({{"name", t.name}, {"type", t.type}, {"role", roleName(roleOfType(t.type))}, {"messages", t.count},
                           {"first_ns", t.first_ns}, {"last_ns", t.last_ns}, {"duration_s", spanS(t)}, {"rate_hz", rateHz(t)}});
  return j.dump(2) + "\n";
}

}  // namespace mfcalib::bag
