// Rings of a KITTI .bin capture from its firing order (kitti_rings.hpp).
#include "capture/kitti_rings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mfcalib/core/firing_order.hpp"

namespace mfcalib::detail {

void addRingsFromFiringOrder(Capture& c, const std::filesystem::path& cloud_file, const CaptureLoadOptions& options) {
  if (c.cloud_format != "kitti bin" || c.cloud.field("ring")) return;
  if (options.cloud_fields &&
      std::find(options.cloud_fields->begin(), options.cloud_fields->end(), "ring") == options.cloud_fields->end())
    return;
  const FiringOrderOptions o;
  const FiringOrderRings r = ringsFromFiringOrder(c.cloud, o);
  const std::string file = cloud_file.filename().string();
  if (!r.ok) {
    c.warnings.push_back(file + ": the points are not in the firing order of a spinning LiDAR laser by laser (" +
                         r.problem + "), so no ring field was derived; the calibrator estimates the rings from "
                         "elevation bands, which an HDL-64's overlapping lasers defeat at short range");
    return;
  }
  PointField& f = c.cloud.addField("ring", FieldType::kU16);
  for (std::size_t i = 0; i < r.ring.size(); ++i) f.values[i] = r.ring[i];
  const double seam = std::fabs(r.seam_azimuth_deg) < 0.005 ? 0.0 : r.seam_azimuth_deg;  // no "-0.00"
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "%s: ring field derived from the firing order: %d lasers one after the other, each sweeping "
                "%s from azimuth %.2f deg (%.1f%% of the points beyond %.0f m within %.2f deg of their laser's cone)",
                file.c_str(), r.rings, r.counter_clockwise ? "counter-clockwise" : "clockwise", seam,
                100.0 * r.consistent_fraction, o.far_range_m, o.elevation_tolerance_deg);
  c.notes.push_back(buf);
}

}  // namespace mfcalib::detail
