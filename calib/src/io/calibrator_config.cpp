// Options <-> JSON/YAML for the calibrator (see calibrator_config.hpp and calibrator.hpp).
#include "mfcalib/calib/io/calibrator_config.hpp"

#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "io/config_binding.hpp"

namespace mfcalib::calib {

using nlohmann::json;
using config::leaves;
using config::pointer;
using config::Reader;
using config::Writer;

namespace {

// Every scalar option once, by its dotted key; the same list serves writing and reading.
template <class F>
void bindAll(CalibratorOptions& o, F&& f) {
  f("image_edges.auto_thresholds", o.image_edges.auto_thresholds);
  f("image_edges.noise_factor", o.image_edges.noise_factor);
  f("image_edges.low_ratio", o.image_edges.low_ratio);
  f("image_edges.min_canny_high", o.image_edges.min_canny_high);
  f("image_edges.texture_quantile", o.image_edges.texture_quantile);
  f("image_edges.texture_factor", o.image_edges.texture_factor);
  f("image_edges.subpixel", o.image_edges.subpixel);
  f("image_edges.srgb_input", o.image_edges.srgb_input);
  f("image_edges.canny_low", o.image_edges.canny_low);
  f("image_edges.canny_high", o.image_edges.canny_high);
  f("image_edges.blur_sigma_px", o.image_edges.blur_sigma_px);
  f("image_edges.subpixel_blur_sigma_px", o.image_edges.subpixel_blur_sigma_px);
  f("image_edges.l2_gradient", o.image_edges.l2_gradient);
  f("image_edges.min_component_px", o.image_edges.min_component_px);
  f("beam.enabled", o.beam.enabled);
  f("beam.detection_fraction", o.beam.detection_fraction);
  f("beam.detection_range_10pct_m", o.beam.detection_range_10pct_m);
  f("beam.pulse_resolution_m", o.beam.pulse_resolution_m);
  f("beam.retro_max_reflectivity", o.beam.retro_max_reflectivity);
  f("noise.enabled", o.noise.enabled);
  f("noise.range_sigma_m", o.noise.range_sigma_m);
  f("noise.bearing_sigma_deg", o.noise.bearing_sigma_deg);
  f("noise.pixel_sigma_px", o.noise.pixel_sigma_px);
  f("matcher.kappa", o.matcher.kappa);
  f("matcher.max_line_ratio", o.matcher.max_line_ratio);
  f("matcher.min_line_extent_px", o.matcher.min_line_extent_px);
  f("matcher.max_angle_deg", o.matcher.max_angle_deg);
  f("matcher.border_margin_px", o.matcher.border_margin_px);
  f("solver.loss_scale", o.solver.loss_scale);
  f("solver.max_iterations", o.solver.max_iterations);
  f("solver.num_threads", o.solver.num_threads);
  f("solver.translation_prior_m", o.solver.translation_prior_m);
  f("coarse.enabled", o.coarse.enabled);
  f("coarse.rotation_range_deg", o.coarse.rotation_range_deg);
  f("coarse.rotation_step_deg", o.coarse.rotation_step_deg);
  f("coarse.starts", o.coarse.starts);
  f("coarse.screen_starts", o.coarse.screen_starts);
  f("coarse.screen_rotation_step_deg", o.coarse.screen_rotation_step_deg);
  f("coarse.parallax_steps", o.coarse.parallax_steps);
  f("coarse.view_cone_only", o.coarse.view_cone_only);
  f("coarse.translation_step_m", o.coarse.translation_step_m);
  f("coarse.max_translation_m", o.coarse.max_translation_m);
  f("coarse.min_rotation_step_deg", o.coarse.min_rotation_step_deg);
  f("coarse.tau_px", o.coarse.tau_px);
  f("coarse.min_tau_px", o.coarse.min_tau_px);
  f("coarse.max_points", o.coarse.max_points);
  f("coarse.direction_check", o.coarse.direction_check);
  f("coarse.max_evaluations", o.coarse.max_evaluations);
  f("coarse.min_improvement", o.coarse.min_improvement);
  f("max_iterations", o.max_iterations);
  f("initial_max_distance_px", o.initial_max_distance_px);
  f("final_max_distance_px", o.final_max_distance_px);
  f("distance_shrink", o.distance_shrink);
  f("converge_rotation_deg", o.converge_rotation_deg);
  f("converge_translation_cm", o.converge_translation_cm);
  f("converge_sigma_fraction", o.converge_sigma_fraction);
  f("converge_cycle_sigma", o.converge_cycle_sigma);
  f("converge_cycle_rounds", o.converge_cycle_rounds);
  f("max_points_per_type", o.max_points_per_type);
  f("min_edge_points", o.min_edge_points);
  f("min_image_edge_pixels", o.min_image_edge_pixels);
  f("min_matches", o.min_matches);
  f("max_sigma_rotation_deg", o.max_sigma_rotation_deg);
  f("max_sigma_translation_cm", o.max_sigma_translation_cm);
  f("weak_sigma_translation_cm", o.weak_sigma_translation_cm);
  f("max_jump_rotation_deg", o.max_jump_rotation_deg);
  f("max_jump_translation_cm", o.max_jump_translation_cm);
  f("search_margin_fraction", o.search_margin_fraction);
  f("max_rms_residual_px", o.max_rms_residual_px);
  f("min_match_fraction", o.min_match_fraction);
  f("fine_starts", o.fine_starts);
  f("probe_translation_cm", o.probe_translation_cm);
  f("probe_rotation_deg", o.probe_rotation_deg);
  f("global_rotation_deg", o.global_rotation_deg);
  f("global_rounds", o.global_rounds);
  f("global_below_fraction", o.global_below_fraction);
  f("global_min_z", o.global_min_z);
  f("ambiguity_rotation_deg", o.ambiguity_rotation_deg);
  f("ambiguity_translation_cm", o.ambiguity_translation_cm);
  f("ambiguity_margin", o.ambiguity_margin);
  f("ambiguity_cost_ratio", o.ambiguity_cost_ratio);
  f("jackknife_groups", o.jackknife_groups);
  f("jackknife_cell_px", o.jackknife_cell_px);
  f("independence_cell_px", o.independence_cell_px);
}

json yamlToJson(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      json j = json::object();
      for (const auto& kv : n) j[kv.first.as<std::string>()] = yamlToJson(kv.second);
      return j;
    }
    case YAML::NodeType::Sequence: {
      json j = json::array();
      for (const auto& e : n) j.push_back(yamlToJson(e));
      return j;
    }
    case YAML::NodeType::Scalar: {
      const std::string s = n.Scalar();
      if (n.Tag() == "!") return s;  // quoted: a string
      if (s == "true" || s == "True" || s == "yes") return true;
      if (s == "false" || s == "False" || s == "no") return false;
      try {
        std::size_t pos = 0;
        const long long i = std::stoll(s, &pos);
        if (pos == s.size()) return i;
        const double d = std::stod(s, &pos);
        if (pos == s.size()) return d;
      } catch (const std::exception&) {
      }
      return s;
    }
    default: return nullptr;
  }
}

}  // namespace

