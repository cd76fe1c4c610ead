// The registration stage on an analytic scene with exact ground truth: recovery from the paper's
// 5 degree / 10 cm protocol, the beam correction's effect, the covariance on a well-constrained and an
// unconstrained scene, the coarse stage, and honest failures.
#include <gtest/gtest.h>

#include <algorithm>

#include "mfcalib/calib/calibrator.hpp"
#include "mfcalib/calib/search/sweep_profile.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

CalibratorOptions fastOptions() {
  CalibratorOptions o;
  o.solver.num_threads = 1;
  return o;
}

}  // namespace

TEST(Calibrator, RecoversThePoseFromFiveDegreesAndTenCentimetres) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::boxScene(), 11)};
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(5.0, 0.10, seed));
    const CalibrationResult r = calibrate(views, T0, fastOptions());
    EXPECT_TRUE(r.converged) << "seed " << seed << ": " << r.reason;
    const PoseError e = poseError(r.T_camera_lidar, T_true);
    EXPECT_LT(e.rotation_deg, 0.05) << "seed " << seed;
    EXPECT_LT(e.translation_cm, 0.5) << "seed " << seed;
    EXPECT_GT(r.matches, 1000u);
    EXPECT_GT(r.per_type[1].matches, 100u);
    EXPECT_LT(r.per_type[0].residual_rms_px, 1.0);
    // The covariance is small and its 1-sigma consistent with the achieved error's order.
    EXPECT_LT(r.sigma_rotation_deg.maxCoeff(), 0.05);
    EXPECT_LT(r.sigma_translation_cm.maxCoeff(), 0.5);
    EXPECT_LT(r.worst_direction_ratio, 1.0);
  }
}

TEST(Calibrator, CoarseStageBringsAFiveDegreeStartIntoTheBasin) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::boxScene(), 12)};
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(5.0, 0.10, 4));
  CalibratorOptions o = fastOptions();
  o.fine.max_iterations = 1;  // stop right after the first fine round: look at the coarse result
  const CalibrationResult r = calibrate(views, T0, o);
  EXPECT_LT(r.coarse.final_score, r.coarse.initial_score);
  const PoseError e = poseError(r.T_coarse, T_true);
  EXPECT_LT(e.rotation_deg, 1.0);  // from 5 degrees: inside the fine stage's basin
  EXPECT_LT(e.translation_cm, 10.0);
}

TEST(Calibrator, BeamCorrectionRemovesTheInflationBias) {
  // Top edges of every box are inflated upward (the wide axis of the Avia beam): the bias does not cancel.
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::boxScene(), 13, /*inflate=*/true)};
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(2.0, 0.05, 5));
  CalibratorOptions on = fastOptions();
  CalibratorOptions off = on;
  off.beam.enabled = false;
  const CalibrationResult r_on = calibrate(views, T0, on);
  const CalibrationResult r_off = calibrate(views, T0, off);
  ASSERT_TRUE(r_on.converged) << r_on.reason;
  const PoseError e_on = poseError(r_on.T_camera_lidar, T_true);
  const PoseError e_off = poseError(r_off.T_camera_lidar, T_true);
  EXPECT_LT(e_on.rotation_deg, 0.05);
  EXPECT_LT(e_on.translation_cm, 0.5);
  // Off: the depth-discontinuous residuals carry the bias; the error is measurably larger.
  EXPECT_GT(e_off.rotation_deg + e_off.translation_cm, 2.0 * (e_on.rotation_deg + e_on.translation_cm) + 0.02);
  EXPECT_GT(std::abs(r_off.per_type[1].residual_mean_px), std::abs(r_on.per_type[1].residual_mean_px));
}

TEST(Calibrator, ParallelLinesLeaveADirectionUnconstrained) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::parallelScene(), 14)};
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(0.5, 0.02, 6));
  const CalibrationResult r = calibrate(views, T0, fastOptions());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.failure, FailureReason::kUnconstrained) << r.reason;
  EXPECT_GT(r.worst_direction_ratio, 1.0);
}

