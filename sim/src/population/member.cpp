// A population member as JSON (and back), its scene, and its simulate options.
#include <nlohmann/json.hpp>

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/scene_population.hpp"

namespace mfcalib::sim {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string PopulationMember::toJson() const {
  const GeneratorRig& r = scene.rig;
  nlohmann::ordered_json j;
  j["seed"] = seed;
  j["kind"] = scene.kind;
  j["scene_seed"] = scene.seed;
  j["size"] = scene.size;
  j["texture_size"] = scene.texture_size;
  j["vary"] = scene.vary;
  j["height_offset_m"] = r.height_offset_m;
  j["tilt_offset_deg"] = r.tilt_offset_deg;
  j["baseline_m"] = vec(r.camera_in_lidar_m);
  j["mount_rotation_deg"] = vec(r.mount_rotation_deg);
  j["image_width"] = r.image_width;
  j["image_height"] = r.image_height;
  j["hfov_deg"] = hfov_deg;
  j["pinhole_fx_px"] = r.camera_fx;
  j["distortion"] = distortion;
  j["coefficients"] = coefficients;
  j["focal_px"] = focal_px;
  j["exposure"] = exposure;
  j["full_well_e"] = full_well_e;
  j["read_noise_e"] = read_noise_e;
  j["lidar_model"] = lidar_model;
  j["integration_time_s"] = integration_time_s;
  j["capture_seed"] = capture_seed;
  return j.dump(2) + "\n";
}

PopulationMember PopulationMember::fromJson(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw Error(source, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) throw Error(source, "a population member must be a JSON object");
  auto get = [&](const char* key) -> const nlohmann::json& {
    if (!j.contains(key)) throw Error(source, std::string("missing key '") + key + "'");
    return j.at(key);
  };
  auto number = [&](const char* key) {
    const nlohmann::json& v = get(key);
    if (!v.is_number()) throw Error(source, std::string("'") + key + "' must be a number");
    return v.get<double>();
  };
  auto integer = [&](const char* key) {
    const nlohmann::json& v = get(key);
    if (!v.is_number_unsigned()) throw Error(source, std::string("'") + key + "' must be a non-negative integer");
    return v.get<std::uint64_t>();
  };
  auto text_of = [&](const char* key) {
    const nlohmann::json& v = get(key);
    if (!v.is_string()) throw Error(source, std::string("'") + key + "' must be a string");
    return v.get<std::string>();
  };
  auto vector3 = [&](const char* key) {
    const nlohmann::json& v = get(key);
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      throw Error(source, std::string("'") + key + "' must be a list of 3 numbers");
    return Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  };
  PopulationMember m;
  m.seed = integer("seed");
  m.scene.kind = text_of("kind");
  m.scene.seed = integer("scene_seed");
  m.scene.size = number("size");
  m.scene.texture_size = static_cast<int>(integer("texture_size"));
  if (!get("vary").is_boolean()) throw Error(source, "'vary' must be true or false");
  m.scene.vary = get("vary").get<bool>();
  GeneratorRig& r = m.scene.rig;
  r.height_offset_m = number("height_offset_m");
  r.tilt_offset_deg = number("tilt_offset_deg");
  r.camera_in_lidar_m = vector3("baseline_m");
  r.mount_rotation_deg = vector3("mount_rotation_deg");
  r.image_width = static_cast<int>(integer("image_width"));
  r.image_height = static_cast<int>(integer("image_height"));
  m.hfov_deg = number("hfov_deg");
  r.camera_fx = number("pinhole_fx_px");
  m.distortion = text_of("distortion");
  const nlohmann::json& c = get("coefficients");
  if (!c.is_array()) throw Error(source, "'coefficients' must be a list of numbers");
  for (const auto& v : c) {
    if (!v.is_number()) throw Error(source, "'coefficients' must be a list of numbers");
    m.coefficients.push_back(v.get<double>());
  }
  m.focal_px = number("focal_px");
  m.exposure = number("exposure");
  m.full_well_e = number("full_well_e");
  m.read_noise_e = number("read_noise_e");
  m.lidar_model = text_of("lidar_model");
  m.integration_time_s = number("integration_time_s");
  m.capture_seed = integer("capture_seed");
  try {  // the same checks a simulation would make, named after the file
    m.scene.check();
    simulateOptionsFor(m).lidar.check();
    simulateOptionsFor(m).camera.check();
    simulateOptionsFor(m).render.check();
  } catch (const Error& e) {
    throw Error(source, e.what());
  }
  return m;
}

GeneratedScene generateMember(const PopulationMember& member) { return generateScene(member.scene); }

SimulateOptions simulateOptionsFor(const PopulationMember& m, const SimulateOptions& base) {
  SimulateOptions o = base;
  o.lidar_model = m.lidar_model;
  o.lidar.integration_time_s = m.integration_time_s;
  o.lidar.seed = m.capture_seed;
  o.camera.width = m.scene.rig.image_width;
  o.camera.height = m.scene.rig.image_height;
  o.camera.focal_px = m.focal_px;
  o.camera.distortion = m.distortion;
  o.camera.coefficients = m.coefficients;
  o.render.exposure = m.exposure;
  o.render.full_well = m.full_well_e;
  o.render.read_noise = m.read_noise_e;
  o.render.seed = m.capture_seed;
  return o;
}

}  // namespace mfcalib::sim
