#include "validate/trial.hpp"

#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <cctype>
#include <filesystem>
#include <sstream>

#include "mfcalib/core/error.hpp"

namespace mfcalib::validate {

using nlohmann::json;

std::string TrialSpec::key() const {
  std::ostringstream os;
  os << scene << '|' << lidar_model << '|' << integration_s << '|' << config << '|' << perturb_deg << '|'
     << perturb_cm << '|' << trial << '|' << study;
  return os.str();
}

std::string TrialSpec::logFileName() const {
  std::filesystem::path p(scene);
  if (p.filename().empty()) p = p.parent_path();  // "captures/office/"
  const bool scene_file = p.extension() == ".glb" || p.extension() == ".gltf";
  std::ostringstream os;
  os << (scene_file ? p.stem() : p.filename()).string() << '_' << lidar_model << '_' << integration_s << "s_" << config << '_' << perturb_deg << "deg_" << perturb_cm
     << "cm_t" << trial << "_s" << seed;
  std::string name = os.str();
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-' || c == '_')) c = '_';
  return name + ".log";
}

std::string csvHeader() {
  return "study,scene,lidar_model,integration_s,config,trial,seed,perturb_deg,perturb_cm,ran,calibrator_converged,"
         "converged,initial_rotation_deg,initial_translation_cm,rotation_deg,translation_cm,d_rx_deg,d_ry_deg,"
         "d_rz_deg,d_tx_cm,d_ty_cm,d_tz_cm,edges_dc,edges_dd,edges_int,matches_dc,matches_dd,matches_int,"
         "iterations,time_s,s_rx_deg,s_ry_deg,s_rz_deg,s_tx_cm,s_ty_cm,s_tz_cm,kind,member_seed,reason\n";
}

namespace {
std::string csvQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}
}  // namespace

std::string toCsvRow(const TrialRecord& r) {
  std::ostringstream os;
  os << std::setprecision(9);
  const auto& s = r.spec;
  os << s.study << ',' << s.scene << ',' << s.lidar_model << ',' << s.integration_s << ',' << s.config << ','
     << s.trial << ',' << s.seed << ',' << s.perturb_deg << ',' << s.perturb_cm << ',' << r.ran << ','
     << r.calibrator_converged << ',' << r.converged << ',' << r.initial_rotation_deg << ','
     << r.initial_translation_cm << ',' << r.rotation_deg << ',' << r.translation_cm;
  for (double d : r.delta) os << ',' << d;
  for (int e : r.edge_points) os << ',' << e;
  for (int m : r.matches) os << ',' << m;
  os << ',' << r.iterations << ',' << r.time_s;
  for (double v : r.sigma) os << ',' << v;
  os << ',' << s.kind << ',' << s.member_seed << ',' << csvQuote(r.reason) << '\n';
  return os.str();
}

std::string toJsonLine(const TrialRecord& r) {
  const auto& s = r.spec;
  json j = {{"study", s.study},
            {"scene", s.scene},
            {"lidar_model", s.lidar_model},
            {"integration_s", s.integration_s},
            {"config", s.config},
            {"trial", s.trial},
            {"seed", s.seed},
            {"perturb_deg", s.perturb_deg},
            {"perturb_cm", s.perturb_cm},
            {"ran", r.ran},
            {"calibrator_converged", r.calibrator_converged},
            {"converged", r.converged},
            {"reason", r.reason},
            {"verdict_profile", r.verdict_profile},
            {"initial_rotation_deg", r.initial_rotation_deg},
            {"initial_translation_cm", r.initial_translation_cm},
            {"rotation_deg", r.rotation_deg},
            {"translation_cm", r.translation_cm},
            {"delta", r.delta},
            {"sigma", r.sigma},
            {"sigma_hessian", r.sigma_hessian},
            {"sigma_jackknife", r.sigma_jackknife},
            {"sigma_edge_bias", r.sigma_edge_bias},
            {"worst_direction_ratio", r.worst_direction_ratio},
            {"edge_points", r.edge_points},
            {"matches", r.matches},
            {"iterations", r.iterations},
            {"offset_share", r.offset_share},
            {"equally_good_runs", r.equally_good_runs},
            {"equally_good_rotation_deg", r.equally_good_rotation_deg},
            {"equally_good_translation_cm", r.equally_good_translation_cm},
            {"refine_shift", r.refine_shift},
            {"match_fraction", r.match_fraction},
            {"residual_variance", r.residual_variance},
            {"rms_px", r.rms_px},
            {"warnings", r.warnings},
            {"time_s", r.time_s}};
  if (!s.kind.empty()) {
    j["kind"] = s.kind;
    j["member_seed"] = s.member_seed;
  }
  return j.dump() + "\n";
}

