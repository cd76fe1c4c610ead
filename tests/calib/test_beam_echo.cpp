// The echo-aware inflation model (BeamBiasModel::kEcho) against a direct numeric integration of the
// Gaussian footprint, clipped at its tail_sigmas, over a straight edge: sample the footprint on a fine grid, move the central ray
// across the edge and find where the foreground stops being the reported echo. Then its fallbacks,
// the return modes, bleeding, the tail limit, the byte decoding and option validation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/calib/io/config.hpp"
#include "mfcalib/core/error.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

constexpr double kThreshold = 0.1 / (190.0 * 190.0);  // the Avia's detection threshold (default option)
constexpr double kTail = 3.0;                          // BeamModel::tail_sigmas' default

// Footprint energy fraction on the foreground with the central ray x metres beyond a straight edge
// whose outward normal makes angle `a` with the footprint's vertical axis: a 2-D grid over the
// elliptical Gaussian (sigmas sv, sh in metres) inside its clip (Mahalanobis radius kTail), fg where
// the sub-ray is still behind the edge line.
// The grid of standard-normal samples is turned by an odd angle (the distribution is isotropic) so
// that no row of it lines up with the edge, which would make the fraction jump in steps.
double fgFraction(double x, double a, double sv, double sh) {
  const double nv = std::cos(a), nh = std::sin(a), c = std::cos(0.37), s = std::sin(0.37);
  double on = 0.0, all = 0.0;
  for (double i = -kTail; i <= kTail; i += 0.02)
    for (double j = -kTail; j <= kTail; j += 0.02) {
      if (i * i + j * j > kTail * kTail) continue;
      const double w = std::exp(-0.5 * (i * i + j * j));
      const double p = c * i - s * j, q = s * i + c * j;  // offsets along the vertical and horizontal axes
      all += w;
      if (x + nv * p * sv + nh * q * sh < 0.0) on += w;
    }
  return on / all;
}

// The central ray's offset beyond the edge at which `reported(f)` turns false (bisection; x < 0:
// inside the foreground, i.e. erosion).
double transition(double a, double sv, double sh, const std::function<bool(double)>& reported) {
  const double s = std::sqrt(std::pow(sv * std::cos(a), 2) + std::pow(sh * std::sin(a), 2));
  double lo = -5.0 * s, hi = 5.0 * s;  // reported at lo, not at hi
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reported(fgFraction(mid, a, sv, sh)) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Outward direction in the LiDAR frame for a ray along +x: vertical axis = z, horizontal = x cross z.
Eigen::Vector3d outwardAt(double a) {
  const Eigen::Vector3d v = Eigen::Vector3d::UnitZ(), h = Eigen::Vector3d::UnitX().cross(v);
  return std::cos(a) * v + std::sin(a) * h;
}

BeamCorrectionOptions echoOptions() {
  BeamCorrectionOptions o;
  o.model = BeamBiasModel::kEcho;
  return o;
}

}  // namespace

TEST(BeamEcho, StrongestReturnMatchesTheIntegratedFootprint) {
  const BeamModel beam = synth::aviaBeam();
  const BeamCorrectionOptions o = echoOptions();
  struct Case {
    double rho_fg, d_fg, rho_bg, d_bg, angle;
  };
  // Bright near foreground on a dark far wall (wide inflation), a mild contrast, nearly equal
  // echoes, a brighter background (erosion), across the wide, narrow and a diagonal axis.
  for (const Case& c : {Case{0.8, 5.0, 0.08, 10.0, 0.0}, Case{0.5, 10.0, 0.5, 15.0, 0.0}, Case{0.6, 4.0, 0.6, 4.8, 0.0},
                        Case{0.3, 8.0, 0.9, 9.0, 0.0}, Case{0.8, 5.0, 0.08, 10.0, M_PI / 2},
                        Case{0.5, 10.0, 0.5, 15.0, M_PI / 6}, Case{0.3, 8.0, 0.9, 9.0, M_PI / 3}}) {
    const double sv = c.d_fg * std::tan(beam.sigmaVerticalRad()), sh = c.d_fg * std::tan(beam.sigmaHorizontalRad());
    const double a_fg = c.rho_fg / (c.d_fg * c.d_fg), a_bg = c.rho_bg / (c.d_bg * c.d_bg);
    const double expected = transition(c.angle, sv, sh, [&](double f) { return f * a_fg > (1.0 - f) * a_bg; });
    EdgeSurfaces s;
    s.fg_reflectivity = c.rho_fg;
    s.bg_range = c.d_bg;
    s.bg_reflectivity = c.rho_bg;
    const double e = predictedInflation(c.d_fg, outwardAt(c.angle), Eigen::Vector3d::UnitX(), beam, o, s);
    EXPECT_NEAR(e, expected, 2e-3 * std::abs(expected) + 2e-5)
        << "rho " << c.rho_fg << "/" << c.rho_bg << " at " << c.d_fg << "/" << c.d_bg << " m, angle " << c.angle;
    // The sign: inflation when the foreground's echo is the stronger one, erosion when it is weaker.
    EXPECT_EQ(e > 0.0, a_fg > a_bg);
  }
}

