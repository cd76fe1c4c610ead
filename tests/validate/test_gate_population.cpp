// CI accuracy gate on a fresh population: the members are drawn from the commit being tested
// (`git rev-parse HEAD` at test time), so the gate is reproducible for a commit and sees new scenes
// for every commit: no rule can be fitted to it. Outside a git checkout the members are drawn from
// a fixed string, and the test says so.
//
// It asserts what must hold on any scene: every member runs, no run is a false accept (accepted
// beyond the LiDAR's bound: Livox 0.5 deg / 3 cm, spinning single sweeps 1 deg / 20 cm), and no
// accepted run lies more than 5 of its reported 1-sigma off on any axis. And the
// converged count must not reject a convergence rate of kClaimedRate at significance kAlpha
// (stats.hpp, minimumPasses). A failure names each member's seed and the command that reproduces it.
//
// What the gate draws (docs/validation.md, "Population runs"): the whole population (every kind but
// the hopeless degenerate one, every LiDAR model), Livox members accumulated 4 s and spinning ones
// one sweep, at half image size and 16 sub-rays: 20-90 s on 2 cores, by how many Livox members. No
// kind or model is left out: a false accept anywhere fails it. kClaimedRate is what the calibrator
// reaches on such short captures today (measured: 1 of 5, 0 of 6, 0 of 6 runs on its first draws; 2
// of 5 with only office, lab, facade and corridor on Avia at 4 s; 2 of 12 on 10 s captures of
// those): at 6 members that claim sets the threshold to 0 passes, so today the gate's teeth are its
// false-accept and run checks. A claim the 6 runs could test (above 54 %) would fail most commits;
// raise kClaimedRate when the calibrator earns it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "validate/population_report.hpp"
#include "validate/runner.hpp"
#include "validate/stats.hpp"

using namespace mfcalib;
using namespace mfcalib::validate;
namespace fs = std::filesystem;

namespace {

constexpr int kMembers = 6;
constexpr double kClaimedRate = 0.2;  // converged fraction claimed on the gate's short captures
constexpr double kAlpha = 0.01;
constexpr const char* kFallbackString = "mfcalib-population-gate";
constexpr double kMaxSigmas = 5.0;  // a converged run's error on any axis, in its reported 1-sigma

std::string axes(const std::array<double, 6>& v) {
  std::ostringstream s;
  s.precision(3);
  for (double x : v) s << x << ' ';
  return s.str();
}

// The commit being tested, or the fallback string when the sources are not a git checkout.
std::string seedString(bool* from_git) {
  const std::string cmd = std::string("git -C '") + MFCALIB_SOURCE_DIR + "' rev-parse HEAD 2>/dev/null";
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    std::array<char, 128> buf{};
    while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
    if (::pclose(p) != 0) out.clear();
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  *from_git = out.size() == 40 && out.find_first_not_of("0123456789abcdef") == std::string::npos;
  return *from_git ? out : kFallbackString;
}

ValidationPlan gatePlan(const std::string& seed_from) {
  ValidationPlan plan;
  plan.trials = 1;
  plan.perturb_deg = 5.0;
  plan.perturb_cm = 10.0;
  PopulationPlan& p = plan.population;
  p.members = kMembers;
  p.seed_from = seed_from;
  p.options.livox_integration_s = 4.0;  // spinning members: one sweep
  p.options.image_scale = 0.5;
  p.sim_flags = " --sub-rays 16 --edge-sub-rays 64 --spp 2";  // gateOptions()
  return plan;
}

RunnerOptions gateOptions() {
  RunnerOptions o;
  // A folder of this process: a capture cached by another build is never judged by this one.
  o.cache_dir = fs::temp_directory_path() / ("mfcalib_gate_population_" + std::to_string(::getpid()));
  o.sim.sub_rays = 16;
  o.sim.edge_sub_rays = 64;
  o.sim.samples_per_pixel = 2;
  return o;
}


}  // namespace

TEST(PopulationGate, NoFalseAcceptAndEnoughConvergeOnAFreshPopulation) {
  bool from_git = false;
  const std::string text = seedString(&from_git);
  if (!from_git)
    std::cout << "population gate: the sources are not a git checkout; members drawn from the fixed string '" << text
              << "'\n";
  const ValidationPlan plan = gatePlan(text);
  const RunnerOptions o = gateOptions();
  const auto records = runTrials(expandPlan(plan), plan, o);
  std::error_code ec;
  fs::remove_all(o.cache_dir, ec);

  const std::string flags = planReproduceFlags(plan);
  const PopulationSummary s = summarizePopulation(records, plan);
  std::cout << populationMarkdown(s);
  const std::string run = "mfcalib validate --population " + std::to_string(kMembers) + " --population-seed-from " + text +
                          populationOptionFlags(plan.population) + flags + " -o out/gate";
  for (const TrialRecord& r : records) {
    const std::string member = "member " + std::to_string(r.spec.member_seed) + " (" + r.spec.kind + ", " +
                               r.spec.lidar_model + ", start " + std::to_string(r.spec.trial) + ")";
    EXPECT_TRUE(r.ran) << member << " did not run: " << r.reason << "\nreproduce: "
                       << reproduceCommand(plan.population, r.spec.member_seed, flags);
    // A converged run's reported 1-sigma must describe its error: a run kMaxSigmas off on some
    // axis is a defect even within the false-accept bound (at a true 1-sigma, about 6e-7 per axis).
    EXPECT_TRUE(!r.calibrator_converged || withinSigma(r, kMaxSigmas))
        << member << " accepted " << kMaxSigmas << "+ reported sigma off: error (deg, deg, deg, cm, cm, cm) " << axes(r.delta)
        << ", 1-sigma " << axes(r.sigma) << "\nreproduce: " << reproduceCommand(plan.population, r.spec.member_seed, flags);
    EXPECT_FALSE(r.calibrator_converged && !r.converged)
        << "false accept: " << member << " accepted " << r.rotation_deg << " deg / " << r.translation_cm
        << " cm from the truth (bound " << falseAcceptBounds(plan.population, r.spec.lidar_model).rotation_deg << " deg / "
        << falseAcceptBounds(plan.population, r.spec.lidar_model).translation_cm << " cm)\nreproduce: "
        << reproduceCommand(plan.population, r.spec.member_seed, flags);
  }
  const int n = static_cast<int>(records.size());
  const int needed = minimumPasses(n, kClaimedRate, kAlpha);
  std::string refused;
  for (const TrialRecord& r : records)
    if (!r.converged) refused += "\n  member " + std::to_string(r.spec.member_seed) + " (" + r.spec.kind + "): " + r.reason;
  std::cout << s.all.converged << " of " << n << " runs converged; the claimed rate " << kClaimedRate << " needs " << needed
            << " (alpha " << kAlpha << ")\n";
  EXPECT_GE(s.all.converged, needed) << s.all.converged << " of " << n << " runs converged; a rate of "
                                     << static_cast<int>(100 * kClaimedRate) << " % needs at least " << needed
                                     << " (alpha " << kAlpha << "). Not converged:"
                                     << refused << "\nthe whole gate: " << run;
}