TrialRecord fromJsonLine(const std::string& line, const std::filesystem::path& file, int line_number) {
  try {
    const json j = json::parse(line);
    TrialRecord r;
    auto& s = r.spec;
    s.study = j.at("study").get<std::string>();
    s.scene = j.at("scene").get<std::string>();
    s.lidar_model = j.at("lidar_model").get<std::string>();
    s.integration_s = j.at("integration_s").get<double>();
    s.config = j.at("config").get<std::string>();
    s.trial = j.at("trial").get<int>();
    s.seed = j.at("seed").get<std::uint64_t>();
    s.perturb_deg = j.at("perturb_deg").get<double>();
    s.perturb_cm = j.at("perturb_cm").get<double>();
    r.ran = j.at("ran").get<bool>();
    r.calibrator_converged = j.at("calibrator_converged").get<bool>();
    r.converged = j.at("converged").get<bool>();
    r.reason = j.at("reason").get<std::string>();
    if (j.contains("verdict_profile")) r.verdict_profile = j.at("verdict_profile").get<std::string>();
    r.initial_rotation_deg = j.at("initial_rotation_deg").get<double>();
    r.initial_translation_cm = j.at("initial_translation_cm").get<double>();
    r.rotation_deg = j.at("rotation_deg").get<double>();
    r.translation_cm = j.at("translation_cm").get<double>();
    r.delta = j.at("delta").get<std::array<double, 6>>();
    if (j.contains("sigma")) r.sigma = j.at("sigma").get<std::array<double, 6>>();
    if (j.contains("sigma_hessian")) r.sigma_hessian = j.at("sigma_hessian").get<std::array<double, 6>>();
    if (j.contains("sigma_jackknife")) r.sigma_jackknife = j.at("sigma_jackknife").get<std::array<double, 6>>();
    if (j.contains("sigma_edge_bias")) r.sigma_edge_bias = j.at("sigma_edge_bias").get<std::array<double, 6>>();
    r.worst_direction_ratio = j.value("worst_direction_ratio", 0.0);
    r.edge_points = j.at("edge_points").get<std::array<int, 3>>();
    r.matches = j.at("matches").get<std::array<int, 3>>();
    r.iterations = j.at("iterations").get<int>();
    r.offset_share = j.value("offset_share", 0.0);
    r.equally_good_runs = j.value("equally_good_runs", 0);
    r.equally_good_rotation_deg = j.value("equally_good_rotation_deg", 0.0);
    if (j.contains("equally_good_translation_cm"))
      r.equally_good_translation_cm = j.at("equally_good_translation_cm").get<std::array<double, 3>>();
    if (j.contains("refine_shift")) r.refine_shift = j.at("refine_shift").get<std::array<double, 6>>();
    r.match_fraction = j.value("match_fraction", 0.0);
    r.residual_variance = j.value("residual_variance", 0.0);
    r.rms_px = j.value("rms_px", 0.0);
    if (j.contains("warnings")) r.warnings = j.at("warnings").get<std::vector<std::string>>();
    r.time_s = j.at("time_s").get<double>();
    s.kind = j.value("kind", std::string());
    s.member_seed = j.value("member_seed", std::uint64_t{0});
    return r;
  } catch (const json::exception& e) {
    throw Error(file, "line " + std::to_string(line_number) + ": not a trial record (" + e.what() + ")");
  }
}

std::vector<TrialRecord> readJsonLines(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file, "cannot open trial records");
  std::vector<TrialRecord> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    out.push_back(fromJsonLine(line, file, n));
  }
  return out;
}

}  // namespace mfcalib::validate
