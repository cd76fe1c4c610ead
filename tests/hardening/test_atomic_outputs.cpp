// Outputs are written atomically (temporary name, then rename): a run killed at any moment leaves
// under the final names only complete files (or none). `mfcalib simulate` is killed with SIGKILL
// while it writes its capture (from the moment the first temporary file appears), at several
// delays, and every file left under a final name must read back whole.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "cli_run.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

// Starts `mfcalib simulate` (a 6 s Avia scan, 1.4 M points: cloud.pcd is 80 MB and takes a while to
// write) with its output into `log`; returns the child's pid.
pid_t startSimulate(const fs::path& out, const fs::path& log) {
  const std::string scene = (fs::path(MFCALIB_SOURCE_DIR) / "scenes/office.glb").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execl(MFCALIB_BINARY, MFCALIB_BINARY, "simulate", scene.c_str(), "-o", out.c_str(), "--time", "6", "--sub-rays",
            "4", "--width", "320", "--height", "256", "--spp", "1", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Every file under a final name (not .tmp-*) must be whole: parse it with its reader.
void expectCompleteFiles(const fs::path& dir, const std::string& when) {
  for (const auto& f : test::filesUnder(dir)) {
    const std::string name = f.filename().string();
    if (name.rfind(".tmp-", 0) == 0) continue;  // a killed writer cannot clean up; never read
    SCOPED_TRACE(when + ": " + f.string());
    try {
      if (name == "cloud.pcd") {
        PointCloudReadReport report;
        const PointCloud c = readPointCloud(f, &report);
        EXPECT_GT(c.size(), 100000u);
      } else if (f.extension() == ".png" || f.extension() == ".exr") {
        const ImageInfo info = readImageInfo(f);
        EXPECT_GT(info.width, 0);
        (void)readImageF(f);
      } else if (name == "camera.yaml") {
        (void)readCameraFile(f);
      } else if (name == "ground_truth.yaml") {
        (void)readExtrinsicFile(f);
      } else if (name == "capture.yaml") {
        // Written last: the whole capture must then load.
        (void)loadCapture(readCaptureManifest(dir));
      } else if (f.extension() == ".json") {
        const std::string text = readText(f);
        EXPECT_FALSE(text.empty());
        EXPECT_EQ(text.back(), '\n');
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "a half-written file under its final name: " << e.what();
    }
  }
}

}  // namespace

TEST(AtomicOutputs, SimulateKilledWhileWritingLeavesOnlyCompleteFiles) {
  const fs::path work = test::freshTempDir("atomic_simulate");
  int killed_while_writing = 0;
  for (int delay_ms : {0, 40, 120, 300}) {
    const fs::path out = work / ("run_" + std::to_string(delay_ms));
    const fs::path log = work / ("run_" + std::to_string(delay_ms) + ".log");
    const pid_t pid = startSimulate(out, log);
    ASSERT_GT(pid, 0);
    // Wait for the write stage: the first file (a temporary) appears in the output folder; up to 120 s.
    bool writing = false;
    for (int i = 0; i < 60000 && !writing; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      writing = !test::filesUnder(out).empty();
      int status = 0;
      if (!writing && ::waitpid(pid, &status, WNOHANG) == pid) FAIL() << "simulate ended before writing:\n" << readText(log);
    }
    ASSERT_TRUE(writing) << readText(log);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFSIGNALED(status)) ++killed_while_writing;
    expectCompleteFiles(out, "killed " + std::to_string(delay_ms) + " ms into the write stage");
  }
  // At least one kill must have landed before the end, or the test proved nothing.
  EXPECT_GE(killed_while_writing, 1);
  fs::remove_all(work);
}
