// Calibrator options from YAML and back to JSON; edge-type lists.
#include <gtest/gtest.h>

#include "mfcalib/calib/io/calibrator_config.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

TEST(CalibratorConfig, AppliesKnownKeys) {
  CalibratorOptions o;
  applyCalibratorConfig(R"(
image_edges: {canny_low: 20, canny_high: 60}
beam: {enabled: false, model: footprint_radius, divergence_vertical_deg: 0.2, divergence_horizontal_deg: 0.1}
matcher: {kappa: 8}
solver: {loss: cauchy, loss_scale: 1.5}
edge_types: [depth_continuous, intensity]
max_iterations: 12
converge_sigma_fraction: 0.02
)", "test.yaml", &o);
  EXPECT_EQ(o.converge_sigma_fraction, 0.02);
  EXPECT_EQ(o.image_edges.canny_low, 20.0);
  EXPECT_EQ(o.image_edges.canny_high, 60.0);
  EXPECT_FALSE(o.beam.enabled);
  EXPECT_EQ(o.beam.model, BeamBiasModel::kFootprintRadius);
  ASSERT_TRUE(o.beam.beam.has_value());
  EXPECT_EQ(o.beam.beam->divergence_vertical_deg, 0.2);
  EXPECT_EQ(o.matcher.kappa, 8);
  EXPECT_EQ(o.solver.loss, RobustLoss::kCauchy);
  EXPECT_EQ(o.solver.loss_scale, 1.5);
  EXPECT_TRUE(o.use_types[0]);
  EXPECT_FALSE(o.use_types[1]);
  EXPECT_TRUE(o.use_types[2]);
  EXPECT_EQ(o.max_iterations, 12);
  // The JSON names the same values.
  const std::string j = optionsToJson(o);
  EXPECT_NE(j.find("\"kappa\":8"), std::string::npos) << j;
  EXPECT_NE(j.find("\"loss\":\"cauchy\""), std::string::npos) << j;
}

TEST(CalibratorConfig, RejectsUnknownKeysWrongTypesAndInvalidValues) {
  CalibratorOptions o;
  try {
    applyCalibratorConfig("matcher: {kapa: 8}\n", "cfg.yaml", &o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cfg.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("matcher.kapa"), std::string::npos) << e.what();
  }
  EXPECT_THROW(applyCalibratorConfig("matcher: {kappa: many}\n", "cfg.yaml", &o), Error);
  EXPECT_THROW(applyCalibratorConfig("matcher: {kappa: 1}\n", "cfg.yaml", &o), Error);  // check() fails
  EXPECT_THROW(applyCalibratorConfig("- a\n- b\n", "cfg.yaml", &o), Error);
  EXPECT_THROW(applyCalibratorConfig("beam: {model: square}\n", "cfg.yaml", &o), Error);
  EXPECT_THROW(applyCalibratorConfig("converge_sigma_fraction: 1.5\n", "cfg.yaml", &o), Error);
  EXPECT_EQ(o.matcher.kappa, MatcherOptions{}.kappa);  // a failed file leaves the options untouched
}

TEST(CalibratorConfig, EdgeTypeLists) {
  EXPECT_EQ(parseEdgeTypeList("dc,int"), (std::array<bool, 3>{true, false, true}));
  EXPECT_EQ(parseEdgeTypeList("depth_discontinuous"), (std::array<bool, 3>{false, true, false}));
  EXPECT_THROW(parseEdgeTypeList("dc,xyz"), Error);
  EXPECT_THROW(parseEdgeTypeList(""), Error);
}