TEST(BeamEcho, FirstReturnAndFaintBackgroundsEndAtTheThreshold) {
  const BeamModel beam = synth::aviaBeam();
  const Eigen::Vector3d up = outwardAt(0.0), ray = Eigen::Vector3d::UnitX();
  // A dark foreground far away needs a good part of the footprint to be detected at all.
  const double rho = 0.1, d = 120.0;
  const double sv = d * std::tan(beam.sigmaVerticalRad()), sh = d * std::tan(beam.sigmaHorizontalRad());
  const double expected = transition(0.0, sv, sh, [&](double f) { return f * rho / (d * d) >= kThreshold; });
  EdgeSurfaces s;
  s.fg_reflectivity = rho;
  s.bg_range = 125.0;
  s.bg_reflectivity = 0.9;  // a bright background: would win in strongest mode
  BeamCorrectionOptions o = echoOptions();
  o.return_mode = ReturnMode::kFirst;
  EXPECT_NEAR(predictedInflation(d, up, ray, beam, o, s), expected, 2e-3 * std::abs(expected));
  o.return_mode = ReturnMode::kDual;  // the first echo is among the dual returns: the same edge
  EXPECT_NEAR(predictedInflation(d, up, ray, beam, o, s), expected, 2e-3 * std::abs(expected));
  // Strongest mode with a background too faint to be detected even with the whole footprint: the
  // foreground is the only echo, so only the threshold ends it.
  o.return_mode = ReturnMode::kStrongest;
  s.bg_range = 400.0;
  s.bg_reflectivity = 0.05;
  ASSERT_LT(s.bg_reflectivity / (s.bg_range * s.bg_range), kThreshold);
  EXPECT_NEAR(predictedInflation(d, up, ray, beam, o, s), expected, 2e-3 * std::abs(expected));
  // Nothing behind the edge (sky): the same.
  s = EdgeSurfaces{};
  s.fg_reflectivity = rho;
  s.bg_absent = true;
  EXPECT_NEAR(predictedInflation(d, up, ray, beam, o, s), expected, 2e-3 * std::abs(expected));
}

TEST(BeamEcho, FallsBackToTheThresholdModelWhenASurfaceIsUnknown) {
  const BeamModel beam = synth::aviaBeam();
  const Eigen::Vector3d up = outwardAt(0.0), ray = Eigen::Vector3d::UnitX();
  BeamCorrectionOptions threshold;
  threshold.model = BeamBiasModel::kThreshold;
  const double fixed = predictedInflation(7.0, up, ray, beam, threshold);
  EXPECT_GT(fixed, 0.01);
  const BeamCorrectionOptions o;  // the default is the echo model
  ASSERT_EQ(o.model, BeamBiasModel::kEcho);
  EdgeSurfaces s;
  EXPECT_DOUBLE_EQ(predictedInflation(7.0, up, ray, beam, o, s), fixed);  // nothing known
  s.fg_reflectivity = 0.5;
  EXPECT_DOUBLE_EQ(predictedInflation(7.0, up, ray, beam, o, s), fixed);  // background unknown
  s = EdgeSurfaces{};
  s.bg_range = 9.0;
  s.bg_reflectivity = 0.1;
  EXPECT_DOUBLE_EQ(predictedInflation(7.0, up, ray, beam, o, s), fixed);  // foreground unknown
  // The same through the edge point's fields (0 = unknown).
  LidarEdgePoint p;
  p.type = EdgeType::kDepthDiscontinuous;
  p.point = Eigen::Vector3d(7.0, 0.0, 0.0);
  p.range = 7.0;
  p.outward = up;
  p.fg_intensity = 60.0;
  EXPECT_NEAR(inflationBias(p, beam, o).dot(up), fixed, 1e-12);
  // Known on both sides, the model moves away from the fixed fraction: an equally bright
  // background at the same distance is not inflated at all, a dark far one more than the fallback.
  p.bg_range = 7.0 + 1.0;
  p.bg_intensity = 60.0 * 64.0 / 49.0;  // equal amplitudes: I / range^2
  EXPECT_NEAR(inflationBias(p, beam, o).norm(), 0.0, 1e-9);
  p.bg_range = 20.0;
  p.bg_intensity = 10.0;
  EXPECT_GT(inflationBias(p, beam, o).dot(up), 1.3 * fixed);
}