std::array<bool, kNumEdgeTypes> parseEdgeTypeList(const std::string& list) {
  std::array<bool, kNumEdgeTypes> use{false, false, false};
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "dc" || item == "depth_continuous") use[0] = true;
    else if (item == "dd" || item == "depth_discontinuous") use[1] = true;
    else if (item == "int" || item == "intensity") use[2] = true;
    else if (!item.empty())
      throw Error("unknown edge type '" + item + "' (known: dc, dd, int, or depth_continuous, depth_discontinuous, intensity)");
  }
  if (!use[0] && !use[1] && !use[2]) throw Error("no edge type selected in '" + list + "'");
  return use;
}

std::string optionsToJson(const CalibratorOptions& options) {
  CalibratorOptions o = options;
  json j = json::object();
  bindAll(o, Writer{&j});
  j["beam"]["model"] = beamBiasModelName(o.beam.model);
  j["beam"]["return_mode"] = returnModeName(o.beam.return_mode);
  if (o.beam.beam) {
    j["beam"]["divergence_vertical_deg"] = o.beam.beam->divergence_vertical_deg;
    j["beam"]["divergence_horizontal_deg"] = o.beam.beam->divergence_horizontal_deg;
    j["beam"]["orientation_deg"] = o.beam.beam->orientation_deg;
    j["beam"]["divergence_is_fwhm"] = o.beam.beam->divergence_is_fwhm;
    j["beam"]["tail_sigmas"] = o.beam.beam->tail_sigmas;
  }
  j["solver"]["loss"] = robustLossName(o.solver.loss);
  json types = json::array();
  for (int t = 0; t < kNumEdgeTypes; ++t)
    if (o.use_types[static_cast<std::size_t>(t)]) types.push_back(edgeTypeName(static_cast<EdgeType>(t)));
  j["edge_types"] = types;
  return j.dump();
}

