#pragma once
// Flags that name one population member (sim/scene_population.hpp), shared by `mfcalib scene` and
// `mfcalib simulate`: a seed, a string hashed to a seed, or a member JSON written earlier, and the
// population options the member was drawn with.
#if defined(MFCALIB_HAVE_SIM)
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "mfcalib/sim/scene_population.hpp"

namespace mfcalib::cli {

struct PopulationFlags {
  std::uint64_t seed = 0;
  std::string from_string, member_json, integration = "default";
  std::vector<std::string> kinds, models;
  double fixed_time_s = 10.0, livox_time_s = sim::PopulationOptions{}.livox_integration_s, image_scale = 1.0;
  CLI::Option* seed_option = nullptr;

  void add(CLI::App& sub) {
    seed_option = sub.add_option("--population-seed", seed, "Population member: its seed (1-1000 = tuning seeds)");
    sub.add_option("--population-string", from_string, "Population member: the seed hashed from this text");
    sub.add_option("--member-json", member_json, "Population member: a member JSON written by `mfcalib scene`");
    sub.add_option("--population-kinds", kinds, "Kinds the member is drawn from (default: all but degenerate)")
        ->delimiter(',');
    sub.add_option("--population-models", models, "LiDAR models the member is drawn from (default: all)")
        ->delimiter(',');
    sub.add_option("--population-integration", integration, "default (Livox 30 s, spinning one sweep) | fixed | range")
        ->capture_default_str();
    sub.add_option("--population-livox-time", livox_time_s,
                   "Livox members' integration time under --population-integration default, s")
        ->capture_default_str();
    sub.add_option("--population-time", fixed_time_s, "Integration time of --population-integration fixed, s")
        ->capture_default_str();
    sub.add_option("--population-image-scale", image_scale, "Scale of the drawn image size (0.1-2)")
        ->capture_default_str();
  }
  bool active() const { return seed_option->count() > 0 || !from_string.empty() || !member_json.empty(); }

  sim::PopulationMember member() const {
    const int ways = (seed_option->count() > 0 ? 1 : 0) + (from_string.empty() ? 0 : 1) + (member_json.empty() ? 0 : 1);
    if (ways > 1)
      throw Error("give one of --population-seed, --population-string and --member-json", ExitCode::kUsage);
    if (!member_json.empty()) {
      return sim::PopulationMember::fromJson(readBoundedText(member_json, "a population member JSON"), member_json);
    }
    sim::PopulationOptions o;
    o.kinds = kinds;
    o.lidar_models = models;
    o.integration = sim::parseIntegrationPolicy(integration);
    o.fixed_integration_s = fixed_time_s;
    o.livox_integration_s = livox_time_s;
    o.image_scale = image_scale;
    return sim::drawMember(o, from_string.empty() ? seed : sim::seedFromString(from_string));
  }
};

}  // namespace mfcalib::cli
#endif