TEST(BeamEcho, BleedingTailLimitAndByteDecoding) {
  const BeamModel beam = synth::aviaBeam();
  const Eigen::Vector3d up = outwardAt(0.0), ray = Eigen::Vector3d::UnitX();
  BeamCorrectionOptions o;
  EdgeSurfaces s;
  s.fg_reflectivity = 0.9;
  s.bg_range = 6.3;  // 0.3 m behind: one merged echo
  s.bg_reflectivity = 0.05;
  EXPECT_EQ(predictedInflation(6.0, up, ray, beam, o, s), 0.0);
  o.pulse_resolution_m = 0.0;  // treated as two echoes: inflated
  EXPECT_GT(predictedInflation(6.0, up, ray, beam, o, s), 0.01);
  // The tail: an extreme contrast inflates only up to the footprint's clip (footprint_tail.hpp).
  o = BeamCorrectionOptions{};
  s.bg_range = 30.0;
  s.bg_reflectivity = 0.01;
  const double s6 = 6.0 * std::tan(beam.sigmaVerticalRad());
  const double e = predictedInflation(6.0, up, ray, beam, o, s);
  EXPECT_GT(e, 2.5 * s6);
  EXPECT_LT(e, beam.tail_sigmas * s6);
  s.fg_reflectivity = 1e4;  // brighter than anything: the clip itself
  EXPECT_NEAR(predictedInflation(6.0, up, ray, beam, o, s), beam.tail_sigmas * s6, 0.01 * s6);
  BeamModel wide = beam;
  wide.tail_sigmas = 4.0;
  EXPECT_GT(predictedInflation(6.0, up, ray, wide, o, s), 3.9 * s6);
  s.fg_reflectivity = 0.9;
  // Reflectivity bytes: 0..150 linear, above log-linear up to retro_max_reflectivity.
  EXPECT_DOUBLE_EQ(reflectivityFromByte(75.0, o), 0.5);
  EXPECT_DOUBLE_EQ(reflectivityFromByte(150.0, o), 1.0);
  EXPECT_NEAR(reflectivityFromByte(151.0, o), 1.0, 1e-12);
  EXPECT_NEAR(reflectivityFromByte(255.0, o), o.retro_max_reflectivity, 1e-9);
  EXPECT_EQ(reflectivityFromByte(0.0, o), 0.0);
}

TEST(BeamEcho, OptionsAndNamesAreChecked) {
  EXPECT_EQ(parseBeamBiasModel("echo"), BeamBiasModel::kEcho);
  EXPECT_EQ(beamBiasModelName(BeamBiasModel::kEcho), "echo");
  for (ReturnMode m : {ReturnMode::kStrongest, ReturnMode::kFirst, ReturnMode::kDual})
    EXPECT_EQ(parseReturnMode(returnModeName(m)), m);
  EXPECT_THROW(parseReturnMode("last"), Error);
  BeamCorrectionOptions o;
  EXPECT_NO_THROW(o.check());
  for (double bad : {0.5, 6.5, -1.0}) {
    o = BeamCorrectionOptions{};
    o.beam = synth::aviaBeam();
    o.beam->tail_sigmas = bad;
    EXPECT_THROW(o.check(), Error) << bad;
  }
  o = BeamCorrectionOptions{};
  o.detection_range_10pct_m = 0.0;
  EXPECT_THROW(o.check(), Error);
  o = BeamCorrectionOptions{};
  o.pulse_resolution_m = -1.0;
  EXPECT_THROW(o.check(), Error);
  o = BeamCorrectionOptions{};
  o.retro_max_reflectivity = 0.5;
  EXPECT_THROW(o.check(), Error);
  // The configuration file knows the new keys, and writes them back.
  CalibratorOptions c;
  applyConfigText("beam: {model: echo, return_mode: first, tail_sigmas: 2.5, pulse_resolution_m: 0.9}", "t.yaml", &c);
  EXPECT_EQ(c.beam.model, BeamBiasModel::kEcho);
  EXPECT_EQ(c.beam.return_mode, ReturnMode::kFirst);
  ASSERT_TRUE(c.beam.beam.has_value());
  EXPECT_EQ(c.beam.beam->tail_sigmas, 2.5);
  EXPECT_EQ(c.beam.pulse_resolution_m, 0.9);
  const std::string j = optionsToJson(c);
  EXPECT_NE(j.find("\"return_mode\":\"first\""), std::string::npos) << j;
  EXPECT_THROW(applyConfigText("beam: {return_mode: last}", "t.yaml", &c), Error);
  EXPECT_THROW(applyConfigText("beam: {tail_sigmas: 0.7}", "t.yaml", &c), Error);
  EXPECT_THROW(applyConfigText("beam: {min_fraction: 0.01}", "t.yaml", &c), Error);
}
