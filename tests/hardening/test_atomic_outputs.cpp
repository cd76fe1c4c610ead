// Output folders are written whole (core/atomic_file.hpp: a temporary sibling folder, then a rename
// or an atomic exchange): `mfcalib simulate` and `mfcalib calibrate` killed with SIGKILL at several
// moments, into a fresh folder and into one holding an earlier output, leave a folder that the
// readers either accept as one consistent output (all of the old run or all of the new) or that is
// absent, which the readers refuse by name. `calibrate` writes its result before its pictures, in
// two whole-folder steps: killed between them it leaves the new result without pictures (what
// --no-pictures writes), never some of the pictures. Then a run that completes removes what the
// killed ones left beside it.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "cli_run.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "small_capture.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

/// The temporary folder a writer is filling beside `out`, or an empty path.
fs::path partialBeside(const fs::path& out) {
  const std::string prefix = "." + out.filename().string() + ".partial-";
  std::error_code ec;
  for (fs::directory_iterator it(out.parent_path(), ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().rfind(prefix, 0) == 0) return it->path();
  return {};
}

/// Whether the folder `p` holds something. The writer being watched may rename or remove it at any
/// moment: a folder gone meanwhile counts as not (yet) filling.
bool filling(const fs::path& p) {
  std::error_code ec;
  return !p.empty() && !fs::is_empty(p, ec) && !ec;
}

ino_t inode(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? st.st_ino : 0;
}

std::set<std::string> fileNames(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& f : test::filesUnder(dir)) names.insert(fs::relative(f, dir).string());
  return names;
}

/// What the output looked like when the run started: a file "written by this run" is one in the
/// temporary folder, or one in `out` that is not the file that was there (a writer that wrote into
/// `out` directly, as one without whole-folder writes would, is killed at the same moments).
struct Start {
  ino_t folder = 0;
  std::map<std::string, ino_t> files;
};

Start snapshot(const fs::path& out) {
  Start s;
  s.folder = inode(out);
  for (const auto& f : test::filesUnder(out)) s.files[f.filename().string()] = inode(f);
  return s;
}

bool writtenByThisRun(const fs::path& out, const Start& start, const std::string& file) {
  const fs::path p = partialBeside(out);
  if (!p.empty() && fs::exists(p / file)) return true;
  const ino_t now = inode(out / file);
  const auto was = start.files.find(file);
  return now != 0 && (was == start.files.end() || was->second != now);
}

/// A moment of the run at which to kill it, as a condition on what it has written so far.
struct Moment {
  std::string name;
  std::function<bool(const fs::path& out, const Start& start)> reached;
};

std::vector<Moment> moments(const std::string& first_file, const std::string& later_file) {
  return {{"while computing", [](const fs::path&, const Start&) { return false; }},  // killed by the delay below
          {"first file being written",
           [](const fs::path& out, const Start& start) {
             if (filling(partialBeside(out))) return true;
             for (const auto& f : test::filesUnder(out)) {
               const auto was = start.files.find(f.filename().string());
               if (was == start.files.end() || was->second != inode(f)) return true;
             }
             return false;
           }},
          {first_file + " written",
           [first_file](const fs::path& out, const Start& start) { return writtenByThisRun(out, start, first_file); }},
          {later_file + " written",
           [later_file](const fs::path& out, const Start& start) { return writtenByThisRun(out, start, later_file); }},
          {"folder swapped in", [](const fs::path& out, const Start& start) {
             const ino_t now = inode(out);
             return now != 0 && now != start.folder;
           }}};
}

/// The moment a writer in two steps (calibrate: the result, then the pictures) is between them: the
/// folder swapped in and the next temporary folder filling beside it.
Moment secondStepMoment() {
  return {"folder swapped in, second being written", [](const fs::path& out, const Start& start) {
            const ino_t now = inode(out);
            return now != 0 && now != start.folder && filling(partialBeside(out));
          }};
}