// A refused search runs once more with the coarse stage widened (coarse.fallback_*); when that is
// refused too, the first refusal stands. Off (0), there is no second try.
TEST(Calibrator, ARefusedSearchTriesOnceMoreWithAWiderCoarseStage) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::parallelScene(), 14)};
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(0.5, 0.02, 6));
  const auto run = [&](const CalibratorOptions& o, int* widened) {
    *widened = 0;
    return calibrate(views, T0, o, [&](const ProgressEvent& e) {
      if (const auto* w = std::get_if<progress::WideSearchStarted>(&e)) {
        ++*widened;
        EXPECT_EQ(w->rotation_range_deg, 12.0);
        EXPECT_EQ(w->max_translation_m, 0.4);
      }
    });
  };
  int widened = 0;
  const CalibrationResult on = run(fastOptions(), &widened);
  EXPECT_EQ(widened, 1);
  EXPECT_FALSE(on.converged);
  EXPECT_EQ(on.failure, FailureReason::kUnconstrained) << on.reason;
  CalibratorOptions off = fastOptions();
  off.coarse.fallback_rotation_range_deg = 0.0;
  const CalibrationResult first = run(off, &widened);
  EXPECT_EQ(widened, 0);
  EXPECT_EQ(first.failure, on.failure);
  EXPECT_EQ(first.reason, on.reason);
  EXPECT_TRUE(first.T_camera_lidar.matrix() == on.T_camera_lidar.matrix());
  // A run that converges never tries again.
  int widened_good = 0;
  const CalibrationResult good =
      calibrate({synth::makeView(synth::boxScene(), 11)}, applyPerturbation(T_true, makePerturbation(5.0, 0.10, 1)),
                fastOptions(), [&](const ProgressEvent& e) {
                  if (std::holds_alternative<progress::WideSearchStarted>(e)) ++widened_good;
                });
  EXPECT_TRUE(good.converged) << good.reason;
  EXPECT_EQ(widened_good, 0);
}

// An accepted search whose coarse stage stopped at its translation cap (a guess 30 cm off) runs
// the widened search too and compares the two (coarse.widen_when_capped, search/attempt_choice.hpp);
// off, the accepted result is returned as it was.
TEST(Calibrator, AnAcceptedSearchCutOffByItsCoarseCapIsComparedWithTheWidenedOne) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::boxScene(), 11)};
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(10.0, 0.30, 3));
  int kept_first = 0;
  const auto run = [&](const CalibratorOptions& o, int* compared) {
    *compared = 0;
    kept_first = 0;
    return calibrate(views, T0, o, [&](const ProgressEvent& e) {
      if (const auto* w = std::get_if<progress::WideSearchStarted>(&e); w && w->accepted) {
        ++*compared;
        EXPECT_NE(w->reason.find("translation cap"), std::string::npos) << w->reason;
      }
      if (std::holds_alternative<progress::WideSearchCompared>(e)) ++kept_first;
    });
  };
  int compared = 0;
  const CalibrationResult on = run(fastOptions(), &compared);
  EXPECT_EQ(compared, 1);
  // The comparison says what it decided: the widened pose taken (a warning) or the first kept (an event).
  const bool took_widened = std::any_of(on.warnings.begin(), on.warnings.end(), [](const std::string& w) {
    return w.find("coarse stage widened") != std::string::npos;
  });
  EXPECT_EQ(kept_first + (took_widened ? 1 : 0), 1);
  ASSERT_TRUE(on.converged) << on.reason;
  EXPECT_LT(rotationErrorDeg(on.T_camera_lidar, T_true), 0.1);
  EXPECT_LT(translationErrorCm(on.T_camera_lidar, T_true), 1.0);
  CalibratorOptions off = fastOptions();
  off.coarse.widen_when_capped = false;
  const CalibrationResult first = run(off, &compared);
  EXPECT_EQ(compared, 0);
  ASSERT_TRUE(first.converged) << first.reason;
  // The two searches agree here, so the result is the first search's, bit for bit.
  EXPECT_TRUE(first.T_camera_lidar.matrix() == on.T_camera_lidar.matrix());
}

