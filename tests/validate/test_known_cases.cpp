// Known hard captures from the tuning seeds, held to what the calibrator must say on them.
//
// Tuning member 6 (an open-lot scene, Livox Avia, 30 s; docs/validation.md, "What the development
// runs show") leads the search to a pose 0.78 deg / 13 cm off that its data fit better than the
// truth. On both starts the refinement with the held-back edges (the ground's intensity edges)
// moves the chosen run about 3.4 cm along camera y, and the verdict counts that shift
// (verdict.count_refine_shift): the data disagree on the pose, and neither start is accepted.
// Before the shift counted, the first start was accepted there and the second was refused only by
// the ambiguity rule applied at the refined pose. The case is this capture: simulated with the full
// edge refinement, as it was found (with local refinement, the default, both starts end 0.16 deg /
// 2.1 cm off and are refused as unconstrained). Measured: `mfcalib validate --population 1
// --population-seeds 6-6 --tuning-run --trials 2 --sub-rays 16 --edge-sub-rays 64 --spp 2
// --edge-refinement full`, about 20 s on 2 cores with the simulation.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "validate/runner.hpp"

using namespace mfcalib;
using namespace mfcalib::validate;
namespace fs = std::filesystem;

TEST(KnownCases, TuningMemberSixIsNotAcceptedAtItsWrongPose) {
  ValidationPlan plan;
  plan.trials = 2;
  plan.perturb_deg = 5.0;
  plan.perturb_cm = 10.0;
  PopulationPlan& p = plan.population;
  p.members = 1;
  p.seed_first = p.seed_last = 6;
  p.tuning = true;
  p.sim_flags = " --sub-rays 16 --edge-sub-rays 64 --spp 2 --edge-refinement full";
  RunnerOptions o;
  o.cache_dir = fs::temp_directory_path() / ("mfcalib_known_cases_" + std::to_string(::getpid()));
  o.sim.sub_rays = 16;
  o.sim.edge_sub_rays = 64;
  o.sim.samples_per_pixel = 2;
  o.sim.edge_refinement = sim::EdgeRefinement::kFull;
  const auto records = runTrials(expandPlan(plan), plan, o);
  std::error_code ec;
  fs::remove_all(o.cache_dir, ec);

  ASSERT_EQ(records.size(), 2u);
  for (const TrialRecord& r : records) {
    ASSERT_TRUE(r.ran) << r.reason;
    // The premise: this start ends at the wrong pose (if it stops doing so, the case has changed).
    EXPECT_GT(r.translation_cm, 5.0) << "member 6's start " << r.spec.trial << " now ends " << r.rotation_deg << " deg / "
                                     << r.translation_cm << " cm off: this test's premise no longer holds";
    EXPECT_FALSE(r.calibrator_converged && !r.converged)
        << "false accept: member 6's start " << r.spec.trial << " accepted " << r.rotation_deg << " deg / " << r.translation_cm
        << " cm off: " << r.reason;
    EXPECT_NE(r.reason.find("the held-back edges move the pose"), std::string::npos) << r.reason;
  }
}