/// Starts mfcalib with `args`; kills it with SIGKILL when `moment` is reached (or, for the first
/// moment, after `compute_delay_ms`). Returns true when the kill landed before the process ended.
bool runAndKill(const std::vector<std::string>& args, const fs::path& out, const Moment& moment, int compute_delay_ms,
                const fs::path& log) {
  std::vector<std::string> argv_s = {test::mfcalibBinary()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const Start start = snapshot(out);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;  // ended before the moment
    const bool by_delay = moment.name == "while computing" &&
                          std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(compute_delay_ms);
    if (by_delay || moment.reached(out, start)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return WIFSIGNALED(status);
    }
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(120)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ADD_FAILURE() << "no end after 120 s: " << readText(log);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
}

// ---- simulate -----------------------------------------------------------------------------------

struct SimRun {
  std::string time_s;
  int width = 0;
  std::size_t points = 0;
  std::set<std::string> files;
};

std::vector<std::string> simulateArgs(const fs::path& out, const SimRun& run) {
  const std::string scene = (fs::path(MFCALIB_SOURCE_DIR) / "scenes/office.glb").string();
  return {"simulate", scene, "-o", out.string(), "--time", run.time_s, "--sub-rays", "1", "--edge-sub-rays", "0",
          "--width", std::to_string(run.width), "--height", std::to_string(run.width * 4 / 5), "--spp", "1", "-q"};
}

// The capture must be one run's whole output: its files, its cloud, its image, its manifest.
void expectWholeCapture(const fs::path& out, const std::vector<SimRun>& runs, const std::string& when) {
  SCOPED_TRACE(when);
  if (!fs::exists(out)) {
    std::printf("  found: no folder (the readers refuse it by name)\n");
    try {
      (void)readCaptureManifest(out);
      ADD_FAILURE() << "an absent capture was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(out.string()), std::string::npos) << e.what();  // refused by name
    }
    return;
  }
  try {
    const Capture c = loadCapture(readCaptureManifest(out));
    ASSERT_TRUE(c.manifest.integration_time_s.has_value());
    const SimRun* run = nullptr;
    for (const auto& r : runs)
      if (std::stod(r.time_s) == *c.manifest.integration_time_s) run = &r;
    ASSERT_NE(run, nullptr) << "integration time " << *c.manifest.integration_time_s;
    std::printf("  found: the whole capture of the %s s run\n", run->time_s.c_str());
    EXPECT_EQ(fileNames(out), run->files);
    EXPECT_EQ(c.points_in_file, run->points) << "the cloud of another run";
    EXPECT_EQ(c.image_width, run->width) << "the image of another run";
    EXPECT_EQ(c.camera_stated_width, run->width) << "the camera file of another run";
    (void)readImageF(out / "depth.exr");
    (void)readImage8(out / "top_view.png");
  } catch (const std::exception& e) {
    ADD_FAILURE() << "a capture the readers refuse: " << e.what();
  }
}

SimRun referenceSimulation(const fs::path& work, const std::string& time_s, int width) {
  SimRun r{time_s, width, 0, {}};
  const fs::path out = work / ("reference_" + time_s);
  const test::CliResult res = test::runMfcalib(simulateArgs(out, r), work / ("reference_" + time_s));
  EXPECT_EQ(res.code, 0) << res.err;
  r.points = readPointCloud(out / "cloud.pcd").size();
  r.files = fileNames(out);
  return r;
}

// ---- calibrate ----------------------------------------------------------------------------------

std::vector<std::string> calibrateArgs(const fs::path& capture, const fs::path& out, const fs::path* config,
                                       bool pictures = true) {
  std::vector<std::string> a = {"calibrate", capture.string(), "-o", out.string(), "--perturb-deg", "5",
                                "--perturb-cm", "10", "--seed", "1", "-q"};
  if (config) a.insert(a.end(), {"--config", config->string()});
  if (!pictures) a.push_back("--no-pictures");
  return a;
}

// A result folder must be one run's: result.json, and the extrinsic exactly when it converged.
// file_sets: the earlier run's files, the new run's, the new run's result without its pictures.
void expectWholeResult(const fs::path& out, const std::vector<std::set<std::string>>& file_sets, const std::string& when) {
  SCOPED_TRACE(when);
  if (!fs::exists(out)) {
    std::printf("  found: no folder (the readers refuse it by name)\n");
    try {
      (void)readText(out / "result.json");
      ADD_FAILURE() << "an absent result was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("result.json"), std::string::npos) << e.what();
    }
    return;
  }
  try {
    const auto files = fileNames(out);
    EXPECT_TRUE(std::find(file_sets.begin(), file_sets.end(), files) != file_sets.end()) << "the files of two runs";
    const nlohmann::json j = nlohmann::json::parse(readText(out / "result.json"));
    const bool converged = j.at("converged").get<bool>();
    const bool bare = files == file_sets[2];
    std::printf("  found: a result, %s%s\n", converged ? "converged (the earlier run)" : "not converged (the new run)",
                bare ? ", without pictures" : "");
    if (bare) {
      EXPECT_FALSE(converged) << "the new run's files with the earlier run's result";
    }
    EXPECT_EQ(fs::exists(out / "extrinsic.yaml"), converged);
    EXPECT_EQ(fs::exists(out / "extrinsic_exports.txt"), converged);
    if (converged) {
      const Extrinsic e = readExtrinsicFile(out / "extrinsic.yaml");
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
          EXPECT_NEAR(e.T_camera_lidar(r, c), j.at("extrinsic").at("T_camera_lidar")[r][c].get<double>(), 1e-9);
    }
    for (const auto& f : files)
      if (fs::path(f).extension() == ".png") (void)readImage8(out / f);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "a result the readers refuse: " << e.what();
  }
}

}  // namespace