TEST(Calibrator, JointCalibrationOfTwoCaptures) {
  const Isometry3d T_true = synth::testExtrinsic();
  // Each capture alone is degenerate (parallel lines), the two orientations together are not.
  std::vector<synth::Segment> vertical;
  for (int i = 0; i < 8; ++i) {
    const double x = 5.0 + 0.6 * i, y = -1.5 + 0.4 * i;
    vertical.push_back({Eigen::Vector3d(x, y, -30.0), Eigen::Vector3d(x, y, 30.0), EdgeType::kDepthContinuous, 1});
  }
  std::vector<synth::Segment> mixed = synth::parallelScene();
  mixed.insert(mixed.end(), vertical.begin(), vertical.end());
  const std::vector<CalibrationView> views{synth::makeView(synth::parallelScene(), 15), synth::makeView(vertical, 16)};
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(1.0, 0.03, 7));
  const CalibrationResult single = calibrate({views[0]}, T0, fastOptions());
  EXPECT_FALSE(single.converged);
  const CalibrationResult joint = calibrate(views, T0, fastOptions());
  EXPECT_TRUE(joint.converged) << joint.reason;
  const PoseError e = poseError(joint.T_camera_lidar, T_true);
  EXPECT_LT(e.rotation_deg, 0.05);
  EXPECT_LT(e.translation_cm, 0.5);
  EXPECT_EQ(joint.captures.size(), 2u);
}

TEST(Calibrator, HonestFailures) {
  const Isometry3d T_true = synth::testExtrinsic();
  CalibrationView v = synth::makeView(synth::boxScene(), 17);
  // Blank image: no image edges.
  CalibrationView blank = v;
  blank.image_edges = imageEdgesFromMask(v.camera.width, v.camera.height,
                                         std::vector<std::uint8_t>(static_cast<std::size_t>(v.camera.width) * v.camera.height, 0));
  CalibrationResult r = calibrate({blank}, T_true, fastOptions());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.failure, FailureReason::kTooFewEdges);
  // Too few LiDAR edges.
  CalibrationView sparse = v;
  sparse.lidar_edges.points.resize(20);
  r = calibrate({sparse}, T_true, fastOptions());
  EXPECT_EQ(r.failure, FailureReason::kTooFewEdges);
  // Everything behind the camera with this guess.
  const Isometry3d T_away = makeIsometry(so3Exp(Eigen::Vector3d(0, M_PI, 0)), Eigen::Vector3d::Zero()) * T_true;
  r = calibrate({v}, T_away, fastOptions());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.failure, FailureReason::kNotVisible) << r.reason;
  // Camera model that disagrees with the image size: a data error.
  CalibrationView wrong = v;
  wrong.camera.width = 640;
  wrong.camera.cx = 320;
  EXPECT_THROW(calibrate({wrong}, T_true, fastOptions()), Error);
  EXPECT_THROW(calibrate({}, T_true, fastOptions()), Error);
  // NaN edge points are skipped, the rest calibrates.
  CalibrationView nans = v;
  for (std::size_t i = 0; i < nans.lidar_edges.points.size(); i += 7) nans.lidar_edges.points[i].point.x() = std::nan("");
  r = calibrate({nans}, applyPerturbation(T_true, makePerturbation(1.0, 0.02, 8)), fastOptions());
  EXPECT_TRUE(r.converged) << r.reason;
}

