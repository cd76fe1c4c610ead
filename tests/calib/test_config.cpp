// Configuration files through the option registry: keys reach the options of every stage, bad
// keys and values are refused with the file's name and the key, a refused file changes nothing,
// the effective configuration round-trips, and the commented default file reads back unchanged.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "mfcalib/calib/io/config.hpp"
#include "mfcalib/calib/io/option_docs.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

// The message of the error `text` raises, or "" when it is accepted.
std::string refusal(const std::string& text, PipelineOptions* o) {
  try {
    applyConfigText(text, "cfg.yaml", o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, AppliesKeysOfEveryStage) {
  PipelineOptions o;
  applyConfigText(R"(
image_edges: {canny_low: 20, canny_high: 60}
beam: {enabled: false, model: footprint_radius, divergence_vertical_deg: 0.2, divergence_horizontal_deg: 0.1}
matcher: {kappa: 8}
solver: {loss: cauchy, loss_scale: 1.5}
edge_types: [dc, intensity]
fine: {max_iterations: 12, converge_sigma_fraction: 0.02, min_matches: 40}
probe: {translation_cm: 20}
global_step: {rounds: 1}
choice: {ambiguity_margin: 0.05}
verdict: {weak_sigma_translation_cm: 2}
jackknife: {groups: 0}
lidar_edges:
  max_range: 60
  depth_continuous: {voxel_size: 0.5, plane: {thickness: 0.015}, flatness: {min_width: 0.06}, flat_test: false}
  spherical:
    image: {resolution_deg: 0.2, ring_field: laser_id, grid: spherical}
    ring: {paint_min_step: 10}
)", "test.yaml", &o);
  const CalibratorOptions& c = o.calibrator;
  EXPECT_EQ(o.image_edges.canny_low, 20.0);
  EXPECT_EQ(o.image_edges.canny_high, 60.0);
  EXPECT_FALSE(c.beam.enabled);
  EXPECT_EQ(c.beam.model, BeamBiasModel::kFootprintRadius);
  ASSERT_TRUE(c.beam.beam.has_value());
  EXPECT_EQ(c.beam.beam->divergence_vertical_deg, 0.2);
  EXPECT_EQ(c.beam.beam->tail_sigmas, BeamModel{}.tail_sigmas);  // the rest of a given beam: defaults
  EXPECT_EQ(c.matcher.kappa, 8);
  EXPECT_EQ(c.solver.loss, RobustLoss::kCauchy);
  EXPECT_EQ(c.solver.loss_scale, 1.5);
  EXPECT_EQ(c.use_types, (std::array<bool, 3>{true, false, true}));
  EXPECT_EQ(c.fine.max_iterations, 12);
  EXPECT_EQ(c.fine.converge_sigma_fraction, 0.02);
  EXPECT_EQ(c.fine.min_matches, 40u);
  EXPECT_EQ(c.probe.translation_cm, 20.0);
  EXPECT_EQ(c.global_step.rounds, 1);
  EXPECT_EQ(c.choice.ambiguity_margin, 0.05);
  EXPECT_EQ(c.verdict.weak_sigma_translation_cm, 2.0);
  EXPECT_EQ(c.jackknife.groups, 0);
  EXPECT_EQ(o.lidar_edges.max_range, 60.0);
  EXPECT_EQ(o.lidar_edges.depth_continuous.voxel_size, 0.5);
  EXPECT_EQ(o.lidar_edges.depth_continuous.plane.thickness, 0.015);
  EXPECT_EQ(o.lidar_edges.depth_continuous.flatness.min_width, 0.06);
  EXPECT_FALSE(o.lidar_edges.depth_continuous.flat_test);
  EXPECT_EQ(o.lidar_edges.spherical.image.resolution_deg, 0.2);
  EXPECT_EQ(o.lidar_edges.spherical.image.ring_field, "laser_id");
  EXPECT_EQ(o.lidar_edges.spherical.image.grid, ImageGrid::kSpherical);
  EXPECT_EQ(o.lidar_edges.spherical.ring.paint_min_step, 10.0);
  // Untouched options keep their defaults.
  EXPECT_EQ(o.lidar_edges.depth_continuous.plane.min_points, LidarEdgeOptions{}.depth_continuous.plane.min_points);
  EXPECT_EQ(c.verdict.max_sigma_rotation_deg, VerdictOptions{}.max_sigma_rotation_deg);
  // The JSON names the same values under the same keys.
  const nlohmann::json j = nlohmann::json::parse(optionsToJson(o));
  EXPECT_EQ(j["matcher"]["kappa"], 8);
  EXPECT_EQ(j["solver"]["loss"], "cauchy");
  EXPECT_EQ(j["fine"]["min_matches"], 40);
  EXPECT_EQ(j["edge_types"], nlohmann::json::array({"depth_continuous", "intensity"}));
  EXPECT_EQ(j["lidar_edges"]["spherical"]["image"]["ring_field"], "laser_id");
  EXPECT_EQ(j["beam"]["divergence_vertical_deg"], 0.2);
}

TEST(Config, RefusesBadKeysAndValuesByNameAndChangesNothing) {
  PipelineOptions o;
  const std::string before = optionsToJson(o);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"matcher: {kapa: 8}\n", "matcher.kapa"},
      {"matcher: {kappa: many}\n", "matcher.kappa"},
      {"matcher: {kappa: 1}\n", "kappa"},  // check() fails
      {"matcher: {kappa: 2.5}\n", "must be an integer"},
      {"matcher: 3\n", "must be a mapping"},
      {"- a\n- b\n", "mapping"},
      {"beam: {model: square}\n", "footprint_radius, threshold, echo"},
      {"beam: {return_mode: last}\n", "beam.return_mode"},
      {"beam: {tail_sigmas: 0.7}\n", "tail_sigmas"},
      {"fine: {converge_sigma_fraction: 1.5}\n", "converge_sigma_fraction"},
      {"fine: {max_jump_rotation_deg: .nan}\n", "fine.max_jump_rotation_deg"},
      {"fine: {max_jump_rotation_deg: nan}\n", "fine.max_jump_rotation_deg"},
      {"verdict: {max_rms_residual_px: inf}\n", "verdict.max_rms_residual_px"},
      {"verdict: {max_rms_residual_px: 1e999}\n", "verdict.max_rms_residual_px"},
      {"edge_types: [dc, xyz]\n", "edge_types"},
      {"edge_types: dc\n", "must be a list"},
      {"lidar_edges: {depth_continuous: {voxel_sise: 0.5}}\n", "lidar_edges.depth_continuous.voxel_sise"},
      {"lidar_edges: {depth_continuous: {voxel_size: -1}}\n", "voxel_size"},
      {"lidar_edges: {spherical: {depth: {outermost_points: 1.5}}}\n", "outermost_points"},
      {"lidar_edges: {spherical: {image: {ring_field: 3}}}\n", "ring_field"},
      {"lidar_edges: {spherical: {image: {grid: hex}}}\n", "grid"},
      {"lidar_edges: {min_points: -5}\n", "non-negative"},
      {"a: [\n", "YAML syntax error at line"},
  };
  for (const auto& [text, needle] : cases) {
    const std::string what = refusal(text, &o);
    ASSERT_FALSE(what.empty()) << "accepted: " << text;
    EXPECT_NE(what.find("cfg.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << text << " -> " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;  // one line
  }
  EXPECT_EQ(optionsToJson(o), before);  // every refused file left the options as they were
}

TEST(Config, AKeyOutsideItsStageIsNamedWithWhereItBelongs) {
  PipelineOptions o;
  const std::string what = refusal("min_matches: 40\n", &o);
  EXPECT_NE(what.find("unknown option 'min_matches'"), std::string::npos) << what;
  EXPECT_NE(what.find("fine.min_matches"), std::string::npos) << what;
}

TEST(Config, HostileNestingAndAliasesAreRefusedQuickly) {
  PipelineOptions o;
  std::string deep;
  for (int i = 0; i < 5000; ++i) deep += "a: {";
  EXPECT_NE(refusal(deep + "}", &o), "");
  // A billion laughs: each level doubles the nodes an expansion would make.
  std::string laughs = "l0: &l0 [1, 1]\n";
  for (int i = 1; i < 40; ++i)
    laughs += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [*l" + std::to_string(i - 1) + ", *l" +
              std::to_string(i - 1) + "]\n";
  const std::string what = refusal(laughs, &o);
  EXPECT_NE(what.find("cfg.yaml"), std::string::npos) << what;
}

TEST(Config, EffectiveConfigurationRoundTrips) {
  PipelineOptions a;
  a.lidar_edges.depth_continuous.voxel_size = 0.7;
  a.lidar_edges.spherical.intensity.canny_high = 90.0;
  a.calibrator.fine.min_matches = 33;
  a.calibrator.beam.beam = BeamModel{};
  a.calibrator.beam.beam->divergence_vertical_deg = 0.3;
  a.calibrator.use_types = {false, true, true};
  PipelineOptions b;
  applyConfigText(optionsToJson(a), "round-trip", &b);
  EXPECT_EQ(optionsToJson(a), optionsToJson(b));
  EXPECT_EQ(b.calibrator.fine.min_matches, 33u);
}

TEST(Config, TheCommentedDefaultFileReadsBackAsTheDefaults) {
  PipelineOptions o;
  applyConfigText(defaultConfigYaml(), "defaults.yaml", &o);
  EXPECT_EQ(optionsToJson(o), optionsToJson(PipelineOptions{}));
  EXPECT_FALSE(o.calibrator.beam.beam.has_value());  // the user-given beam stays unset
}

TEST(Config, StageConfigurationsAlone) {
  CalibratorOptions c;
  applyConfigText("beam: {model: echo, return_mode: first, tail_sigmas: 2.5, pulse_resolution_m: 0.9}", "t.yaml", &c);
  EXPECT_EQ(c.beam.return_mode, ReturnMode::kFirst);
  ASSERT_TRUE(c.beam.beam.has_value());
  EXPECT_EQ(c.beam.beam->tail_sigmas, 2.5);
  EXPECT_THROW(applyConfigText("lidar_edges: {max_range: 5}", "t.yaml", &c), Error);  // not the registration's
  LidarEdgeOptions l;
  applyConfigText("depth_continuous: {voxel_size: 0.5}", "t.yaml", &l);
  EXPECT_EQ(l.depth_continuous.voxel_size, 0.5);
  try {
    applyConfigText("depth_continuous: {voxel_sise: 0.5}", "t.yaml", &l);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lidar_edges.depth_continuous.voxel_sise"), std::string::npos) << e.what();
  }
}

TEST(Config, EdgeTypeLists) {
  EXPECT_EQ(parseEdgeTypeList("dc,int"), (std::array<bool, 3>{true, false, true}));
  EXPECT_EQ(parseEdgeTypeList("depth_discontinuous"), (std::array<bool, 3>{false, true, false}));
  EXPECT_THROW(parseEdgeTypeList("dc,xyz"), Error);
  EXPECT_THROW(parseEdgeTypeList(""), Error);
}
