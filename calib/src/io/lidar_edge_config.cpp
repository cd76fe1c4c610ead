// The LiDAR edge options <-> JSON (see lidar_edge_config.hpp).
#include "mfcalib/calib/io/lidar_edge_config.hpp"

#include <vector>

#include "io/config_binding.hpp"

namespace mfcalib::calib {

namespace {

using config::json;

// Every scalar option once, by its dotted key (lidar_edges.hpp and the headers it includes).
template <class F>
void bindAll(LidarEdgeOptions& o, F&& f) {
  f("min_range", o.min_range);
  f("max_range", o.max_range);
  f("min_points", o.min_points);
  DepthContinuousOptions& dc = o.depth_continuous;
  f("depth_continuous.enabled", dc.enabled);
  f("depth_continuous.voxel_size", dc.voxel_size);
  f("depth_continuous.voxel_margin", dc.voxel_margin);
  f("depth_continuous.plane.min_points", dc.plane.min_points);
  f("depth_continuous.plane.thickness", dc.plane.thickness);
  f("depth_continuous.plane.max_planes", dc.plane.max_planes);
  f("depth_continuous.plane.iterations", dc.plane.iterations);
  f("depth_continuous.plane.score_points", dc.plane.score_points);
  f("depth_continuous.min_angle_deg", dc.min_angle_deg);
  f("depth_continuous.max_angle_deg", dc.max_angle_deg);
  f("depth_continuous.sample_step", dc.sample_step);
  f("depth_continuous.support_radius", dc.support_radius);
  f("depth_continuous.min_support_points", dc.min_support_points);
  f("depth_continuous.min_segment_length", dc.min_segment_length);
  f("depth_continuous.refit_margin", dc.refit_margin);
  f("depth_continuous.refit_margin_relative", dc.refit_margin_relative);
  f("depth_continuous.flat_test", dc.flat_test);
  f("depth_continuous.min_apparent_width_deg", dc.min_apparent_width_deg);
  f("depth_continuous.flatness.max_width", dc.flatness.max_width);
  f("depth_continuous.flatness.min_width", dc.flatness.min_width);
  f("depth_continuous.flatness.max_bow", dc.flatness.max_bow);
  f("depth_continuous.flatness.min_radius", dc.flatness.min_radius);
  f("depth_continuous.flatness.stretch", dc.flatness.stretch);
  f("depth_continuous.flatness.min_bin_points", dc.flatness.min_bin_points);
  f("depth_continuous.max_points", dc.max_points);
  f("depth_continuous.seed", dc.seed);
  SphericalEdgeOptions& sp = o.spherical;
  f("spherical.image.resolution_deg", sp.image.resolution_deg);
  f("spherical.image.ring_azimuth_resolution_deg", sp.image.ring_azimuth_resolution_deg);
  f("spherical.image.estimate_rings", sp.image.estimate_rings);
  f("spherical.image.max_pixels", sp.image.max_pixels);
  f("spherical.depth.enabled", sp.depth.enabled);
  f("spherical.depth.jump_min", sp.depth.jump_min);
  f("spherical.depth.jump_relative", sp.depth.jump_relative);
  f("spherical.depth.outermost_points", sp.depth.outermost_points);
  f("spherical.depth.midpoint", sp.depth.midpoint);
  f("spherical.depth.overlap_boundary", sp.depth.overlap_boundary);
  f("spherical.depth.normal_window_px", sp.depth.normal_window_px);
  f("spherical.depth.planar_rms", sp.depth.planar_rms);
  f("spherical.depth.planar_rms_relative", sp.depth.planar_rms_relative);
  f("spherical.intensity.enabled", sp.intensity.enabled);
  f("spherical.intensity.incidence_compensation", sp.intensity.incidence_compensation);
  f("spherical.intensity.min_cos_incidence", sp.intensity.min_cos_incidence);
  f("spherical.intensity.ground.max_tilt_deg", sp.intensity.ground.max_tilt_deg);
  f("spherical.intensity.ground.min_depth_m", sp.intensity.ground.min_depth_m);
  f("spherical.intensity.ground.tolerance_m", sp.intensity.ground.tolerance_m);
  f("spherical.intensity.ground.iterations", sp.intensity.ground.iterations);
  f("spherical.intensity.ground.sample_pixels", sp.intensity.ground.sample_pixels);
  f("spherical.intensity.ground.min_inlier_fraction", sp.intensity.ground.min_inlier_fraction);
  f("spherical.intensity.ground.neighbour_deg", sp.intensity.ground.neighbour_deg);
  f("spherical.intensity.ground.seed", sp.intensity.ground.seed);
  f("spherical.intensity.canny_low", sp.intensity.canny_low);
  f("spherical.intensity.canny_high", sp.intensity.canny_high);
  f("spherical.intensity.blur_sigma_px", sp.intensity.blur_sigma_px);
  f("spherical.intensity.planar_window_px", sp.intensity.planar_window_px);
  f("spherical.intensity.planar_rms", sp.intensity.planar_rms);
  f("spherical.intensity.planar_rms_relative", sp.intensity.planar_rms_relative);
  f("spherical.intensity.depth_edge_clearance_px", sp.intensity.depth_edge_clearance_px);
  f("spherical.intensity.ground_border_clearance_px", sp.intensity.ground_border_clearance_px);
  RingEdgeOptions& rg = sp.ring;
  f("spherical.ring.enabled", rg.enabled);
  f("spherical.ring.max_gap_px", rg.max_gap_px);
  f("spherical.ring.thin_posts", rg.thin_posts);
  f("spherical.ring.thin_min_elevation_deg", rg.thin_min_elevation_deg);
  f("spherical.ring.jump_min", rg.jump_min);
  f("spherical.ring.jump_relative", rg.jump_relative);
  f("spherical.ring.continuity_points", rg.continuity_points);
  f("spherical.ring.smooth_min", rg.smooth_min);
  f("spherical.ring.smooth_relative", rg.smooth_relative);
  f("spherical.ring.paint_min_step", rg.paint_min_step);
  f("spherical.ring.paint_min_ratio", rg.paint_min_ratio);
  f("spherical.ring.paint_window", rg.paint_window);
  f("spherical.ring.line_tolerance", rg.line_tolerance);
  f("spherical.ring.line_tolerance_relative", rg.line_tolerance_relative);
  f("spherical.ring.confirm_px", rg.confirm_px);
  f("spherical.ring.link_max_m", rg.link_max_m);
  f("spherical.ring.min_chain", rg.min_chain);
  f("spherical.ring.sky_edges", rg.sky_edges);
  f("spherical.ring.sky_gap_px", rg.sky_gap_px);
  f("spherical.ring.sky_min_elevation_deg", rg.sky_min_elevation_deg);
  f("spherical.ring.cross_edges", rg.cross_edges);
  f("spherical.ring.cross_min_run", rg.cross_min_run);
  f("spherical.ring.cross_max_spacing_deg", rg.cross_max_spacing_deg);
  f("spherical.ring.cross_stride", rg.cross_stride);
  f("spherical.ring.cross_surface_m", rg.cross_surface_m);
  f("spherical.ring.cross_surface_relative", rg.cross_surface_relative);
  f("spherical.ring.cross_paint", rg.cross_paint);
  f("spherical.ring.cross_paint_max_spacing_deg", rg.cross_paint_max_spacing_deg);
  f("spherical.min_component_px", sp.min_component_px);
  f("spherical.tangent_window_px", sp.tangent_window_px);
  f("spherical.border_margin_px", sp.border_margin_px);
}

}  // namespace

std::string lidarEdgeOptionsToJson(const LidarEdgeOptions& options) {
  LidarEdgeOptions o = options;
  json j = json::object();
  bindAll(o, config::Writer{&j});
  j["spherical"]["image"]["ring_field"] = o.spherical.image.ring_field;
  return j.dump();
}

void applyLidarEdgeConfig(const std::string& json_text, const std::string& source, LidarEdgeOptions* options) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    throw Error(source, std::string("lidar_edges: not valid: ") + e.what());
  }
  if (j.is_null()) return;
  if (!j.is_object()) throw Error(source, "'lidar_edges' must be a mapping of option names");
  LidarEdgeOptions o = *options;
  int used = 0;
  try {
    bindAll(o, config::Reader{&j, &source, &used});
  } catch (const json::exception& e) {
    throw Error(source, std::string("lidar_edges: ") + e.what());
  }
  std::size_t special = 0;
  const auto ring_field = config::pointer("spherical.image.ring_field");
  if (j.contains(ring_field)) {
    if (!j[ring_field].is_string()) throw Error(source, "'lidar_edges.spherical.image.ring_field' must be a name");
    o.spherical.image.ring_field = j[ring_field].get<std::string>();
    ++special;
  }
  std::vector<std::string> keys;
  config::leaves(j, "", &keys);
  if (keys.size() != static_cast<std::size_t>(used) + special) {
    const json known = json::parse(lidarEdgeOptionsToJson(LidarEdgeOptions{}));
    for (const auto& k : keys)
      if (!known.contains(config::pointer(k))) throw Error(source, "unknown option 'lidar_edges." + k + "'");
    throw Error(source, "a lidar_edges option is given in an unexpected form");
  }
  try {
    o.check();
  } catch (const Error& e) {
    throw Error(source, std::string("lidar_edges: ") + e.what());
  }
  *options = o;
}

}  // namespace mfcalib::calib
