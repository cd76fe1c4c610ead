// result.json and the extrinsic files of a calibration run (see result_json.hpp).
#include "mfcalib/calib/io/result_json.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <system_error>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/extrinsic_io.hpp"

namespace mfcalib::calib {

namespace {

using nlohmann::json;

json poseJson(const Isometry3d& T) {
  json rows = json::array();
  for (int i = 0; i < 4; ++i) rows.push_back({T.matrix()(i, 0), T.matrix()(i, 1), T.matrix()(i, 2), T.matrix()(i, 3)});
  const Eigen::Quaterniond q(T.linear());
  return {{"T_camera_lidar", rows},
          {"translation", {{"x", T.translation().x()}, {"y", T.translation().y()}, {"z", T.translation().z()}}},
          {"quaternion", {{"w", q.w()}, {"x", q.x()}, {"y", q.y()}, {"z", q.z()}}}};
}

json vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string resultToJson(const CalibrationResult& r) {
  json j;
  j["format"] = "mfcalib-result/1";
  j["converged"] = r.converged;
  j["failure"] = failureReasonName(r.failure);
  j["reason"] = r.reason;
  j["captures"] = r.captures;
  // The estimate is only written under "extrinsic" when it converged; a failed run keeps its last
  // pose under a name nobody can mistake for a result.
  if (r.converged) j["extrinsic"] = poseJson(r.T_camera_lidar);
  else j["last_pose_not_a_result"] = poseJson(r.T_camera_lidar);
  j["initial"] = poseJson(r.T_initial);
  j["after_coarse"] = poseJson(r.T_coarse);
  j["coarse"] = {{"initial_score_px", r.coarse.initial_score}, {"final_score_px", r.coarse.final_score},
                 {"points_used", r.coarse.points_used}, {"visible_initial", r.coarse.visible_initial},
                 {"evaluations", r.coarse.evaluations}};
  j["iterations"] = r.iterations;
  j["solver_iterations"] = r.solver_iterations;
  j["final_cost"] = r.final_cost;
  j["matches"] = r.matches;
  j["match_fraction"] = r.match_fraction;
  j["offset_share"] = r.offset_share;
  j["fine_starts"] = r.fine_starts;
  j["chosen_start"] = r.chosen_start;
  json types = json::object();
  for (int t = 0; t < kNumEdgeTypes; ++t) {
    const EdgeTypeStats& s = r.per_type[static_cast<std::size_t>(t)];
    types[edgeTypeName(static_cast<EdgeType>(t))] = {
        {"edge_points", s.edge_points}, {"used_points", s.used_points}, {"matches", s.matches},
        {"residual_mean_px", s.residual_mean_px}, {"residual_rms_px", s.residual_rms_px},
        {"visible_points", s.visible_points}, {"match_fraction", s.match_fraction},
        {"residual_median_abs_px", s.residual_median_abs_px}, {"residual_p90_abs_px", s.residual_p90_abs_px}};
  }
  j["edge_types"] = types;
  json hist = json::array();
  for (const auto& h : r.history)
    hist.push_back({{"iteration", h.iteration}, {"max_distance_px", h.max_distance_px}, {"matches", h.matches},
                    {"initial_cost", h.initial_cost}, {"final_cost", h.final_cost}, {"solver_iterations", h.solver_iterations},
                    {"rotation_change_deg", h.rotation_change_deg}, {"translation_change_cm", h.translation_change_cm}});
  j["history"] = hist;
  json cov = json::array();
  for (int i = 0; i < 6; ++i) {
    json row = json::array();
    for (int k = 0; k < 6; ++k) row.push_back(r.covariance(i, k));
    cov.push_back(row);
  }
  j["covariance"] = {{"tangent", "boxplus T = Exp(d) * T_hat, d = (rotation rad, translation m)"},
                     {"matrix", cov},
                     {"residual_variance", r.residual_variance},
                     {"inflation", r.covariance_inflation},
                     {"sigma_rotation_deg", vec3(r.sigma_rotation_deg)},
                     {"sigma_translation_cm", vec3(r.sigma_translation_cm)},
                     {"jackknife_sigma_rotation_deg", vec3(r.jackknife_sigma_rotation_deg)},
                     {"jackknife_sigma_translation_cm", vec3(r.jackknife_sigma_translation_cm)},
                     {"edge_bias_sigma_rotation_deg", vec3(r.edge_bias_sigma_rotation_deg)},
                     {"edge_bias_sigma_translation_cm", vec3(r.edge_bias_sigma_translation_cm)},
                     {"reported_sigma_rotation_deg", vec3(r.reported_sigma_rotation_deg)},
                     {"reported_sigma_translation_cm", vec3(r.reported_sigma_translation_cm)},
                     {"worst_direction_ratio", r.worst_direction_ratio}};
  json weak = json::array();
  for (const auto& w : r.weakly_determined)
    weak.push_back({{"translation_direction_camera", vec3(w.translation_direction)},
                    {"sigma_translation_cm", w.sigma_translation_cm},
                    {"sigma_rotation_deg", w.sigma_rotation_deg}});
  j["weakly_determined"] = weak;
  j["equally_good_runs"] = {{"count", r.equally_good_runs},
                            {"max_rotation_deg", r.equally_good_rotation_deg},
                            {"max_translation_cm_camera", vec3(r.equally_good_translation_cm)}};
  j["refine_shift"] = {{"rotation_deg_camera", vec3(r.refine_shift_rotation_deg)},
                       {"translation_cm_camera", vec3(r.refine_shift_translation_cm)}};
  json tm = json::object();
  for (const auto& s : r.timings) tm[s.stage] = tm.contains(s.stage) ? tm[s.stage].get<double>() + s.seconds : s.seconds;
  tm["total"] = r.total_seconds;
  j["timings_s"] = tm;
  j["warnings"] = r.warnings;
  if (r.error_initial) j["error_initial"] = {{"rotation_deg", r.error_initial->rotation_deg}, {"translation_cm", r.error_initial->translation_cm}};
  if (r.error_final) j["error_vs_ground_truth"] = {{"rotation_deg", r.error_final->rotation_deg}, {"translation_cm", r.error_final->translation_cm}};
  j["verdict_profile"] = {{"profile", r.verdict_profile},
                          {"chosen", r.verdict_profile_automatic ? "from the captures" : "by verdict_profile.choice"},
                          {"reason", r.verdict_profile_reason}};
  j["options"] = r.options_json.empty() ? json::object() : json::parse(r.options_json);
  return j.dump(2) + "\n";
}

WrittenOutputs writeCalibrationOutputs(const std::filesystem::path& out_dir, const CalibrationResult& r) {
  WrittenOutputs w;
  w.result_json = out_dir / "result.json";
  writeTextAtomic(w.result_json, resultToJson(r));
  const auto extrinsic = out_dir / "extrinsic.yaml";
  const auto exports = out_dir / "extrinsic_exports.txt";
  if (!r.converged) {
    // A stale extrinsic from an earlier successful run next to a failed result.json would mislead.
    std::error_code ec;
    std::filesystem::remove(extrinsic, ec);
    std::filesystem::remove(exports, ec);
    return w;
  }
  Extrinsic e;
  e.T_camera_lidar = r.T_camera_lidar;
  writeExtrinsicFile(extrinsic, e);
  w.extrinsic = extrinsic;
  writeTextAtomic(exports, "# ROS 2\n" + toRos2StaticTransform(e) + "\n\n# URDF\n" + toUrdfJoint(e) + "\n\n# KITTI\n" +
                               toKittiLine(e) + "\n");
  w.exports = exports;
  return w;
}

}  // namespace mfcalib::calib