// A pose near the edge of the search region is refused, not returned: 5 deg from the guess under a
// 6 deg bound is beyond 0.8 of it. With the margin off (1) the same run converges to the truth.
TEST(Calibrator, APoseAtTheEdgeOfTheSearchRegionIsNotReturned) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::boxScene(), 11)};
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(5.0, 0.10, 1));
  CalibratorOptions o = fastOptions();
  o.fine.max_jump_rotation_deg = 6.0;
  const CalibrationResult refused = calibrate(views, T0, o);
  EXPECT_FALSE(refused.converged);
  EXPECT_EQ(refused.failure, FailureReason::kDiverged) << refused.reason;
  EXPECT_NE(refused.reason.find("not verified"), std::string::npos) << refused.reason;
  o.verdict.search_margin_fraction = 1.0;
  const CalibrationResult accepted = calibrate(views, T0, o);
  EXPECT_TRUE(accepted.converged) << accepted.reason;
  EXPECT_LT(poseError(accepted.T_camera_lidar, T_true).rotation_deg, 0.05);
  o.verdict.search_margin_fraction = 0.0;
  EXPECT_THROW(calibrate(views, T0, o), Error);
}

// A guess 10 deg / 30 cm off: the truth lies 30 cm from it, inside the accumulated profile's
// divergence bounds (30 deg / 60 cm) and beyond 0.8 of the single-sweep profile's (15 deg / 30 cm),
// which refuses it as not verified.
TEST(Calibrator, AStartTenDegreesAndThirtyCentimetresOffConverges) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::boxScene(), 11)};
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(10.0, 0.30, 4));
  const CalibrationResult r = calibrate(views, T0, fastOptions());
  EXPECT_TRUE(r.converged) << r.reason;
  const PoseError e = poseError(r.T_camera_lidar, T_true);
  EXPECT_LT(e.rotation_deg, 0.05);
  EXPECT_LT(e.translation_cm, 0.5);
  CalibratorOptions sweep = fastOptions();
  applySingleSweepProfile(&sweep);
  const CalibrationResult refused = calibrate(views, T0, sweep);
  EXPECT_FALSE(refused.converged);
  EXPECT_EQ(refused.failure, FailureReason::kDiverged) << refused.reason;
}

TEST(Calibrator, DivergenceIsReported) {
  const Isometry3d T_true = synth::testExtrinsic();
  CalibratorOptions o = fastOptions();
  o.fine.max_jump_rotation_deg = 0.5;  // the 5-degree correction counts as a runaway under this bound
  const CalibrationResult r =
      calibrate({synth::makeView(synth::boxScene(), 18)}, applyPerturbation(T_true, makePerturbation(5.0, 0.05, 9)), o);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.failure, FailureReason::kDiverged) << r.reason;
}

// The reported 1-sigma is the Hessian's, the jackknife's and the edge bias's together, and the
// translation's includes the lever arm of the rotation (t - t_true = rho - [t]x w for the left
// perturbation). The bounds judge the first two only: the edge bias changes no verdict.
TEST(Calibrator, ReportedSigmaAddsTheJackknifeTheEdgeBiasAndTheLeverArm) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<CalibrationView> views{synth::makeView(synth::boxScene(), 11)};
  const CalibrationResult r = calibrate(views, applyPerturbation(T_true, makePerturbation(5.0, 0.10, 2)), fastOptions());
  ASSERT_TRUE(r.converged) << r.reason;
  EXPECT_GT(r.covariance_edge_bias.trace(), 0.0);
  const Matrix6d C = r.covariance + r.covariance_jackknife + r.covariance_edge_bias;
  CalibratorOptions no_bias = fastOptions();
  no_bias.verdict.edge_bias.type_shift_px = no_bias.verdict.edge_bias.region_shift_px = 0.0;
  const CalibrationResult r0 = calibrate(views, applyPerturbation(T_true, makePerturbation(5.0, 0.10, 2)), no_bias);
  EXPECT_EQ(r0.covariance_edge_bias, Matrix6d::Zero());
  EXPECT_EQ(r0.converged, r.converged);
  EXPECT_EQ(r0.worst_direction_ratio, r.worst_direction_ratio);
  EXPECT_TRUE(r0.T_camera_lidar.isApprox(r.T_camera_lidar, 0.0));
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(r.reported_sigma_rotation_deg[a], r0.reported_sigma_rotation_deg[a]);
    EXPECT_NEAR(r.edge_bias_sigma_rotation_deg[a], std::sqrt(r.covariance_edge_bias(a, a)) * 180.0 / M_PI, 1e-12);
    EXPECT_NEAR(r.edge_bias_sigma_translation_cm[a], std::sqrt(r.covariance_edge_bias(3 + a, 3 + a)) * 100.0, 1e-12);
    EXPECT_NEAR(r.reported_sigma_rotation_deg[a], std::sqrt(C(a, a)) * 180.0 / M_PI, 1e-12);
    EXPECT_GE(r.reported_sigma_rotation_deg[a], r.sigma_rotation_deg[a]);
  }
  // Translation: the same propagation written out for x: t - t_true = rho - t x w, row x.
  const Eigen::Vector3d t = r.T_camera_lidar.translation();
  Eigen::Matrix<double, 1, 6> Jx = Eigen::Matrix<double, 1, 6>::Zero();
  Jx(0, 1) = t.z();  // -(t x w)_x = -(t_y w_z - t_z w_y)
  Jx(0, 2) = -t.y();
  Jx(0, 3) = 1.0;
  EXPECT_NEAR(r.reported_sigma_translation_cm[0], std::sqrt((Jx * C * Jx.transpose())(0, 0)) * 100.0, 1e-9);
  // A run that stops before its verdict reports none.
  CalibratorOptions o = fastOptions();
  o.fine.max_jump_rotation_deg = 0.5;
  const CalibrationResult d = calibrate(views, applyPerturbation(T_true, makePerturbation(5.0, 0.05, 9)), o);
  ASSERT_FALSE(d.converged);
  EXPECT_EQ(d.reported_sigma_translation_cm.norm(), 0.0);
}

