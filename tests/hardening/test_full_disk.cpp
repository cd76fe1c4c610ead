// A full disk, imitated with RLIMIT_FSIZE (a write beyond the limit fails with EFBIG, SIGXFSZ
// ignored): no writer may rename what it failed to write to its final name (libpng did not report
// its failed writes: 0-byte and truncated PNGs were renamed into place), and a tool that cannot
// write its output says so in one line naming the file, leaves no output and keeps an earlier one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <random>

#include "cli_run.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

/// Runs write() in a child process limited to `max_file_bytes` per file; returns what it threw
/// ("" when it did not throw, "crash" when the child died), through a pipe (no file can be written).
std::string writeInChild(std::size_t max_file_bytes, const std::function<void()>& write) {
  int fds[2];
  if (::pipe(fds) != 0) return "no pipe";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit r{max_file_bytes, max_file_bytes};
    ::setrlimit(RLIMIT_FSIZE, &r);
    std::string what;
    try {
      write();
    } catch (const std::exception& e) {
      what = e.what();
    }
    (void)!::write(fds[1], what.data(), std::min<std::size_t>(what.size(), 4000));
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string what;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof(buf))) > 0;) what.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? what : "crash";
}

Image8 noise(int w, int h, int channels) {
  Image8 im{w, h, channels, std::vector<std::uint8_t>(static_cast<size_t>(w) * h * channels)};
  std::mt19937 rng(7);
  for (auto& v : im.data) v = static_cast<std::uint8_t>(rng() & 0xFF);  // incompressible: the PNG is large
  return im;
}

}  // namespace

TEST(FullDisk, EveryWriterRefusesAndLeavesNoFileUnderTheFinalName) {
  const fs::path dir = test::freshTempDir("full_disk_writers");
  const Image8 image = noise(256, 256, 3);  // about 200 KB as PNG
  ImageF depth{256, 256, 1, std::vector<float>(256 * 256)};
  for (std::size_t i = 0; i < depth.data.size(); ++i) depth.data[i] = static_cast<float>(std::sin(0.37 * i) * 100.0);
  PointCloud cloud;
  for (int i = 0; i < 20000; ++i) cloud.points.emplace_back(0.001f * i, std::sin(0.1f * i), 1.0f);
  const std::vector<std::pair<std::string, std::function<void(const fs::path&)>>> writers = {
      {"image.png", [&](const fs::path& f) { writeImage8(f, image); }},
      {"image.tif", [&](const fs::path& f) { writeImage8(f, image); }},
      {"depth.exr", [&](const fs::path& f) { writeImageF(f, depth); }},
      {"cloud.pcd", [&](const fs::path& f) { writePcd(f, cloud); }},
      {"cloud.ply", [&](const fs::path& f) { writePly(f, cloud); }},
      {"notes.txt", [&](const fs::path& f) { writeTextAtomic(f, std::string(100000, 'x')); }}};
  for (const std::size_t limit : {std::size_t{0}, std::size_t{4096}, std::size_t{60000}}) {
    for (const auto& [name, write] : writers) {
      SCOPED_TRACE(name + " with files limited to " + std::to_string(limit) + " bytes");
      const fs::path file = dir / name;
      fs::remove(file);
      const std::string what = writeInChild(limit, [&] { write(file); });
      EXPECT_NE(what, "crash");
      EXPECT_NE(what.find(file.string()), std::string::npos) << "no error naming the file: '" << what << "'";
      EXPECT_FALSE(fs::exists(file)) << "a failed write was renamed to its final name";
      for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().rfind(".tmp-", 0), std::string::npos) << e.path();
    }
  }
  fs::remove_all(dir);
}

TEST(FullDisk, SimulateAndCalibrateSayWhatTheyCouldNotWriteAndLeaveNoOutput) {
  const fs::path work = test::freshTempDir("full_disk_cli");
  const fs::path scene = fs::path(MFCALIB_SOURCE_DIR) / "scenes/office.glb";
  const fs::path capture = fs::path(MFCALIB_SOURCE_DIR) / "tests/hardening/hostile/base";
  // A capture of the base files (the calibrator stops early, not converged, and writes its result).
  fs::create_directories(work / "cap");
  writeTextAtomic(work / "cap/capture.yaml", "format: mfcalib-capture/1\nlidar_model: avia\ncloud: " +
                                                 (capture / "cloud.pcd").string() + "\nimage: " +
                                                 (capture / "image.png").string() + "\ncamera: " +
                                                 (capture / "camera.yaml").string() + "\ninitial_extrinsic: " +
                                                 (capture / "initial.txt").string() + "\n");
  const fs::path earlier = work / "result";
  ASSERT_EQ(test::runMfcalib({"calibrate", (work / "cap").string(), "-o", earlier.string(), "-q"}, work / "first").code, 3);
  const std::string earlier_json = readText(earlier / "result.json");

  test::RunLimits full;
  full.file_size_bytes = 4096;  // result.json, the pictures and cloud.pcd are all larger
  const test::CliResult cal =
      test::runMfcalib({"calibrate", (work / "cap").string(), "-o", earlier.string(), "-q"}, work / "cal", full);
  EXPECT_EQ(cal.code, 1) << cal.err;
  const std::string cal_error = cal.errLines().empty() ? "" : cal.errLines().back();
  EXPECT_EQ(cal_error.rfind("mfcalib: error: " + (earlier / "result.json").string(), 0), 0u) << cal.err;
  EXPECT_EQ(readText(earlier / "result.json"), earlier_json) << "the earlier result was touched";

  const fs::path out = work / "capture";
  const test::CliResult sim = test::runMfcalib({"simulate", scene.string(), "-o", out.string(), "--time", "0.5",
                                                "--width", "160", "--height", "128", "--spp", "1", "-q"},
                                               work / "sim", full);
  EXPECT_EQ(sim.code, 1) << sim.err;
  ASSERT_EQ(sim.errLines().size(), 1u) << sim.err;
  EXPECT_EQ(sim.errLines()[0].rfind("mfcalib: error: " + (out / "cloud.pcd").string(), 0), 0u) << sim.err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(work))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
  fs::remove_all(work);
}
