#include <nlohmann/json.hpp>

#include "mfcalib/core/error.hpp"
#include "validate/plan.hpp"

namespace mfcalib::validate {

using nlohmann::json;

namespace {

json populationToJson(const PopulationPlan& p) {
  const sim::PopulationOptions& o = p.options;
  return {{"members", p.members},
          {"seed_first", p.seed_first},
          {"seed_last", p.seed_last},
          {"seed_from", p.seed_from},
          {"tuning", p.tuning},
          {"sim_flags", p.sim_flags},
          {"seed_set", p.seedSet()},
          {"kinds", o.kinds},
          {"lidar_models", o.lidar_models},
          {"integration", sim::integrationPolicyName(o.integration)},
          {"livox_integration_s", o.livox_integration_s},
          {"fixed_integration_s", o.fixed_integration_s},
          {"integration_min_s", o.integration_min_s},
          {"integration_max_s", o.integration_max_s},
          {"height_offset_min_m", o.height_offset_min_m},
          {"height_offset_max_m", o.height_offset_max_m},
          {"max_tilt_offset_deg", o.max_tilt_offset_deg},
          {"baseline_min_m", o.baseline_min_m},
          {"baseline_max_m", o.baseline_max_m},
          {"max_mount_rotation_deg", o.max_mount_rotation_deg},
          {"hfov_min_deg", o.hfov_min_deg},
          {"hfov_max_deg", o.hfov_max_deg},
          {"distortion_models", o.distortion_models},
          {"image_scale", o.image_scale},
          {"exposure_min", o.exposure_min},
          {"exposure_max", o.exposure_max},
          {"texture_size", o.texture_size},
          {"livox_max_rotation_deg", p.livox_max_rotation_deg},
          {"livox_max_translation_cm", p.livox_max_translation_cm},
          {"spinning_max_rotation_deg", p.spinning_max_rotation_deg},
          {"spinning_max_translation_cm", p.spinning_max_translation_cm},
          {"livox_target_rotation_deg", p.livox_target_rotation_deg},
          {"livox_target_translation_cm", p.livox_target_translation_cm},
          {"spinning_target_rotation_deg", p.spinning_target_rotation_deg},
          {"spinning_target_translation_cm", p.spinning_target_translation_cm}};
}

PopulationPlan populationFromJson(const json& j) {
  PopulationPlan p;
  sim::PopulationOptions& o = p.options;
  p.members = j.at("members").get<int>();
  p.seed_first = j.at("seed_first").get<std::uint64_t>();
  p.seed_last = j.at("seed_last").get<std::uint64_t>();
  p.seed_from = j.at("seed_from").get<std::string>();
  p.tuning = j.at("tuning").get<bool>();
  p.sim_flags = j.value("sim_flags", std::string());
  o.kinds = j.at("kinds").get<std::vector<std::string>>();
  o.lidar_models = j.at("lidar_models").get<std::vector<std::string>>();
  o.integration = sim::parseIntegrationPolicy(j.at("integration").get<std::string>());
  o.livox_integration_s = j.at("livox_integration_s").get<double>();
  o.fixed_integration_s = j.at("fixed_integration_s").get<double>();
  o.integration_min_s = j.at("integration_min_s").get<double>();
  o.integration_max_s = j.at("integration_max_s").get<double>();
  o.height_offset_min_m = j.at("height_offset_min_m").get<double>();
  o.height_offset_max_m = j.at("height_offset_max_m").get<double>();
  o.max_tilt_offset_deg = j.at("max_tilt_offset_deg").get<double>();
  o.baseline_min_m = j.at("baseline_min_m").get<double>();
  o.baseline_max_m = j.at("baseline_max_m").get<double>();
  o.max_mount_rotation_deg = j.at("max_mount_rotation_deg").get<double>();
  o.hfov_min_deg = j.at("hfov_min_deg").get<double>();
  o.hfov_max_deg = j.at("hfov_max_deg").get<double>();
  o.distortion_models = j.at("distortion_models").get<std::vector<std::string>>();
  o.image_scale = j.at("image_scale").get<double>();
  o.exposure_min = j.at("exposure_min").get<double>();
  o.exposure_max = j.at("exposure_max").get<double>();
  o.texture_size = j.at("texture_size").get<int>();
  p.livox_max_rotation_deg = j.at("livox_max_rotation_deg").get<double>();
  p.livox_max_translation_cm = j.at("livox_max_translation_cm").get<double>();
  p.spinning_max_rotation_deg = j.at("spinning_max_rotation_deg").get<double>();
  p.spinning_max_translation_cm = j.at("spinning_max_translation_cm").get<double>();
  p.livox_target_rotation_deg = j.at("livox_target_rotation_deg").get<double>();
  p.livox_target_translation_cm = j.at("livox_target_translation_cm").get<double>();
  p.spinning_target_rotation_deg = j.at("spinning_target_rotation_deg").get<double>();
  p.spinning_target_translation_cm = j.at("spinning_target_translation_cm").get<double>();
  return p;
}

}  // namespace

std::string planToJson(const ValidationPlan& p) {
  json j = {{"scenes", p.scenes},
            {"lidar_models", p.lidar_models},
            {"configs", p.configs},
            {"trials", p.trials},
            {"perturb_deg", p.perturb_deg},
            {"perturb_cm", p.perturb_cm},
            {"seed", p.seed},
            {"integration_s", p.integration_s},
            {"ablation", p.ablation},
            {"beam_study", p.beam_study},
            {"basin", p.basin},
            {"time_sweep", p.time_sweep},
            {"basin_steps", p.basin_steps},
            {"integration_steps", p.integration_steps},
            {"max_rotation_deg", p.max_rotation_deg},
            {"max_translation_cm", p.max_translation_cm}};
  if (!p.calibrator_config.empty()) j["calibrator_config"] = p.calibrator_config;
  if (!p.capture_lidar_models.empty()) j["capture_lidar_models"] = p.capture_lidar_models;
  if (p.population.active()) j["population"] = populationToJson(p.population);
  return j.dump(2) + "\n";
}

ValidationPlan planFromJson(const std::string& text, const std::string& source) {
  try {
    const json j = json::parse(text);
    ValidationPlan p;
    p.scenes = j.at("scenes").get<std::vector<std::string>>();
    p.lidar_models = j.at("lidar_models").get<std::vector<std::string>>();
    if (j.contains("capture_lidar_models"))
      p.capture_lidar_models = j.at("capture_lidar_models").get<std::map<std::string, std::string>>();
    p.configs = j.at("configs").get<std::vector<std::string>>();
    p.trials = j.at("trials").get<int>();
    p.perturb_deg = j.at("perturb_deg").get<double>();
    p.perturb_cm = j.at("perturb_cm").get<double>();
    p.seed = j.at("seed").get<std::uint64_t>();
    p.integration_s = j.at("integration_s").get<double>();
    p.ablation = j.at("ablation").get<bool>();
    p.beam_study = j.at("beam_study").get<bool>();
    p.basin = j.at("basin").get<bool>();
    p.time_sweep = j.at("time_sweep").get<bool>();
    p.basin_steps = j.at("basin_steps").get<std::vector<std::pair<double, double>>>();
    p.integration_steps = j.at("integration_steps").get<std::vector<double>>();
    p.max_rotation_deg = j.at("max_rotation_deg").get<double>();
    p.max_translation_cm = j.at("max_translation_cm").get<double>();
    p.calibrator_config = j.value("calibrator_config", std::string());
    if (j.contains("population")) p.population = populationFromJson(j.at("population"));
    p.check();
    return p;
  } catch (const json::exception& e) {
    throw Error(source + ": not a validation plan (" + e.what() + ")");
  }
}

}  // namespace mfcalib::validate
