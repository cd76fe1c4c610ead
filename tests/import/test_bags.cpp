// Bags written here (ROS 2 sqlite3 with CDR, ROS 1 through rosbag_storage) import into capture
// folders holding exactly the points, image and intrinsics the bag holds; `info` lists the topics.
#include <gtest/gtest.h>

#include <fstream>

#include "import/bag.hpp"
#include "import/bag_import.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "synthetic_rig.hpp"

using namespace mfcalib;
using namespace testbag;
namespace fs = std::filesystem;

namespace {

struct Fixture {
  fs::path dir = tempDir("bags");
  RigStreams s = syntheticStreams(dir, 1.0);
  Topics tp;
  fs::path ros2 = dir / "rig_ros2";
  fs::path ros1 = dir / "rig.bag";
  Fixture() {
    writeRos2(ros2, s);
#ifdef MFCALIB_HAVE_ROSBAG
    writeRos1(ros1, s, rosbag::compression::Uncompressed);
#endif
  }
};

const Fixture& fx() {
  static Fixture f;
  return f;
}

bag::ImportOptions topics(const std::string& lidar, const std::string& image) {
  bag::ImportOptions o;
  o.lidar_topic = lidar;
  o.image_topic = image;
  o.seconds = 5;
  return o;
}

// The capture holds the bag's points in bag order, its image and its camera, exactly.
void expectSameData(const fs::path& capture, const RigStreams& s, bool custom_msg) {
  const CaptureManifest m = readCaptureManifest(capture);
  EXPECT_EQ(m.lidar_model, "avia");
  const PointCloud c = readPointCloud(m.resolve(m.cloud));
  const PointCloud want = s.concatenated();
  ASSERT_EQ(c.size(), want.size());
  std::size_t i = 0;
  for (std::size_t k = 0; k < s.frames.size(); ++k)
    for (std::size_t j = 0; j < s.frames[k].size(); ++j, ++i) {
      ASSERT_EQ(c.points[i], want.points[i]) << "point " << i;
      ASSERT_EQ(c.intensity[i], want.intensity[i]) << "point " << i;
      ASSERT_EQ(c.field("channel")->values[i], s.frames[k].field("channel")->values[j]);
      ASSERT_EQ(c.field("tag")->values[i], j % 3 == 0 ? 16 : 0);
      if (custom_msg) {  // the point's time since the first frame's timebase, to the nanosecond
        const double t = 1e-9 * static_cast<double>(s.timebases_ns[k] - s.timebases_ns[0]) + s.frames[k].field("time")->values[j];
        ASSERT_NEAR(c.field("time")->values[i], t, 2e-9);
      }
    }
  EXPECT_EQ(custom_msg, c.field("time") != nullptr);
  const Image8 img = readImage8(m.resolve(m.image));
  EXPECT_EQ(img.width, s.image.width);
  EXPECT_EQ(img.channels, 3);
  EXPECT_EQ(img.data, s.image.data);
  const CameraModel cam = readCameraFile(m.resolve(m.camera)).camera;
  EXPECT_EQ(cam.width, s.camera.width);
  EXPECT_EQ(cam.fx, s.camera.fx);
  EXPECT_EQ(cam.fy, s.camera.fy);
  EXPECT_EQ(cam.cx, s.camera.cx);
  EXPECT_EQ(cam.cy, s.camera.cy);
  EXPECT_EQ(cam.model, s.camera.model);
  EXPECT_EQ(cam.distortion, s.camera.distortion);
  const Capture loaded = loadCapture(m);
  EXPECT_TRUE(loaded.warnings.empty()) << loaded.warnings.front();
}

void expectImports(const fs::path& bag, const std::string& name) {
  const auto& f = fx();
  const auto a = f.dir / (name + "_custom_raw");
  const auto r = bag::importBag(bag, a, topics(f.tp.custom, f.tp.image));
  EXPECT_EQ(r.lidar_messages, f.s.frames.size());
  EXPECT_NEAR(r.integration_s, 1.0, 1e-9);  // ten 0.1 s frames
  EXPECT_NE(r.lidar_model_reason.find("6 lines"), std::string::npos) << r.lidar_model_reason;
  expectSameData(a, f.s, true);
  const auto b = f.dir / (name + "_points_compressed");
  const auto r2 = bag::importBag(bag, b, topics(f.tp.points, f.tp.compressed));
  EXPECT_EQ(r2.image_file, "image.png");
  expectSameData(b, f.s, false);
  EXPECT_EQ(fileBytes(b / "image.png"), f.s.png) << "a CompressedImage's file is kept byte for byte";
}

}  // namespace

