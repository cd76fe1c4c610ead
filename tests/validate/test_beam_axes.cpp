// The calibrator's footprint width across an edge (calib::beamSigmaAcross) against the simulator's
// own footprint (sim::BeamSampler): the two must turn an oriented beam the same way, or the beam
// correction corrects for a footprint the sensor model does not have.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/beam.hpp"

using namespace mfcalib;

namespace {

// RMS angular offset of the simulator's sub-rays along unit direction u (perpendicular to d).
double sampledSigmaAlong(const sim::BeamSampler& s, const Eigen::Vector3d& d, const Eigen::Vector3d& u) {
  std::vector<Eigen::Vector3d> dirs(static_cast<std::size_t>(s.size()));
  std::vector<double> w(dirs.size());
  double sum = 0.0, sw = 0.0;
  for (std::uint64_t pulse = 0; pulse < 8; ++pulse) {
    s.directions(d, 1, pulse, dirs.data(), w.data());
    for (std::size_t k = 0; k < dirs.size(); ++k) {
      const double a = std::atan2(dirs[k].dot(u), dirs[k].dot(d));
      sum += w[k] * a * a;
      sw += w[k];
    }
  }
  return std::sqrt(sum / sw);
}

}  // namespace

TEST(BeamAxes, TheCalibratorsFootprintTurnsWithTheSimulators) {
  BeamModel beam = lidarModel("avia").beam;  // 0.28 x 0.03 deg
  const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.2, -0.1).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - d.z() * d;
  up.normalize();
  const Eigen::Vector3d side = up.cross(d);
  for (const double orientation : {0.0, 30.0, -30.0, 90.0}) {
    beam.orientation_deg = orientation;
    const sim::BeamSampler sampler(beam, sim::BeamSamplingOptions{4096, true});
    for (const double a_deg : {0.0, 20.0, 60.0}) {
      // An outward direction a_deg from the unturned vertical, toward `side`.
      const double a = a_deg * M_PI / 180.0;
      const Eigen::Vector3d u = std::cos(a) * up + std::sin(a) * side;
      const double sampled = sampledSigmaAlong(sampler, d, u), model = calib::beamSigmaAcross(d, u, beam);
      // 20 deg from vertical with the beam turned 30 deg the same way is 10 deg off its wide axis
      // (2.05 mrad); turned the other way, 50 deg off (1.35 mrad).
      EXPECT_NEAR(model, sampled, 0.03 * sampled) << "orientation " << orientation << " deg, outward " << a_deg << " deg";
    }
  }
}
