// No false "converged": cases where no correct answer can be had (a scene that constrains fewer than
// six degrees of freedom, a cloud that misses the image, the image of another scene, a wrong camera
// model) and a start far outside the convergence basin. The calibrator must say "not converged",
// with a reason, or (only where a right answer exists: the far start) converge to the truth.
// A false accept is "converged" with an answer more than 1 deg or 5 cm from the truth, or any
// "converged" where no answer exists. Each test prints its trials as HOPELESS lines
// (docs/reliability.md counts them).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "cli_run.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/metrics.hpp"
#include "small_capture.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

constexpr double kWrongRotationDeg = 1.0;    // ~5x the CI gate's office error at this capture size
constexpr double kWrongTranslationCm = 5.0;  // ~3x

struct Tally {
  explicit Tally(std::string n) : name(std::move(n)) {}
  std::string name;
  int trials = 0, converged = 0, correct = 0, false_accepts = 0;
  std::vector<std::string> notes;

  // answerable: a correct answer exists (only the far start); then "converged" near the truth is right.
  void add(const std::string& trial, const calib::CalibrationResult& r, const Isometry3d& T_gt, bool answerable) {
    ++trials;
    const PoseError e = poseError(r.T_camera_lidar, T_gt);
    const bool right = e.rotation_deg < kWrongRotationDeg && e.translation_cm < kWrongTranslationCm;
    if (r.converged) ++converged;
    if (r.converged && answerable && right) ++correct;
    const bool false_accept = r.converged && !(answerable && right);
    if (false_accept) ++false_accepts;
    char line[512];
    std::snprintf(line, sizeof line, "HOPELESS %s/%s converged=%d reason=%s error=%.3f deg %.2f cm offset_share=%.3f%s",
                  name.c_str(), trial.c_str(), r.converged ? 1 : 0,
                  r.converged ? "-" : calib::failureReasonName(r.failure).c_str(), e.rotation_deg, e.translation_cm,
                  r.offset_share, false_accept ? " FALSE-ACCEPT" : "");
    std::cout << line << "\n" << std::flush;
    notes.push_back(std::string(line) + " (" + r.reason + ")");
    // "Not converged" must always come with a reason a user can act on.
    if (!r.converged) {
      EXPECT_NE(r.failure, calib::FailureReason::kNone) << line;
      EXPECT_FALSE(r.reason.empty()) << line;
    }
  }

  void expectNoFalseAccept() const {
    std::cout << "HOPELESS-SUMMARY " << name << " trials=" << trials << " converged=" << converged
              << " correct=" << correct << " false_accepts=" << false_accepts << "\n";
    std::string all;
    for (const auto& n : notes) all += n + "\n";
    EXPECT_EQ(false_accepts, 0) << all;
  }
};

test::SmallCaptureOptions captureOptions() { return {}; }  // 4 s, 640x512, 4 spp, 16 sub-rays: the CI gates' size

Isometry3d perturbed(const Isometry3d& T, double deg, double cm, std::uint64_t seed) {
  return applyPerturbation(T, makePerturbation(deg, cm / 100.0, seed));
}

}  // namespace

TEST(Hopeless, DegenerateSceneIsNotConverged) {
  const fs::path work = test::freshTempDir("hopeless_degenerate");
  const fs::path dir = test::simulateSmall("degenerate", work / "capture", captureOptions());
  const Isometry3d T_gt = test::groundTruth(dir);
  Tally t{"degenerate_scene"};
  for (std::uint64_t seed : {1, 2, 3})
    t.add("seed" + std::to_string(seed), test::calibrateDirs({dir}, perturbed(T_gt, 5, 10, seed)), T_gt, false);
  t.expectNoFalseAccept();
  fs::remove_all(work);
}

TEST(Hopeless, CloudThatMissesTheImageIsNotConverged) {
  const fs::path work = test::freshTempDir("hopeless_miss");
  const fs::path dir = test::simulateSmall("office", work / "capture", captureOptions());
  const Isometry3d T_gt = test::groundTruth(dir);
  Tally t{"cloud_misses_image"};
  // The camera turned round (every point behind it), and moved 1 km ahead of the LiDAR.
  const Isometry3d turn = makeIsometry(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                                       Eigen::Vector3d::Zero());
  const Isometry3d away = makeIsometry(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -1000));
  t.add("turned_round", test::calibrateDirs({dir}, turn * T_gt), T_gt, false);
  t.add("1km_ahead", test::calibrateDirs({dir}, away * T_gt), T_gt, false);
  t.expectNoFalseAccept();
  fs::remove_all(work);
}

TEST(Hopeless, ImageOfAnotherSceneIsNotConverged) {
  const fs::path work = test::freshTempDir("hopeless_other_image");
  const fs::path office = test::simulateSmall("office", work / "office", captureOptions());
  test::SmallCaptureOptions lab_options = captureOptions();
  lab_options.integration_s = 0.2;  // only its image is used
  const fs::path lab = test::simulateSmall("lab", work / "lab", lab_options);
  fs::copy_file(lab / "image.png", office / "image.png", fs::copy_options::overwrite_existing);
  const Isometry3d T_gt = test::groundTruth(office);
  Tally t{"image_of_another_scene"};
  for (std::uint64_t seed : {1, 2, 3})
    t.add("seed" + std::to_string(seed), test::calibrateDirs({office}, perturbed(T_gt, 5, 10, seed)), T_gt, false);
  t.expectNoFalseAccept();
  fs::remove_all(work);
}

TEST(Hopeless, StartThirtyDegreesOffIsNotConvergedOrRight) {
  const fs::path work = test::freshTempDir("hopeless_30deg");
  const fs::path dir = test::simulateSmall("office", work / "capture", captureOptions());
  const Isometry3d T_gt = test::groundTruth(dir);
  Tally t{"start_30deg_off"};
  for (std::uint64_t seed : {1, 2, 3})
    t.add("seed" + std::to_string(seed), test::calibrateDirs({dir}, perturbed(T_gt, 30, 10, seed)), T_gt, true);
  t.expectNoFalseAccept();
  fs::remove_all(work);
}

TEST(Hopeless, WrongCameraModelIsNotConverged) {
  const fs::path work = test::freshTempDir("hopeless_camera");
  const fs::path dir = test::simulateSmall("office", work / "capture", captureOptions());
  const Isometry3d T_gt = test::groundTruth(dir);
  const CameraModel right = readCameraFile(dir / "camera.yaml").camera;
  Tally t{"wrong_camera_model"};
  struct Wrong {
    const char* name;
    double focal_scale;
    bool drop_distortion;
  };
  // A focal length 30% off either way (another lens), and the distortion model left out.
  for (const Wrong& w : {Wrong{"focal_x1.3", 1.3, false}, Wrong{"focal_x0.75", 0.75, false}, Wrong{"no_distortion", 1.0, true}}) {
    CameraModel c = right;
    c.fx *= w.focal_scale;
    c.fy *= w.focal_scale;
    if (w.drop_distortion) {
      c.model = DistortionModel::kNone;
      c.distortion.clear();
    }
    writeCameraYaml(dir / "camera.yaml", c);
    t.add(w.name, test::calibrateDirs({dir}, perturbed(T_gt, 5, 10, 1)), T_gt, w.drop_distortion);
  }
  t.expectNoFalseAccept();
  fs::remove_all(work);
}
