#include <nlohmann/json.hpp>

#include "mfcalib/core/error.hpp"
#include "validate/plan.hpp"

namespace mfcalib::validate {

using nlohmann::json;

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
  return j.dump(2) + "\n";
}

ValidationPlan planFromJson(const std::string& text, const std::string& source) {
  try {
    const json j = json::parse(text);
    ValidationPlan p;
    p.scenes = j.at("scenes").get<std::vector<std::string>>();
    p.lidar_models = j.at("lidar_models").get<std::vector<std::string>>();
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
    p.check();
    return p;
  } catch (const json::exception& e) {
    throw Error(source + ": not a validation plan (" + e.what() + ")");
  }
}

}  // namespace mfcalib::validate
