// Calibration pictures (see overlay.hpp). OpenCV draws; core writes (atomically).
#include "mfcalib/calib/io/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_group.h>

#include <array>
#include <functional>
#include <limits>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/huge_pages.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib::calib {

std::array<std::uint8_t, 3> edgeTypeColour(EdgeType t) {
  switch (t) {
    case EdgeType::kDepthContinuous: return {40, 120, 255};
    case EdgeType::kDepthDiscontinuous: return {255, 40, 40};
    case EdgeType::kIntensity: return {40, 230, 60};
  }
  return {255, 255, 255};
}

namespace {

// RGB copy of the image at `brightness` so coloured marks stand out.
cv::Mat darkenedRgb(const Image8& image, double brightness) {
  if (image.data.empty()) throw Error("overlay: empty image");
  cv::Mat out;
  if (image.channels == 1) {
    cv::Mat g(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data.data()));
    cv::cvtColor(g, out, cv::COLOR_GRAY2RGB);
  } else if (image.channels == 3) {
    out = cv::Mat(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data())).clone();
  } else if (image.channels == 4) {
    cv::Mat c(image.height, image.width, CV_8UC4, const_cast<std::uint8_t*>(image.data.data()));
    cv::cvtColor(c, out, cv::COLOR_RGBA2RGB);
  } else {
    throw Error("overlay: images must have 1, 3 or 4 channels");
  }
  out.convertTo(out, CV_8UC3, brightness);
  return out;
}

Image8 toImage(const cv::Mat& m) {
  Image8 im;
  im.width = m.cols;
  im.height = m.rows;
  im.channels = 3;
  im.data.assign(m.data, m.data + static_cast<std::size_t>(m.cols) * m.rows * 3);
  return im;
}

bool projectInto(const CameraModel& cam, const Isometry3d& T, const Eigen::Vector3d& P, cv::Point* px) {
  const Eigen::Vector3d Pc = T * P;
  if (!cam.inValidRegion(Pc)) return false;
  const Eigen::Vector2d uv = cam.project(Pc);
  *px = cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  return true;
}

cv::Scalar rgb(const std::array<std::uint8_t, 3>& c) { return cv::Scalar(c[0], c[1], c[2]); }

// The points in the camera's valid region, in cloud order, with their colour as colourFromImage
// gives it (grey where they project outside the image). Counted per fixed block, then filled:
// no per-point array of the whole cloud, the same lists for any thread count.
void seenColours(const PointCloud& cloud, const Image8& image, const CameraModel& cam, const Isometry3d& T,
                 std::vector<std::uint32_t>* seen, std::vector<std::array<std::uint8_t, 3>>* rgb) {
  constexpr std::size_t kBlock = 1 << 16;
  const std::size_t n = cloud.size(), blocks = (n + kBlock - 1) / kBlock;
  if (n > std::numeric_limits<std::uint32_t>::max()) throw Error("colored_cloud.ply", "more than 4e9 points are not supported");
  auto inView = [&](std::size_t i, Eigen::Vector3d* Pc) {
    *Pc = T * cloud.points[i].cast<double>();
    return Pc->allFinite() && cam.inValidRegion(*Pc);
  };
  std::vector<std::size_t> start(blocks + 1, 0);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    Eigen::Vector3d Pc;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) start[b + 1] += inView(i, &Pc) ? 1 : 0;
  });
  for (std::size_t b = 0; b < blocks; ++b) start[b + 1] += start[b];
  reserveHugePages(*seen, start[blocks]);
  reserveHugePages(*rgb, start[blocks]);
  seen->resize(start[blocks]);
  rgb->resize(start[blocks]);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    std::size_t k = start[b];
    Eigen::Vector3d Pc;
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
      if (!inView(i, &Pc)) continue;
      std::array<std::uint8_t, 3> c = {90, 90, 90};
      const Eigen::Vector2d uv = cam.project(Pc);
      const long x = std::lround(uv.x()), y = std::lround(uv.y());
      if (x >= 0 && y >= 0 && x < image.width && y < image.height)
        for (int ch = 0; ch < 3; ++ch)
          c[static_cast<std::size_t>(ch)] = image.at(static_cast<int>(x), static_cast<int>(y), image.channels >= 3 ? ch : 0);
      (*seen)[k] = static_cast<std::uint32_t>(i);
      (*rgb)[k] = c;
      ++k;
    }
  });
}

}  // namespace

