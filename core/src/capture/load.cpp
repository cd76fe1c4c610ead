// loadCapture(): read every file of a capture and cross-check them. What would give a silent wrong
// answer later (an image size that disagrees with the intrinsics, an inverted extrinsic) is said
// here, in plain words, before anything is calibrated.
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "capture/kitti_rings.hpp"
#include "io/file_format_util.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib {

namespace fs = std::filesystem;

namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

std::string point(double x, double y) { return "(" + fixed(x, 1) + ", " + fixed(y, 1) + ")"; }

// The image settles the size; the message says which of the two the principal point believes.
void reconcileImageSize(Capture& c, const fs::path& camera_file) {
  CameraModel& cam = c.camera.camera;
  const int W = c.image_width, H = c.image_height;
  if (!c.camera.size_known) {
    c.notes.push_back(camera_file.filename().string() + " does not state the image size; using the image's " + size(W, H));
  } else if (cam.width != W || cam.height != H) {
    std::string msg = "image is " + size(W, H) + " but the intrinsics say " + size(cam.width, cam.height) +
                      "; using the image size";
    // Pixel (0,0) is the centre of the top-left pixel, so the image centre is ((W-1)/2, (H-1)/2).
    const double ax = (W - 1) / 2.0, ay = (H - 1) / 2.0;
    const double sx = (cam.width - 1) / 2.0, sy = (cam.height - 1) / 2.0;
    const double d_actual = std::hypot(cam.cx - ax, cam.cy - ay), d_stated = std::hypot(cam.cx - sx, cam.cy - sy);
    const double scale_x = static_cast<double>(W) / cam.width, scale_y = static_cast<double>(H) / cam.height;
    if (std::fabs(scale_x - scale_y) < 1e-9) {
      msg += ". The image is the stated size scaled by " + fixed(scale_x, 3) +
             ": fx, fy, cx, cy would have to be scaled by the same factor, which this tool does not do for you";
    } else if (d_actual <= d_stated) {
      msg += ". The stated principal point " + point(cam.cx, cam.cy) + " fits the real image (its centre is " +
             point(ax, ay) + "), so the size in " + camera_file.filename().string() + " is most likely a typo";
    } else {
      msg += ". But the stated principal point " + point(cam.cx, cam.cy) + " fits the stated size (centre " +
             point(sx, sy) + ") better than the real image (centre " + point(ax, ay) +
             "): the image may have been cropped or resized after calibration; check the intrinsics";
    }
    c.warnings.push_back(msg);
  }
  cam.width = W;
  cam.height = H;
  try {
    cam.check();
  } catch (const Error& e) {
    throw Error(camera_file, e.what());
  }
  if (cam.cx < 0 || cam.cx > W - 1 || cam.cy < 0 || cam.cy > H - 1)
    c.warnings.push_back("the principal point " + point(cam.cx, cam.cy) + " lies outside the " + size(W, H) +
                         " image: the intrinsics probably belong to another camera or resolution");
}

// A count, so the sum is the same however the blocks fall on threads.
std::size_t pointsInImage(const PointCloud& cloud, const CameraModel& cam, const Isometry3d& T_camera_lidar) {
  const auto& pts = cloud.points;
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, pts.size(), 1 << 16), std::size_t{0},
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
        for (std::size_t i = r.begin(); i != r.end(); ++i)
          if (cam.inValidRegion(T_camera_lidar * pts[i].cast<double>())) ++n;
        return n;
      },
      std::plus<>());
}

std::string percent(std::size_t part, std::size_t whole) {
  return whole == 0 ? "0%" : fixed(100.0 * static_cast<double>(part) / static_cast<double>(whole), 1) + "%";
}

std::string difference(const Isometry3d& a, const Isometry3d& b) {
  return fixed(detail::rotationAngleBetween(a.linear(), b.linear()) * 180.0 / M_PI, 3) + " deg and " +
         fixed((a.translation() - b.translation()).norm(), 4) + " m";
}

void checkExtrinsics(Capture& c, bool have_cloud) {
  const CameraModel& cam = c.camera.camera;
  for (ExtrinsicView& v : c.extrinsic_views) {
    if (!have_cloud) continue;
    v.points_in_image = pointsInImage(c.cloud, cam, v.extrinsic.T_camera_lidar);
    // A correct LiDAR-camera extrinsic puts a good share of a cloud in front of the camera; under 1%
    // almost always means a wrong direction or frame.
    if (v.points_in_image * 100 >= c.cloud.size()) continue;
    std::string msg = "with the " + v.source + " extrinsic only " + std::to_string(v.points_in_image) + " of " +
                      std::to_string(c.cloud.size()) + " points (" + percent(v.points_in_image, c.cloud.size()) +
                      ") land in the image";
    const std::size_t inverse = pointsInImage(c.cloud, cam, v.extrinsic.T_camera_lidar.inverse());
    if (inverse > 5 * v.points_in_image && inverse * 100 >= c.cloud.size())
      msg += "; its inverse puts " + percent(inverse, c.cloud.size()) + " there: " + v.file.filename().string() +
             " may hold T_lidar_camera instead of T_camera_lidar";
    c.warnings.push_back(msg);
  }
  for (std::size_t i = 0; i < c.extrinsic_views.size(); ++i)
    for (std::size_t j = i + 1; j < c.extrinsic_views.size(); ++j)
      c.notes.push_back("the " + c.extrinsic_views[j].source + " extrinsic is " +
                        difference(c.extrinsic_views[i].extrinsic.T_camera_lidar,
                                   c.extrinsic_views[j].extrinsic.T_camera_lidar) +
                        " from the " + c.extrinsic_views[i].source + " one");
}