// A pose that explains under a quarter of the LiDAR edges in view is refused as poor_fit whatever
// its 1-sigma (verdict.min_match_fraction): here the image shows two of the five boxes, and the
// LiDAR sees the other three twice more beside themselves, so most of its edges have nothing to
// match at the truth. With the floor off the same run converges at the truth: the two boxes alone
// determine the pose.
TEST(Calibrator, APoseThatExplainsFewOfTheEdgesInViewIsAPoorFit) {
  const Isometry3d T_true = synth::testExtrinsic();
  const std::vector<synth::Segment> all = synth::boxScene();
  std::vector<synth::Segment> lidar_only;
  const std::vector<synth::Segment> seen(all.begin(), all.begin() + 12);  // the first two boxes
  // The other three boxes, seen by the LiDAR only, twice more beside themselves.
  for (const Eigen::Vector3d shift : {Eigen::Vector3d(1.0, 0.4, 0.3), Eigen::Vector3d(2.0, -0.4, -0.3)})
    for (auto it = all.begin() + 12; it != all.end(); ++it) {
      synth::Segment s = *it;
      s.a += shift;
      s.b += shift;
      lidar_only.push_back(s);
    }
  std::vector<synth::Segment> lidar = all;
  lidar.insert(lidar.end(), lidar_only.begin(), lidar_only.end());
  CalibrationView v = synth::makeView(lidar, 23);
  v.image_edges = synth::renderEdges(seen, v.camera, T_true);
  const Isometry3d start = applyPerturbation(T_true, makePerturbation(0.5, 0.01, 3));
  CalibratorOptions o = fastOptions();
  ASSERT_EQ(o.verdict.min_match_fraction, 0.25);
  const CalibrationResult r = calibrate({v}, start, o);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.failure, FailureReason::kPoorFit) << r.reason;
  EXPECT_NE(r.reason.find("of the LiDAR edge points in view match"), std::string::npos) << r.reason;
  o.verdict.min_match_fraction = 0.0;
  const CalibrationResult off = calibrate({v}, start, o);
  EXPECT_TRUE(off.converged) << off.reason;
  EXPECT_LT(off.match_fraction, 0.25);
  const PoseError e = poseError(off.T_camera_lidar, T_true);
  EXPECT_LT(e.rotation_deg, 0.1);
  EXPECT_LT(e.translation_cm, 1.0);
}