Image8 drawEdgeOverlay(const Image8& image, const std::vector<MatchPoint>& points, const CameraModel& cam,
                       const Isometry3d& T) {
  cv::Mat out = darkenedRgb(image, 0.6);
  for (const auto& p : points) {
    cv::Point px;
    if (projectInto(cam, T, p.P, &px)) cv::circle(out, px, 1, rgb(edgeTypeColour(p.type)), cv::FILLED);
  }
  return toImage(out);
}

Image8 drawDepthOverlay(const Image8& image, const PointCloud& cloud, const CameraModel& cam, const Isometry3d& T,
                        std::size_t max_points) {
  cv::Mat out = darkenedRgb(image, 0.6);
  // Hue by log depth from 1 m (red) to 50 m (blue): near structure is what a person checks first.
  // One colour per hue step, converted once (a 1x1 conversion per point cost seconds on 7 M points).
  std::array<cv::Vec3b, 121> lut;
  for (int h = 0; h <= 120; ++h) {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h, 255, 255)), c;
    cv::cvtColor(hsv, c, cv::COLOR_HSV2RGB);
    lut[static_cast<std::size_t>(h)] = c.at<cv::Vec3b>(0, 0);
  }
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / std::max<std::size_t>(1, max_points));
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    const Eigen::Vector3d P = cloud.points[i].cast<double>();
    cv::Point px;
    if (!P.allFinite() || !projectInto(cam, T, P, &px)) continue;
    const double z = (T * P).z();
    const double f = std::clamp(std::log(std::max(z, 1.0)) / std::log(50.0), 0.0, 1.0);
    if (px.x < 0 || px.y < 0 || px.x >= out.cols || px.y >= out.rows) continue;
    out.at<cv::Vec3b>(px.y, px.x) = lut[static_cast<std::size_t>(f * 120)];
  }
  return toImage(out);
}

Image8 drawMatches(const ImageEdges& edges, const std::vector<MatchPoint>& points, const MatchResult& matches,
                   const CameraModel& cam, const Isometry3d& T) {
  cv::Mat out(edges.height, edges.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (const auto& p : edges.pixels) {
    const int x = std::clamp(static_cast<int>(std::lround(p.x())), 0, out.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(p.y())), 0, out.rows - 1);
    out.at<cv::Vec3b>(y, x) = cv::Vec3b(200, 200, 200);
  }
  for (const auto& p : points) {
    cv::Point px;
    if (projectInto(cam, T, p.P, &px) && px.x >= 0 && px.y >= 0 && px.x < out.cols && px.y < out.rows)
      out.at<cv::Vec3b>(px.y, px.x) = cv::Vec3b(255, 140, 0);
  }
  for (const auto& m : matches.matches) {
    cv::Point px;
    if (!projectInto(cam, T, points[static_cast<std::size_t>(m.point)].P, &px)) continue;
    // The foot of the perpendicular on the fitted line: what the residual measures.
    const Eigen::Vector2d uv(px.x, px.y);
    const Eigen::Vector2d foot = uv - m.n * m.n.dot(uv - m.q);
    cv::line(out, px, cv::Point(static_cast<int>(std::lround(foot.x())), static_cast<int>(std::lround(foot.y()))),
             cv::Scalar(255, 230, 0), 1);
  }
  return toImage(out);
}

