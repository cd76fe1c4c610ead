// mfcalib import: a ROS 1 or ROS 2 bag -> a capture folder. Thin: flags -> ImportOptions -> importBag().
#include <iostream>
#include <memory>

#include "command.hpp"
#include "mfcalib/core/error.hpp"

#ifdef MFCALIB_HAVE_IMPORT
#include "import/bag_import.hpp"

namespace {

struct ImportFlags {
  std::string bag, output, image = "nearest";
  mfcalib::bag::ImportOptions options;
};

mfcalib::cli::RunFn setupImport(CLI::App& sub, const mfcalib::cli::CommonFlags& common) {
  auto f = std::make_shared<ImportFlags>();
  auto& o = f->options;
  sub.add_option("bag", f->bag, "ROS 1 .bag, ROS 2 .db3, or a ROS 2 bag folder (metadata.yaml)")->required();
  sub.add_option("-o,--output", f->output, "Capture folder to write")->required();
  sub.add_option("--lidar-topic", o.lidar_topic, "PointCloud2 or Livox CustomMsg topic (default: the only one)");
  sub.add_option("--image-topic", o.image_topic, "Image or CompressedImage topic (default: the only one)");
  sub.add_option("--camera-info-topic", o.camera_info_topic, "CameraInfo topic (default: the only one, or the image's)");
  sub.add_option("--seconds", o.seconds, "LiDAR accumulated, seconds")->capture_default_str();
  sub.add_option("--start", o.start_s, "Window start, seconds after the bag's first message")->capture_default_str();
  sub.add_option("--image", f->image, "nearest: the frame nearest the window's middle; mean: the mean of the window's frames")
      ->check(CLI::IsMember({"nearest", "mean"}))
      ->capture_default_str();
  sub.add_option("--max-image-shift", o.max_image_shift_px, "--image mean: largest shift of a frame, pixels")->capture_default_str();
  sub.add_option("--lidar-model", o.lidar_model, "LiDAR model of the table (default: guessed from the cloud; none: leave out)");
  const mfcalib::cli::CommonFlags* c = &common;
  return [f, c]() {
    using namespace mfcalib::bag;
    f->options.image = f->image == "mean" ? ImportOptions::ImageChoice::kMean : ImportOptions::ImageChoice::kNearest;
    const ImportResult r = importBag(f->bag, f->output, f->options);
    for (const auto& w : r.warnings) std::cerr << "mfcalib: warning: " << f->bag << ": " << w << "\n";
    if (!c->quiet) {
      std::cout << "LiDAR   " << r.lidar_topic << " (" << r.lidar_type << "): " << r.lidar_messages << " messages, "
                << r.points << " points over " << r.integration_s << " s";
      if (r.dropped_points) std::cout << " (" << r.dropped_points << " empty or non-finite dropped)";
      std::cout << "\nmodel   " << (r.lidar_model.empty() ? "none" : r.lidar_model) << ": " << r.lidar_model_reason << "\n";
      std::cout << "image   " << r.image_topic << " (" << r.image_type << ", " << r.image_encoding << ") at " << r.image_time_s
                << " s" << (r.images_averaged > 1 ? ", mean of " + std::to_string(r.images_averaged) + " frames" : "") << "\n";
      std::cout << "camera  " << r.camera_info_topic << "\n";
    }
    std::cout << "wrote " << (r.capture_dir / "capture.yaml").string() << "\n";
    return 0;
  };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("import", "Make a capture folder from a ROS 1 or ROS 2 bag", 15, setupImport);
#endif