void describeLidar(Capture& c) {
  const CaptureManifest& m = c.manifest;
  if (m.lidar_model.empty()) {
    c.notes.push_back("no LiDAR model named: the beam correction will need one, or the beam divergence");
  } else if (m.lidar_model == "custom") {
    if (!m.custom_beam) throw Error(m.dir / "capture.yaml", "lidar_model is custom but no beam is given");
    c.lidar_description = "custom beam, divergence " + detail::formatNumber(m.custom_beam->divergence_vertical_deg) +
                          " x " + detail::formatNumber(m.custom_beam->divergence_horizontal_deg) + " deg";
  } else {
    try {
      c.lidar_description = lidarModel(m.lidar_model).description;
    } catch (const Error& e) {
      throw Error(m.dir.empty() ? fs::path("lidar_model") : m.dir / "capture.yaml", e.what());
    }
  }
}

}  // namespace

Capture loadCapture(const CaptureManifest& manifest, const CaptureLoadOptions& options) {
  options.check();
  Capture c;
  c.manifest = manifest;
  for (const auto& k : manifest.unknown_keys)
    c.warnings.push_back("capture.yaml: unknown key '" + k + "' ignored (a typo?)");
  describeLidar(c);

  if (options.load_cloud) {
    PointCloudReadReport report;
    const fs::path cloud_file = manifest.resolve(manifest.cloud);
    PointCloudReadOptions read_options;
    read_options.fields = options.cloud_fields;
    c.cloud = readPointCloud(cloud_file, read_options, &report);
    c.points_in_file = report.points_in_file;
    c.dropped_non_finite = report.dropped_non_finite;
    c.cloud_format = report.format;
    c.cloud_fields = report.field_names;
    const std::size_t bad_xyz = c.dropped_non_finite - report.dropped_non_finite_intensity;
    const std::size_t bad_intensity = report.dropped_non_finite_intensity;
    if (c.cloud.empty()) {
      std::string why;
      if (c.points_in_file == 0) why = " (the file declares 0 points)";
      else if (bad_intensity == 0) why = ": the coordinates of all " + std::to_string(bad_xyz) + " are NaN or infinite";
      else if (bad_xyz == 0) why = ": all " + std::to_string(bad_intensity) + " have finite coordinates but a NaN or infinite intensity";
      else why = ": " + std::to_string(bad_xyz) + " have NaN or infinite coordinates, " + std::to_string(bad_intensity) +
                 " a NaN or infinite intensity";
      throw Error(cloud_file, "the cloud holds no valid points" + why);
    }
    detail::addRingsFromFiringOrder(c, cloud_file, options);
    if (bad_xyz > 0)
      c.warnings.push_back("dropped " + std::to_string(bad_xyz) + " of " + std::to_string(c.points_in_file) +
                           " points whose coordinates are NaN or infinite (no return)");
    if (bad_intensity > 0)
      c.warnings.push_back("dropped " + std::to_string(bad_intensity) + " of " + std::to_string(c.points_in_file) +
                           " points whose intensity is NaN or infinite (their coordinates are finite)");
    if (!c.cloud.hasIntensity())
      c.warnings.push_back("the cloud has no intensity field: only depth edges can be used, not intensity edges "
                           "(road paint, signs)");
  }

  const fs::path camera_file = manifest.resolve(manifest.camera);
  c.camera = readCameraFile(camera_file);
  if (c.camera.size_known) {
    c.camera_stated_width = c.camera.camera.width;
    c.camera_stated_height = c.camera.camera.height;
  }
  if (manifest.image.empty()) {
    c.warnings.push_back("the capture has no image: it can be inspected and used for LiDAR studies, not calibrated");
    if (!c.camera.size_known)
      throw Error(camera_file, "states no image size and the capture has no image to take it from");
  } else {
    const fs::path image_file = manifest.resolve(manifest.image);
    const ImageInfo info = readImageInfo(image_file);
    if (options.decode_image) (void)readImage8(image_file);
    c.image_width = info.width;
    c.image_height = info.height;
    c.image_channels = info.channels;
    c.image_bits = info.bits_per_channel;
    c.image_format = info.format;
    if (info.bits_per_channel > 8)
      c.notes.push_back("the image has " + std::to_string(info.bits_per_channel) +
                        " bits per channel; edges are found on an 8-bit copy");
    reconcileImageSize(c, camera_file);
  }

  if (manifest.initial_extrinsic) {
    const fs::path f = manifest.resolve(*manifest.initial_extrinsic);
    c.initial = readExtrinsicFile(f);
    c.extrinsic_views.push_back({"initial", f, *c.initial, 0});
  }
  if (manifest.ground_truth) {
    const fs::path f = manifest.resolve(*manifest.ground_truth);
    c.ground_truth = readExtrinsicFile(f);
    c.extrinsic_views.push_back({"ground truth", f, *c.ground_truth, 0});
  }
  if (c.camera.T_camera_lidar) {
    Extrinsic e;
    e.T_camera_lidar = *c.camera.T_camera_lidar;
    e.format = c.camera.format;
    c.extrinsic_views.push_back({"camera file", camera_file, e, 0});
  }
  checkExtrinsics(c, options.load_cloud);
  return c;
}

}  // namespace mfcalib