std::vector<std::array<std::uint8_t, 3>> colourFromImage(const PointCloud& cloud, const Image8& image, const CameraModel& cam,
                                                         const Isometry3d& T, std::size_t* visible) {
  std::vector<std::array<std::uint8_t, 3>> rgb(cloud.size(), {90, 90, 90});
  // Per point, independent: parallel, and the same result for any thread count.
  const std::size_t n = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, cloud.size(), 1 << 16), std::size_t{0},
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const Eigen::Vector3d Pc = T * cloud.points[i].cast<double>();
          if (!Pc.allFinite() || !cam.inValidRegion(Pc)) continue;
          const Eigen::Vector2d uv = cam.project(Pc);
          const long x = std::lround(uv.x()), y = std::lround(uv.y());
          if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
          ++acc;
          for (int c = 0; c < 3; ++c)
            rgb[i][static_cast<std::size_t>(c)] = image.at(static_cast<int>(x), static_cast<int>(y), image.channels >= 3 ? c : 0);
        }
        return acc;
      },
      std::plus<>());
  if (visible) *visible = n;
  return rgb;
}

std::vector<std::filesystem::path> writePictures(const std::filesystem::path& dir, const std::string& prefix,
                                                 const Image8& image, const CalibrationView& view,
                                                 const ViewDiagnostics& diag, const PointCloud* cloud,
                                                 const Isometry3d& T_initial, const Isometry3d& T_final) {
  // The files are independent: drawn and written concurrently (most of their time is zlib and the
  // cloud's projection). zlib at level 1: files about 5 % larger than at the default, written
  // several times faster; they are pictures for a person, not data.
  constexpr int kPngLevel = 1;
  std::vector<std::filesystem::path> written;
  for (const char* name : {"overlay_edges_initial.png", "overlay_edges_final.png", "overlay_depth_initial.png",
                           "overlay_depth_final.png", "matches.png", "lidar_edges.pcd", "colored_cloud.ply"}) {
    const std::string n = name;
    if (!cloud && (n.rfind("overlay_depth", 0) == 0 || n == "colored_cloud.ply")) continue;
    written.push_back(dir / (prefix + n));
  }
  auto path = [&](const char* name) { return dir / (prefix + name); };
  tbb::task_group tasks;
  tasks.run([&] { writeImage8(path("overlay_edges_initial.png"), drawEdgeOverlay(image, diag.points, view.camera, T_initial), kPngLevel); });
  tasks.run([&] { writeImage8(path("overlay_edges_final.png"), drawEdgeOverlay(image, diag.points, view.camera, T_final), kPngLevel); });
  if (cloud) {
    tasks.run([&] { writeImage8(path("overlay_depth_initial.png"), drawDepthOverlay(image, *cloud, view.camera, T_initial), kPngLevel); });
    tasks.run([&] { writeImage8(path("overlay_depth_final.png"), drawDepthOverlay(image, *cloud, view.camera, T_final), kPngLevel); });
  }
  tasks.run([&] {
    writeImage8(path("matches.png"), drawMatches(view.image_edges, diag.points, diag.matches, view.camera, T_final), kPngLevel);
  });
  tasks.run([&] {
    // The LiDAR edge points as matched (bias-corrected, LiDAR frame), for checks outside the
    // calibrator: projected with any extrinsic, they can be compared with the image (docs/real-data.md).
    PointCloud edges;
    PointField type;
    type.name = "edge_type";  // 0 depth-continuous, 1 depth-discontinuous, 2 intensity
    type.type = FieldType::kU8;
    for (const MatchPoint& p : diag.points) {
      edges.points.push_back(p.P.cast<float>());
      type.values.push_back(static_cast<double>(static_cast<int>(p.type)));
    }
    edges.fields.push_back(std::move(type));
    writePcd(path("lidar_edges.pcd"), edges, PcdEncoding::kAscii);
  });
  if (cloud) {
    tasks.run([&] {
      // Only the points the camera sees: the rest would all be grey, and the file 10x larger.
      std::vector<std::uint32_t> seen;  // 32-bit: 22 MB less than 64-bit rows for 5.5 M seen points
      std::vector<std::array<std::uint8_t, 3>> seen_rgb;
      seenColours(*cloud, image, view.camera, T_final, &seen, &seen_rgb);
      writePlyRows(path("colored_cloud.ply"), *cloud, seen, seen_rgb);
    });
  }
  tasks.wait();
  return written;
}

}  // namespace mfcalib::calib
