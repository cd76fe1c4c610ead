// Population runs: seeds, bounds and the reproduction command (see population.hpp).
#include "validate/population.hpp"

#include <cerrno>
#include <cstdlib>
#include <sstream>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::validate {

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

}  // namespace

std::uint64_t memberSeed(std::uint64_t base, int index) {
  std::uint64_t z = base + 0x9e3779b97f4a7c15ULL * (static_cast<std::uint64_t>(index) + 1);  // splitmix64
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return sim::isTuningSeed(z) ? z + sim::kTuningSeedLast : z;
}

std::pair<std::uint64_t, std::uint64_t> parseSeedRange(const std::string& text) {
  const auto bad = [&] {
    return Error("--population-seeds expects A-B with 1 <= A <= B (decimal), got '" + text + "'", ExitCode::kUsage);
  };
  const size_t dash = text.find('-');
  if (dash == std::string::npos || dash == 0 || dash + 1 >= text.size()) throw bad();
  auto number = [&](const std::string& part) {
    if (part.find_first_not_of("0123456789") != std::string::npos) throw bad();
    errno = 0;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(part.c_str(), &end, 10);
    if (errno == ERANGE || *end != '\0') throw bad();
    return static_cast<std::uint64_t>(v);
  };
  const std::uint64_t a = number(text.substr(0, dash)), b = number(text.substr(dash + 1));
  if (a < 1 || a > b) throw bad();
  return {a, b};
}

void PopulationPlan::check() const {
  auto usage = [](const std::string& what) { throw Error("population: " + what, ExitCode::kUsage); };
  if (members < 0) usage("the number of members must be at least 1");
  if (!active()) return;
  const bool range = seed_last >= seed_first && (seed_first != 0 || seed_last != 0);
  if (range == !seed_from.empty()) usage("give one seed source: a range (--population-seeds A-B) or a string (--population-seed-from)");
  if (range && static_cast<std::uint64_t>(members - 1) > seed_last - seed_first)
    usage("the range " + std::to_string(seed_first) + "-" + std::to_string(seed_last) + " holds fewer than " +
          std::to_string(members) + " seeds");
  try {
    options.check();
  } catch (const Error& e) {
    usage(e.what());
  }
  for (double v : {livox_max_rotation_deg, livox_max_translation_cm, spinning_max_rotation_deg, spinning_max_translation_cm,
                   livox_target_rotation_deg, livox_target_translation_cm, spinning_target_rotation_deg,
                   spinning_target_translation_cm})
    if (!(v > 0)) usage("error bounds and targets must be positive");
  if (!tuning && seedSet() == "tuning")
    usage("seeds " + std::to_string(sim::kTuningSeedFirst) + "-" + std::to_string(sim::kTuningSeedLast) +
          " are the tuning seeds that development looks at; an evaluation uses other seeds (a range above " +
          std::to_string(sim::kTuningSeedLast) + " or --population-seed-from), or say --tuning-run");
}

std::vector<std::uint64_t> PopulationPlan::seeds() const {
  std::vector<std::uint64_t> out;
  if (!active()) return out;
  if (!seed_from.empty()) {
    const std::uint64_t base = sim::seedFromString(seed_from);
    for (int i = 0; i < members; ++i) out.push_back(memberSeed(base, i));
  } else {
    for (int i = 0; i < members; ++i) out.push_back(seed_first + static_cast<std::uint64_t>(i));
  }
  return out;
}

std::string PopulationPlan::seedSet() const {
  for (std::uint64_t s : seeds())
    if (sim::isTuningSeed(s)) return "tuning";
  return "evaluation";
}

std::string PopulationPlan::seedSource() const {
  if (!seed_from.empty()) return "seeds drawn from '" + seed_from + "'";
  return "seeds " + std::to_string(seed_first) + "-" + std::to_string(seed_first + static_cast<std::uint64_t>(members) - 1);
}

std::string memberSceneName(const sim::PopulationMember& m) { return m.scene.kind + "-" + std::to_string(m.seed); }

bool isSpinningModel(const std::string& lidar_model) {
  return lidarModel(lidar_model).kind == LidarModel::Kind::kSpinning;
}

ErrorBounds falseAcceptBounds(const PopulationPlan& p, const std::string& lidar_model) {
  return isSpinningModel(lidar_model) ? ErrorBounds{p.spinning_max_rotation_deg, p.spinning_max_translation_cm}
                                      : ErrorBounds{p.livox_max_rotation_deg, p.livox_max_translation_cm};
}

ErrorBounds accuracyTarget(const PopulationPlan& p, const std::string& lidar_model) {
  return isSpinningModel(lidar_model) ? ErrorBounds{p.spinning_target_rotation_deg, p.spinning_target_translation_cm}
                                      : ErrorBounds{p.livox_target_rotation_deg, p.livox_target_translation_cm};
}

std::string populationOptionFlags(const PopulationPlan& p) {
  std::ostringstream os;
  const sim::PopulationOptions& o = p.options;
  if (!o.kinds.empty()) os << " --population-kinds " << joined(o.kinds);
  if (!o.lidar_models.empty()) os << " --population-models " << joined(o.lidar_models);
  if (o.integration != sim::IntegrationPolicy::kDefault)
    os << " --population-integration " << sim::integrationPolicyName(o.integration);
  if (o.integration == sim::IntegrationPolicy::kFixed) os << " --population-time " << o.fixed_integration_s;
  if (o.integration == sim::IntegrationPolicy::kDefault && o.livox_integration_s != sim::PopulationOptions{}.livox_integration_s)
    os << " --population-livox-time " << o.livox_integration_s;
  if (o.image_scale != 1.0) os << " --population-image-scale " << o.image_scale;
  return os.str();
}

std::string reproduceCommand(const PopulationPlan& p, std::uint64_t member_seed, const std::string& extra) {
  const std::string s = std::to_string(member_seed);
  std::ostringstream os;
  os << "mfcalib validate --population 1 --population-seeds " << s << "-" << s
     << (sim::isTuningSeed(member_seed) ? " --tuning-run" : "") << populationOptionFlags(p) << extra
     << " -o out/member-" << s << "   # the member's scene alone: mfcalib scene --population-seed " << s
     << populationOptionFlags(p) << " -o member-" << s << ".glb";
  return os.str();
}

}  // namespace mfcalib::validate
