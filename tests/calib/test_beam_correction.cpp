// The elliptical-beam inflation model (Sec. III-C): formulas against hand values, the orientation
// dependence for the Avia's 0.28 x 0.03 degree beam, and the switches. The echo model's own tests
// are in test_beam_echo.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/calib/registration/footprint_tail.hpp"
#include "mfcalib/core/error.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

TEST(BeamCorrection, HorizontalEdgesInflateAlongTheWideAxis) {
  const BeamModel beam = synth::aviaBeam();
  const Eigen::Vector3d ray(1, 0, 0);  // straight ahead: vertical footprint axis = LiDAR z
  const double sv = beam.sigmaVerticalRad(), sh = beam.sigmaHorizontalRad();
  EXPECT_NEAR(beamSigmaAcross(ray, Eigen::Vector3d::UnitZ(), beam), sv, 1e-15);   // horizontal edge: normal is up
  EXPECT_NEAR(beamSigmaAcross(ray, Eigen::Vector3d::UnitY(), beam), sh, 1e-15);   // vertical edge
  BeamCorrectionOptions o;
  o.model = BeamBiasModel::kThreshold;
  o.detection_fraction = 0.1;
  const double d = 10.0;
  const double up = predictedInflation(d, Eigen::Vector3d::UnitZ(), ray, beam, o);
  const double side = predictedInflation(d, Eigen::Vector3d::UnitY(), ray, beam, o);
  // The clipped footprint's tail (footprint_tail.hpp); at 10% of the energy the clip at 3 sigma moves
  // the edge 1.3% inward of the unclipped Gaussian's sqrt2 erfcinv(0.2).
  EXPECT_NEAR(up, d * std::tan(sv) * footprintTailInverse(0.1, beam.tail_sigmas), 1e-12);
  EXPECT_NEAR(up, d * std::tan(sv) * footprintTailInverse(0.1, 6.0), 0.015 * up);  // unclipped: sqrt2 erfcinv(0.2)
  EXPECT_NEAR(up / side, 0.28 / 0.03, 1e-4);  // about 10x (up to tan's curvature): the point of an elliptical model
  EXPECT_NEAR(up, 0.0262, 0.0005);             // ~2.6 cm at 10 m across a horizontal edge
  // Linear in range.
  EXPECT_NEAR(predictedInflation(2 * d, Eigen::Vector3d::UnitZ(), ray, beam, o), 2 * up, 1e-9);
  // A diagonal edge is in between, by the Gaussian marginal.
  const double diag = predictedInflation(d, Eigen::Vector3d(0, 1, 1).normalized(), ray, beam, o);
  EXPECT_NEAR(diag / side, std::sqrt((sv * sv + sh * sh) / 2) / sh, 1e-4);
}

TEST(BeamCorrection, VerticalAxisFollowsTheRayAndTheOrientation) {
  BeamModel beam = synth::aviaBeam();
  // A ray pointing 30 degrees up: the vertical axis tilts with it, so a normal along the tilted
  // elevation direction sees the wide axis even though it is not the LiDAR z axis.
  const Eigen::Vector3d ray(std::cos(0.5236), 0, std::sin(0.5236));
  const Eigen::Vector3d elev(-std::sin(0.5236), 0, std::cos(0.5236));
  EXPECT_NEAR(beamSigmaAcross(ray, elev, beam), beam.sigmaVerticalRad(), 1e-12);
  // Rotating the footprint by 90 degrees swaps the axes.
  beam.orientation_deg = 90.0;
  EXPECT_NEAR(beamSigmaAcross(ray, elev, beam), beam.sigmaHorizontalRad(), 1e-12);
}

TEST(BeamCorrection, FootprintRadiusIsThePapersMagnitude) {
  BeamModel circ;
  circ.divergence_vertical_deg = circ.divergence_horizontal_deg = 0.2;
  BeamCorrectionOptions o;
  o.model = BeamBiasModel::kFootprintRadius;
  const double e = predictedInflation(8.0, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), circ, o);
  EXPECT_NEAR(e, 8.0 * std::tan(0.2 * M_PI / 180.0 / 2.0), 1e-9);  // e = d tan(theta / 2)
  EXPECT_EQ(parseBeamBiasModel(beamBiasModelName(o.model)), o.model);
  EXPECT_THROW(parseBeamBiasModel("square"), Error);
}

TEST(BeamCorrection, BiasOnlyForDepthDiscontinuousPointsAndWhenEnabled) {
  const BeamModel beam = synth::aviaBeam();
  LidarEdgePoint p;
  p.point = Eigen::Vector3d(10, 0, 1);
  p.range = p.point.norm();
  p.outward = Eigen::Vector3d(0, 0, 1);
  p.type = EdgeType::kDepthDiscontinuous;
  BeamCorrectionOptions o;
  const Eigen::Vector3d E = inflationBias(p, beam, o);
  EXPECT_GT(E.norm(), 0.01);
  EXPECT_NEAR(E.dot(p.point), 0.0, 1e-12);  // perpendicular to the ray
  EXPECT_GT(E.z(), 0.0);                    // along the outward direction: P - E moves back to the foreground
  p.type = EdgeType::kIntensity;
  EXPECT_EQ(inflationBias(p, beam, o).norm(), 0.0);
  p.type = EdgeType::kDepthDiscontinuous;
  o.enabled = false;
  EXPECT_EQ(inflationBias(p, beam, o).norm(), 0.0);
  o.enabled = true;
  p.outward.setZero();
  EXPECT_EQ(inflationBias(p, beam, o).norm(), 0.0);
  o.detection_fraction = 0.7;
  EXPECT_THROW(o.check(), Error);
}