TEST(Bags, Ros2InfoListsTopicsTypesCountsAndDurations) {
  const auto bag = bag::openBag(fx().ros2);
  EXPECT_EQ(bag->format(), "ROS 2 bag (sqlite3, 1 file)");
  ASSERT_EQ(bag->topics().size(), 5u);
  const auto* lidar = bag->topic(fx().tp.custom);
  ASSERT_TRUE(lidar);
  EXPECT_EQ(lidar->type, "livox_ros_driver2/msg/CustomMsg");
  EXPECT_EQ(lidar->count, 10u);
  EXPECT_EQ(lidar->last_ns - lidar->first_ns, 900000000);
  EXPECT_EQ(bag->topic(fx().tp.info)->count, fx().s.image_times_ns.size());
  EXPECT_EQ(bag->startNs(), kT0);
  const std::string text = bag::formatBagInfo(*bag);
  EXPECT_NE(text.find("/livox/points"), std::string::npos) << text;
  EXPECT_NE(text.find("camera_info"), std::string::npos) << text;
  EXPECT_NE(bag::bagInfoJson(*bag).find("\"messages\": 10"), std::string::npos);
  EXPECT_TRUE(bag::looksLikeBag(fx().ros2));
  EXPECT_TRUE(bag::looksLikeBag(fx().ros2 / "rig_ros2_0.db3"));
}

TEST(Bags, Ros2ImportsTheBagsDataExactly) {
  expectImports(fx().ros2, "ros2");
  // A .db3 file alone (without its folder's metadata.yaml) reads the same.
  const auto r = bag::importBag(fx().ros2 / "rig_ros2_0.db3", fx().dir / "db3_only", topics(fx().tp.custom, fx().tp.image));
  EXPECT_EQ(r.points, fx().s.concatenated().size());
}

#ifdef MFCALIB_HAVE_ROSBAG
TEST(Bags, Ros1InfoListsTopicsTypesCountsAndDurations) {
  const auto bag = bag::openBag(fx().ros1);
  EXPECT_EQ(bag->format(), "ROS 1 bag v2.0 (uncompressed chunks)");
  ASSERT_EQ(bag->topics().size(), 5u);
  EXPECT_EQ(bag->topic(fx().tp.custom)->type, "livox_ros_driver/CustomMsg");
  EXPECT_EQ(bag->topic(fx().tp.points)->count, 10u);
  EXPECT_EQ(bag->topic(fx().tp.image)->last_ns - bag->topic(fx().tp.image)->first_ns, 1000000000);
}

TEST(Bags, Ros1ImportsTheBagsDataExactly) { expectImports(fx().ros1, "ros1"); }

TEST(Bags, Ros1CompressedChunksReadTheSame) {
  for (const auto& [c, name] : {std::pair{rosbag::compression::BZ2, "bz2"}, std::pair{rosbag::compression::LZ4, "lz4"}}) {
    const auto file = fx().dir / (std::string("rig_") + name + ".bag");
    writeRos1(file, fx().s, c);
    EXPECT_EQ(bag::openBag(file)->format(), std::string("ROS 1 bag v2.0 (") + name + " chunks)");
    const auto out = fx().dir / (std::string("ros1_") + name);
    bag::importBag(file, out, topics(fx().tp.custom, fx().tp.image));
    expectSameData(out, fx().s, true);
  }
}
#endif