void applyCalibratorConfig(const std::string& text, const std::string& source, CalibratorOptions* options) {
  json j;
  try {
    const YAML::Node root = loadYamlBounded(text, source);
    if (root.IsNull()) return;
    if (!root.IsMap()) throw Error(source, "a configuration must be a mapping of option names");
    j = yamlToJson(root);
  } catch (const YAML::Exception& e) {
    throw Error(source, std::string("not valid YAML: ") + e.what());
  }
  j.erase("lidar_edges");  // not ours: the LiDAR edge extractor's options
  int used = 0;
  CalibratorOptions o = *options;
  bindAll(o, Reader{&j, &source, &used});
  std::vector<std::string> keys;
  leaves(j, "", &keys);
  std::size_t special = 0;
  if (j.contains("beam") && j["beam"].contains("model")) {
    o.beam.model = parseBeamBiasModel(j["beam"]["model"].get<std::string>());
    ++special;
  }
  if (j.contains("beam") && j["beam"].contains("return_mode")) {
    o.beam.return_mode = parseReturnMode(j["beam"]["return_mode"].get<std::string>());
    ++special;
  }
  if (j.contains("solver") && j["solver"].contains("loss")) {
    o.solver.loss = parseRobustLoss(j["solver"]["loss"].get<std::string>());
    ++special;
  }
  if (j.contains("edge_types")) {
    if (!j["edge_types"].is_array()) throw Error(source, "'edge_types' must be a list");
    std::string list;
    for (const auto& e : j["edge_types"]) list += e.get<std::string>() + ",";
    o.use_types = parseEdgeTypeList(list);
    ++special;
  }
  for (const char* k : {"divergence_vertical_deg", "divergence_horizontal_deg", "orientation_deg", "divergence_is_fwhm",
                        "tail_sigmas"}) {
    if (!j.contains("beam") || !j["beam"].contains(k)) continue;
    if (!o.beam.beam) o.beam.beam = BeamModel{};
    const json& v = j["beam"][k];
    if (std::string(k) == "divergence_is_fwhm") o.beam.beam->divergence_is_fwhm = v.get<bool>();
    else if (!v.is_number()) throw Error(source, std::string("'beam.") + k + "' must be a number");
    else if (std::string(k) == "divergence_vertical_deg") o.beam.beam->divergence_vertical_deg = v.get<double>();
    else if (std::string(k) == "divergence_horizontal_deg") o.beam.beam->divergence_horizontal_deg = v.get<double>();
    else if (std::string(k) == "tail_sigmas") o.beam.beam->tail_sigmas = v.get<double>();
    else o.beam.beam->orientation_deg = v.get<double>();
    ++special;
  }
  if (keys.size() != static_cast<std::size_t>(used) + special) {
    // Find the first key no option took, for the message.
    CalibratorOptions probe;
    json known = json::parse(optionsToJson(probe));
    for (const char* k : {"divergence_vertical_deg", "divergence_horizontal_deg", "orientation_deg", "divergence_is_fwhm",
                        "tail_sigmas"})
      known["beam"][k] = 0;
    for (const auto& k : keys)
      if (k != "edge_types" && !known.contains(pointer(k))) throw Error(source, "unknown option '" + k + "'");
    throw Error(source, "an option is given in an unexpected form");
  }
  o.check();
  *options = o;
}

std::string applyCalibratorConfigText(const std::string& text, const std::string& source, CalibratorOptions* options) {
  applyCalibratorConfig(text, source, options);
  try {
    const YAML::Node root = loadYamlBounded(text, source);
    if (root.IsMap() && root["lidar_edges"]) return yamlToJson(root["lidar_edges"]).dump();
  } catch (const YAML::Exception&) {
  }
  return "";
}

std::string applyCalibratorConfigFile(const std::filesystem::path& file, CalibratorOptions* options) {
  return applyCalibratorConfigText(readBoundedText(file, "a calibrator configuration"), file.string(), options);
}

}  // namespace mfcalib::calib
