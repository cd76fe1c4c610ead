#include "validate/plan.hpp"

#include <cstdio>

#include "mfcalib/core/error.hpp"

namespace mfcalib::validate {

ConfigSpec parseConfig(const std::string& name) {
  ConfigSpec c;
  c.name = name;
  std::string edges = name;
  const std::string nobeam = "-nobeam";
  if (edges.size() > nobeam.size() && edges.compare(edges.size() - nobeam.size(), nobeam.size(), nobeam) == 0) {
    c.beam_correction = false;
    edges = edges.substr(0, edges.size() - nobeam.size());
  }
  if (edges == "all") return c;
  c.depth_continuous = c.depth_discontinuous = c.intensity = false;
  size_t start = 0;
  while (start <= edges.size()) {
    const size_t end = edges.find('+', start);
    const std::string part = edges.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (part == "dc") c.depth_continuous = true;
    else if (part == "dd") c.depth_discontinuous = true;
    else if (part == "int") c.intensity = true;
    else
      throw Error("unknown calibrator configuration '" + name +
                  "' (expected all, dc, dd, int, their '+' combinations, with an optional -nobeam suffix)");
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return c;
}

void ValidationPlan::check() const {
  population.check();
  if (scenes.empty() && !population.active()) throw Error("validation plan: no scenes");
  if (population.active() && (ablation || beam_study || basin || time_sweep))
    throw Error("validation plan: a population run has no ablation, beam, basin or time study (run them on the "
                "bundled scenes)", ExitCode::kUsage);
  if (lidar_models.empty()) throw Error("validation plan: no LiDAR model");
  if (configs.empty()) throw Error("validation plan: no calibrator configuration");
  for (const auto& c : configs) parseConfig(c);
  if (trials < 1) throw Error("validation plan: trials must be at least 1");
  if (!(perturb_deg >= 0) || !(perturb_cm >= 0)) throw Error("validation plan: perturbation must be non-negative");
  if (!(integration_s > 0)) throw Error("validation plan: integration time must be positive");
  if (!(max_rotation_deg > 0) || !(max_translation_cm > 0)) throw Error("validation plan: bounds must be positive");
}

namespace {

// splitmix64 finaliser: seeds from indices, independent of scheduling.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t hashString(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

struct Step {
  double deg, cm, integration_s;
};

std::uint64_t trialSeed(const ValidationPlan& plan, const std::string& scene, size_t step, int trial) {
  return mix(plan.seed ^ mix(hashString(scene) ^ mix(step * 1000003ULL + static_cast<std::uint64_t>(trial))));
}

// A member's trials are seeded by its scene name (kind and seed) like a bundled scene's, so the
// member alone (`--population 1 --population-seeds S-S`) gets the same starts as in a large run.
void addPopulation(std::vector<TrialSpec>& out, const ValidationPlan& plan) {
  for (std::uint64_t seed : plan.population.seeds()) {
    const sim::PopulationMember m = sim::drawMember(plan.population.options, seed);
    for (const auto& config : plan.configs)
      for (int t = 0; t < plan.trials; ++t) {
        TrialSpec s;
        s.study = kPopulationStudy;
        s.scene = memberSceneName(m);
        s.kind = m.scene.kind;
        s.member_seed = seed;
        s.lidar_model = m.lidar_model;
        s.integration_s = m.integration_time_s;
        s.config = config;
        s.trial = t;
        s.perturb_deg = plan.perturb_deg;
        s.perturb_cm = plan.perturb_cm;
        s.seed = trialSeed(plan, s.scene, 0, t);
        out.push_back(s);
      }
  }
}

// A capture folder's trials carry its own LiDAR model (once), a scene's every planned model.
std::vector<std::string> modelsOf(const ValidationPlan& plan, const std::string& scene) {
  const auto it = plan.capture_lidar_models.find(scene);
  if (it != plan.capture_lidar_models.end()) return {it->second};
  return plan.lidar_models;
}

void addStudy(std::vector<TrialSpec>& out, const ValidationPlan& plan, const std::string& study,
              const std::vector<Step>& steps, const std::vector<std::string>& configs) {
  for (const auto& scene : plan.scenes)
    for (const auto& model : modelsOf(plan, scene))
      for (size_t k = 0; k < steps.size(); ++k)
        for (const auto& config : configs)
          for (int t = 0; t < plan.trials; ++t) {
            TrialSpec s;
            s.study = study;
            s.scene = scene;
            s.lidar_model = model;
            s.integration_s = steps[k].integration_s;
            s.config = config;
            s.trial = t;
            s.perturb_deg = steps[k].deg;
            s.perturb_cm = steps[k].cm;
            s.seed = trialSeed(plan, scene, k, t);
            out.push_back(s);
          }
}

}  // namespace

std::vector<TrialSpec> expandPlan(const ValidationPlan& plan) {
  plan.check();
  std::vector<TrialSpec> out;
  const Step base{plan.perturb_deg, plan.perturb_cm, plan.integration_s};
  addStudy(out, plan, "table", {base}, plan.configs);
  if (plan.ablation)
    addStudy(out, plan, "ablation", {base}, {"all", "dc", "dd", "int", "dc+dd", "dc+int", "dd+int"});
  if (plan.beam_study) addStudy(out, plan, "beam", {base}, {"all", "all-nobeam"});
  if (plan.basin) {
    std::vector<Step> steps;
    for (const auto& [deg, cm] : plan.basin_steps) steps.push_back({deg, cm, plan.integration_s});
    addStudy(out, plan, "basin", steps, {plan.configs.front()});
  }
  if (plan.time_sweep) {
    std::vector<Step> steps;
    for (double t : plan.integration_steps) steps.push_back({plan.perturb_deg, plan.perturb_cm, t});
    addStudy(out, plan, "time", steps, {plan.configs.front()});
  }
  if (plan.population.active()) addPopulation(out, plan);
  return out;
}

ErrorBounds convergedBounds(const ValidationPlan& plan, const TrialSpec& spec) {
  if (spec.study == kPopulationStudy) return falseAcceptBounds(plan.population, spec.lidar_model);
  return {plan.max_rotation_deg, plan.max_translation_cm};
}

std::vector<TrialSpec> selectShard(const std::vector<TrialSpec>& all, int i, int n) {
  if (n < 1 || i < 0 || i >= n) throw Error("shard " + std::to_string(i) + "/" + std::to_string(n) + " is invalid");
  std::vector<TrialSpec> out;
  for (size_t k = static_cast<size_t>(i); k < all.size(); k += static_cast<size_t>(n)) out.push_back(all[k]);
  return out;
}

std::pair<int, int> parseShard(const std::string& text) {
  int i = -1, n = -1;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &extra) != 2 || n < 1 || i < 0 || i >= n)
    throw Error("--shard expects i/n with 0 <= i < n, got '" + text + "'");
  return {i, n};
}

}  // namespace mfcalib::validate