TEST(Bags, TopicsDefaultToTheOnlyOneOfEachKind) {
  const auto& f = fx();
  // Two LiDAR topics and two image topics: the choice is the user's, and the message says how.
  try {
    bag::importBag(f.ros2, f.dir / "ambiguous", bag::ImportOptions{});
    FAIL() << "two LiDAR topics must not be chosen silently";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/livox/lidar, /livox/points"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--lidar-topic"), std::string::npos) << e.what();
    EXPECT_EQ(e.code(), ExitCode::kUsage);
  }
  // A bag with one of each: no flag needed; the CameraInfo beside the image is found.
  const auto one = f.dir / "one_each";
  Ros2Writer w(one);
  const int l = w.topic("/lidar", "livox_ros_driver2/msg/CustomMsg");
  const int i = w.topic("/cam/image", "sensor_msgs/msg/Image");
  const int c1 = w.topic("/cam/camera_info", "sensor_msgs/msg/CameraInfo");
  const int c2 = w.topic("/other/camera_info", "sensor_msgs/msg/CameraInfo");
  for (std::size_t k = 0; k < f.s.frames.size(); ++k)
    w.write(l, f.s.frame_times_ns[k], encodeCustomMsg(f.s.frames[k], f.s.frame_times_ns[k], f.s.timebases_ns[k], Wire::kCdr));
  w.write(i, kT0, encodeImage(f.s.image, kT0, Wire::kCdr, true));
  w.write(c1, kT0, encodeCameraInfo(f.s.camera, kT0, Wire::kCdr));
  CameraModel other = syntheticCamera(200, 100);
  w.write(c2, kT0, encodeCameraInfo(other, kT0, Wire::kCdr));
  w.close();
  const auto r = bag::importBag(one, f.dir / "one_each_capture", bag::ImportOptions{});
  EXPECT_EQ(r.lidar_topic, "/lidar");
  EXPECT_EQ(r.camera_info_topic, "/cam/camera_info");
  EXPECT_EQ(readImage8(f.dir / "one_each_capture" / "image.png").data, f.s.image.data) << "bgr8 is swapped to RGB";
  // A topic of the wrong kind is named as such.
  bag::ImportOptions o;
  o.lidar_topic = "/cam/image";
  try {
    bag::importBag(one, f.dir / "wrong", o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("topic /cam/image has type sensor_msgs/msg/Image, not LiDAR"), std::string::npos) << e.what();
  }
}

TEST(Bags, WindowStartAndLengthSelectTheFrames) {
  const auto& f = fx();
  bag::ImportOptions o = topics(f.tp.custom, f.tp.image);
  o.start_s = 0.35;  // frames are received at 0.1, 0.2, ... 1.0 s after the start
  o.seconds = 0.3;   // [0.35, 0.65): the frames received at 0.4, 0.5 and 0.6 s
  const auto out = f.dir / "window";
  const auto r = bag::importBag(f.ros2, out, o);
  EXPECT_EQ(r.lidar_messages, 3u);
  EXPECT_EQ(r.points, f.s.frames[3].size() + f.s.frames[4].size() + f.s.frames[5].size());
  EXPECT_NEAR(r.integration_s, 0.3, 1e-9);
  EXPECT_NEAR(r.image_time_s, 0.5, 1e-9) << "the frame nearest the window's middle";
  const PointCloud c = readPointCloud(out / "cloud.pcd");
  EXPECT_EQ(c.points.front(), f.s.frames[3].points.front());
  EXPECT_NEAR(*readCaptureManifest(out).integration_time_s, 0.3, 1e-9);
  o.start_s = 30;
  EXPECT_THROW(bag::importBag(f.ros2, f.dir / "empty_window", o), Error);
}