TEST(AtomicOutputs, SimulateKilledAtAnyMomentLeavesOneWholeCaptureOrNone) {
  const fs::path work = test::freshTempDir("atomic_simulate");
  const SimRun old_run = referenceSimulation(work, "1", 256), new_run = referenceSimulation(work, "3", 320);
  ASSERT_GT(new_run.points, 500000u);
  int landed = 0;
  for (const bool existing : {false, true}) {
    for (const Moment& m : moments("cloud.pcd", "capture.yaml")) {
      const fs::path out = work / (existing ? "existing" : "fresh");
      fs::remove_all(out);
      if (existing) fs::copy(work / "reference_1", out, fs::copy_options::recursive);
      const std::string when = std::string(existing ? "into an existing capture" : "into a fresh folder") +
                               ", killed: " + m.name;
      const bool hit = runAndKill(simulateArgs(out, new_run), out, m, 400, work / "kill.log");
      landed += hit;
      std::printf("KILL simulate %-26s %-26s %s\n", existing ? "into an existing capture" : "into a fresh folder",
                  m.name.c_str(), hit ? "killed" : "had finished");
      expectWholeCapture(out, {old_run, new_run}, when);
    }
  }
  EXPECT_GE(landed, 7) << "most kills must land before the process ends, or the test proved little";
  // A run that completes removes the temporary folders the killed ones left.
  const fs::path out = work / "existing";
  ASSERT_EQ(test::runMfcalib(simulateArgs(out, new_run), work / "final").code, 0);
  expectWholeCapture(out, {new_run}, "after a complete run");
  EXPECT_TRUE(partialBeside(out).empty()) << partialBeside(out);
  fs::remove_all(work);
}

TEST(AtomicOutputs, CalibrateKilledAtAnyMomentLeavesOneWholeResultOrNone) {
  const fs::path work = test::freshTempDir("atomic_calibrate");
  const fs::path capture = test::simulateSmall("office", work / "capture");
  // The earlier output converged (extrinsic files, pictures); the new run stops at once as not
  // converged (result.json without an extrinsic): a mixture would pair one's result.json with the
  // other's extrinsic.yaml.
  const fs::path config = work / "stop.yaml";
  writeTextAtomic(config, "min_edge_points: 100000000\n");
  const fs::path ref_old = work / "reference_old", ref_new = work / "reference_new";
  ASSERT_EQ(test::runMfcalib(calibrateArgs(capture, ref_old, nullptr), work / "ref_old").code, 0);
  ASSERT_EQ(test::runMfcalib(calibrateArgs(capture, ref_new, &config), work / "ref_new").code, 3);
  const fs::path ref_bare = work / "reference_new_without_pictures";
  ASSERT_EQ(test::runMfcalib(calibrateArgs(capture, ref_bare, &config, false), work / "ref_bare").code, 3);
  const std::vector<std::set<std::string>> sets = {fileNames(ref_old), fileNames(ref_new), fileNames(ref_bare)};
  ASSERT_TRUE(sets[0].count("extrinsic.yaml"));
  ASSERT_TRUE(sets[1].count("overlay_edges_final.png"));
  ASSERT_FALSE(sets[2].count("overlay_edges_final.png"));
  int landed = 0, between = 0;
  std::vector<Moment> at = moments("result.json", "overlay_edges_final.png");
  at.push_back(secondStepMoment());
  for (const bool existing : {false, true}) {
    for (const Moment& m : at) {
      const fs::path out = work / (existing ? "existing" : "fresh");
      fs::remove_all(out);
      if (existing) fs::copy(ref_old, out, fs::copy_options::recursive);
      const std::string when = std::string(existing ? "into an earlier result" : "into a fresh folder") +
                               ", killed: " + m.name;
      const bool hit = runAndKill(calibrateArgs(capture, out, &config), out, m, 300, work / "kill.log");
      landed += hit;
      between += hit && m.name == at.back().name && fileNames(out) == sets[2];
      std::printf("KILL calibrate %-26s %-26s %s\n", existing ? "into an earlier result" : "into a fresh folder",
                  m.name.c_str(), hit ? "killed" : "had finished");
      expectWholeResult(out, sets, when);
    }
  }
  EXPECT_GE(landed, 5) << "most kills must land before the process ends, or the test proved little";
  EXPECT_GE(between, 1) << "no kill landed between the result and its pictures";
  const fs::path out = work / "existing";
  ASSERT_EQ(test::runMfcalib(calibrateArgs(capture, out, &config), work / "final").code, 3);
  expectWholeResult(out, sets, "after a complete run");
  EXPECT_TRUE(partialBeside(out).empty()) << partialBeside(out);
  fs::remove_all(work);
}