TEST(Bags, MeanImageOfAStaticCameraAndRefusalOfAMovingOne) {
  const auto& f = fx();
  bag::ImportOptions o = topics(f.tp.custom, f.tp.compressed);
  o.image = bag::ImportOptions::ImageChoice::kMean;
  const auto r = bag::importBag(f.ros2, f.dir / "mean", o);
  EXPECT_EQ(r.images_averaged, static_cast<int>(f.s.image_times_ns.size()));  // every frame: the window is [0, 5 s)
  EXPECT_LT(r.max_image_shift_px, 0.01);
  EXPECT_EQ(readImage8(f.dir / "mean" / "image.png").data, f.s.image.data) << "the mean of equal frames is the frame";

  // Frame 5 is the same texture seen 3 px to the right: the camera moved.
  const auto moved = f.dir / "moved";
  Ros2Writer w(moved);
  const int l = w.topic("/lidar", "livox_ros_driver2/msg/CustomMsg");
  const int i = w.topic("/image", "sensor_msgs/msg/Image");
  const int c = w.topic("/camera_info", "sensor_msgs/msg/CameraInfo");
  for (std::size_t k = 0; k < f.s.frames.size(); ++k) {
    const std::int64_t t = f.s.frame_times_ns[k];
    w.write(l, t, encodeCustomMsg(f.s.frames[k], t, f.s.timebases_ns[k], Wire::kCdr));
    w.write(i, t, encodeImage(texturedImage(96, 72, k == 5 ? 3 : 0), t, Wire::kCdr, false));
    w.write(c, t, encodeCameraInfo(f.s.camera, t, Wire::kCdr));
  }
  w.close();
  bag::ImportOptions m;
  m.image = bag::ImportOptions::ImageChoice::kMean;
  try {
    bag::importBag(moved, f.dir / "moved_capture", m);
    FAIL() << "a moving camera must not be averaged";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the camera moved"), std::string::npos) << e.what();
    EXPECT_FALSE(fs::exists(f.dir / "moved_capture" / "capture.yaml"));
  }
  m.image = bag::ImportOptions::ImageChoice::kNearest;  // one frame is fine
  EXPECT_NO_THROW(bag::importBag(moved, f.dir / "moved_capture", m));
}

TEST(Bags, LidarModelIsGuessedOrGiven) {
  const auto& f = fx();
  bag::ImportOptions o = topics(f.tp.custom, f.tp.image);
  o.lidar_model = "horizon";
  EXPECT_EQ(bag::importBag(f.ros2, f.dir / "given", o).lidar_model, "horizon");
  EXPECT_EQ(readCaptureManifest(f.dir / "given").lidar_model, "horizon");
  o.lidar_model = "none";
  EXPECT_EQ(bag::importBag(f.ros2, f.dir / "none", o).lidar_model, "");
  o.lidar_model = "nonesuch";
  EXPECT_THROW(bag::importBag(f.ros2, f.dir / "bad_model", o), Error);
}

TEST(Bags, TheCaptureFolderIsWrittenWholeAndOnlyOverACapture) {
  const auto& f = fx();
  // A folder of someone else's files is refused by name and left as it was.
  const fs::path other = f.dir / "someone_elses";
  fs::create_directories(other);
  { std::ofstream(other / "notes.txt") << "keep me\n"; }
  try {
    bag::importBag(f.ros2, other, topics(f.tp.custom, f.tp.image));
    ADD_FAILURE() << "an import over a folder of other files was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(other.filename().string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(other / "notes.txt"));
  EXPECT_FALSE(fs::exists(other / "capture.yaml"));

  // An earlier import is replaced as a whole: a file it held that the new one does not write is gone,
  // and the new folder holds exactly the new import's files.
  const fs::path out = f.dir / "replaced";
  bag::importBag(f.ros2, out, topics(f.tp.custom, f.tp.image));
  { std::ofstream(out / "stale.txt") << "from an earlier run\n"; }
  const auto r = bag::importBag(f.ros2, out, topics(f.tp.points, f.tp.compressed));
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_EQ(readCaptureManifest(out).image.string(), r.image_file);
  for (const auto& e : fs::directory_iterator(f.dir))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << "temporary left: " << e.path();
}
