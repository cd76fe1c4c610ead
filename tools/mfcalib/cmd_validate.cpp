// mfcalib validate / mfcalib merge: Table-1-style sweeps on simulated captures with exact ground truth.
// Thin: flags -> ValidationPlan + RunnerOptions -> runTrials() -> writeReport(). A single run equals
// `validate --shard 0/1` followed by `merge`.
#include <algorithm>
#include <iostream>
#include <memory>
#include <sstream>
#include <tuple>

#include "command.hpp"
#include "edge_refinement_flag.hpp"
#include "mfcalib/calib/io/config.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "scenes_dir.hpp"

#if defined(MFCALIB_HAVE_SIM) && defined(MFCALIB_HAVE_CALIB)
#include "validate/beam_section.hpp"
#include "validate/population_report.hpp"
#include "validate/report.hpp"
#include "validate/runner.hpp"

namespace {

namespace fs = std::filesystem;

struct ValidateFlags {
  std::vector<std::string> scenes;
  std::string output = "out/validate", scenes_dir, cache, shard, config;
  bool trial_logs = false;
  std::vector<std::string> models{"avia"}, configs{"all"};
  mfcalib::validate::ValidationPlan plan;
  mfcalib::validate::SimSettings sim;
  int jobs = 0;
  std::string command_line;
  // Population run (validate/population.hpp).
  std::string population_seeds, population_integration = "default";
  CLI::Option *lidar_model_option = nullptr, *time_option = nullptr;
  std::vector<std::string> population_kinds, population_models;
};

// The run's simulation and configuration flags, for the command that reproduces one member.
std::string simReproduceFlags(const ValidateFlags& f) {
  const mfcalib::validate::SimSettings d;
  std::ostringstream os;
  if (f.sim.sub_rays != d.sub_rays) os << " --sub-rays " << f.sim.sub_rays;
  if (f.sim.edge_sub_rays != d.edge_sub_rays) os << " --edge-sub-rays " << f.sim.edge_sub_rays;
  if (f.sim.edge_refinement != d.edge_refinement)
    os << " --edge-refinement " << mfcalib::sim::edgeRefinementName(f.sim.edge_refinement);
  if (f.sim.samples_per_pixel != d.samples_per_pixel) os << " --spp " << f.sim.samples_per_pixel;
  if (!f.config.empty()) os << " --config " << f.config;
  return os.str();
}

std::vector<std::string> bundledScenes(const fs::path& dir) {
  std::vector<std::string> names;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".glb") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  if (names.empty()) throw mfcalib::Error(dir, "no bundled scenes (*.glb) found");
  return names;
}

// Flags -> PopulationPlan; seeds from a range or a string, and the options the members are drawn with.
void setupPopulation(ValidateFlags& f) {
  using mfcalib::Error;
  using mfcalib::ExitCode;
  mfcalib::validate::PopulationPlan& p = f.plan.population;
  if (!p.active()) {
    if (!f.population_seeds.empty() || !p.seed_from.empty() || p.tuning)
      throw Error("--population-seeds, --population-seed-from and --tuning-run need --population N", ExitCode::kUsage);
    return;
  }
  p.sim_flags = simReproduceFlags(f);
  if (!f.population_seeds.empty()) std::tie(p.seed_first, p.seed_last) = mfcalib::validate::parseSeedRange(f.population_seeds);
  p.options.kinds = f.population_kinds;
  p.options.lidar_models = f.population_models;
  p.options.integration = mfcalib::sim::parseIntegrationPolicy(f.population_integration);
  if (f.scenes.empty() && (f.lidar_model_option->count() || f.time_option->count()))
    throw Error("population members carry their own LiDAR model and integration time: use --population-models and "
                "--population-integration / --population-time",
                ExitCode::kUsage);
}

void finish(const fs::path& out, const std::vector<mfcalib::validate::TrialRecord>& records,
            const mfcalib::validate::ValidationPlan& plan, const std::string& command, const std::string& extra,
            const std::vector<mfcalib::validate::FigureSpec>& extra_figures) {
  using namespace mfcalib::validate;
  ReportContext ctx;
  ctx.command = command;
  ctx.configuration = planToJson(plan);
  ctx.extra_markdown = extra;
  ctx.extra_figures = extra_figures;
  const ReportSummary s = writeReport(out, orderLikePlan(records, plan), plan, ctx);
  if (!s.figures_drawn) std::cerr << "mfcalib: warning: figures not drawn: " << s.figures_note << " (the report is complete without them)\n";
  std::cout << s.trials << " trials, " << s.ran << " ran, " << s.converged << " converged; report: "
            << (out / "report.md").string() << "\n";
}

int runValidate(ValidateFlags& f, const mfcalib::cli::CommonFlags& common) {
  using namespace mfcalib;
  using namespace mfcalib::validate;
  const fs::path out(f.output);
  RunnerOptions ro;
  ro.scenes_dir = cli::scenesDir(f.scenes_dir);
  ro.cache_dir = f.cache.empty() ? out / "captures" : fs::path(f.cache);
  ro.sim = f.sim;
  ro.threads = f.jobs;
  if (f.trial_logs) ro.trial_log_dir = out / "logs";
  if (!common.quiet) ro.progress = [](const std::string& s) { std::cout << s << "\n" << std::flush; };
  ValidationPlan& plan = f.plan;
  cli::rethrowAsUsage([&] { setupPopulation(f); });
  plan.scenes = !f.scenes.empty() ? f.scenes : plan.population.active() ? std::vector<std::string>{} : bundledScenes(ro.scenes_dir);
  plan.lidar_models = f.models;
  for (const auto& scene : plan.scenes)  // a capture folder's trials carry its own LiDAR model
    if (fs::is_directory(scene) && fs::exists(fs::path(scene) / "capture.yaml")) {
      const std::string model = readCaptureManifest(fs::path(scene)).lidar_model;
      if (!model.empty()) plan.capture_lidar_models[scene] = model;
    }
  plan.configs = f.configs;
  if (!f.config.empty()) plan.calibrator_config = readBoundedText(f.config, "a calibrator configuration");
  if (!plan.calibrator_config.empty()) {
    const std::string source = f.config.empty() ? "calibrator_config" : f.config;
    withFileErrors(source, [&] { calib::applyConfigText(plan.calibrator_config, source, &ro.pipeline); });
  }
  cli::rethrowAsUsage([&] {  // a value out of range is a bad command line (exit 2)
    plan.check();
    ro.check();
  });

  if (plan.population.active() && !common.quiet)
    std::cout << "population: " << plan.population.members << " members, " << plan.population.seedSource() << " ("
              << plan.population.seedSet() << " set)\n";
  const auto all = expandPlan(plan);
  const auto [si, sn] = f.shard.empty() ? std::make_pair(0, 1) : parseShard(f.shard);
  const auto trials = selectShard(all, si, sn);
  const auto records = runTrials(trials, plan, ro);
  std::string jsonl;
  for (const auto& r : records) jsonl += toJsonLine(r);
  writeTextAtomic(out / "plan.json", planToJson(plan));
  writeTextAtomic(out / "trials.jsonl", jsonl);
  if (sn > 1) {
    std::cout << "shard " << si << "/" << sn << ": " << records.size() << " trials written to "
              << (out / "trials.jsonl").string() << "; combine the shards with `mfcalib merge`\n";
    return 0;
  }
  std::vector<FigureSpec> figures;
  const std::string extra = plan.beam_study ? beamSection(plan, ro, out, &figures) : "";
  finish(out, records, plan, f.command_line, extra, figures);
  return 0;
}

mfcalib::cli::RunFn setupValidate(CLI::App& sub, const mfcalib::cli::CommonFlags& common) {
  auto f = std::make_shared<ValidateFlags>();
  auto& p = f->plan;
  sub.add_option("scenes", f->scenes, "Bundled scene names, .glb files or capture folders (default: all bundled)");
  sub.add_option("-o,--output", f->output, "Output folder")->capture_default_str();
  sub.add_option("--scenes-dir", f->scenes_dir, "Folder of the bundled scenes");
  sub.add_flag("--trial-logs", f->trial_logs, "Write each trial's calibrator log to OUTPUT/logs/");
  sub.add_option("--cache", f->cache, "Folder for simulated captures (default OUTPUT/captures)");
  f->lidar_model_option =
      sub.add_option("--lidar-model", f->models, "LiDAR model(s)")->delimiter(',')->capture_default_str();
  sub.add_option("--configs", f->configs, "Calibrator configurations: all, dc, dd, int, a+b, ...-nobeam")
      ->delimiter(',')->capture_default_str();
  sub.add_option("--config", f->config, "YAML file of calibrator options applied under every configuration "
                                        "(as for `calibrate --config`; recorded in plan.json)");
  sub.add_option("--trials", p.trials, "Starts per scene and configuration")->capture_default_str();
  sub.add_option("--perturb-deg", p.perturb_deg, "Initial rotation error, degrees (exact)")->capture_default_str();
  sub.add_option("--perturb-cm", p.perturb_cm, "Initial translation error, cm (exact)")->capture_default_str();
  sub.add_option("--seed", p.seed, "Seed of the perturbations")->capture_default_str();
  f->time_option = sub.add_option("--time", p.integration_s, "LiDAR integration time, seconds")->capture_default_str();
  sub.add_option("--max-rot", p.max_rotation_deg, "Converged only below this rotation error, deg")->capture_default_str();
  sub.add_option("--max-trans", p.max_translation_cm, "Converged only below this translation error, cm")
      ->capture_default_str();
  sub.add_flag("--ablation", p.ablation, "Compare all edges vs each type alone vs pairs");
  sub.add_flag("--beam", p.beam_study, "Beam correction on vs off, and the inflation-offset study");
  sub.add_flag("--basin", p.basin, "Initial perturbation sweep (convergence basin)");
  sub.add_flag("--time-sweep", p.time_sweep, "Integration-time sweep");
  sub.add_option("--sub-rays", f->sim.sub_rays, "Sub-rays per LiDAR pulse")->capture_default_str();
  sub.add_option("--edge-sub-rays", f->sim.edge_sub_rays, "Sub-rays of a pulse across an edge (<= --sub-rays: no refinement)")
      ->capture_default_str();
  mfcalib::cli::addEdgeRefinementFlag(sub, f->sim.edge_refinement);
  sub.add_option("--spp", f->sim.samples_per_pixel, "Camera samples per pixel")->capture_default_str();
  sub.add_option("--width", f->sim.camera_width, "Camera width, pixels")->capture_default_str();
  sub.add_option("--height", f->sim.camera_height, "Camera height, pixels")->capture_default_str();
  sub.add_option("--sim-seed", f->sim.seed, "Simulation seed")->capture_default_str();
  auto& pop = p.population;
  sub.add_option("--population", pop.members, "Validate N fresh population members (scene, rig, camera, LiDAR each)");
  sub.add_option("--population-seeds", f->population_seeds, "Members' seeds: the range A-B (1-1000 = tuning seeds)");
  sub.add_option("--population-seed-from", pop.seed_from,
                 "Members' seeds drawn from this text (e.g. a commit hash), with the member index");
  sub.add_flag("--tuning-run", pop.tuning, "Allow tuning seeds (1-1000): the report says it is a tuning run");
  sub.add_option("--population-kinds", f->population_kinds, "Kinds the members are drawn from (default: all but degenerate)")
      ->delimiter(',');
  sub.add_option("--population-models", f->population_models, "LiDAR models the members are drawn from (default: all)")
      ->delimiter(',');
  sub.add_option("--population-integration", f->population_integration,
                 "default (Livox 30 s, spinning one sweep) | fixed | range")
      ->capture_default_str();
  sub.add_option("--population-livox-time", pop.options.livox_integration_s,
                 "Livox members' integration time under --population-integration default, s")
      ->capture_default_str();
  sub.add_option("--population-time", pop.options.fixed_integration_s, "Integration time of --population-integration fixed, s")
      ->capture_default_str();
  sub.add_option("--population-image-scale", pop.options.image_scale, "Scale of the members' image sizes (0.1-2)")
      ->capture_default_str();
  sub.add_option("--shard", f->shard, "Run only shard i/n of the trials (combine with `mfcalib merge`)");
  sub.add_option("-j,--jobs", f->jobs, "Threads (0 = all cores)")->capture_default_str();
  const mfcalib::cli::CommonFlags* c = &common;
  return [f, c, &sub]() {
    std::ostringstream cmd;
    cmd << "mfcalib validate";
    for (const auto& a : sub.get_options())
      if (a->count() && a->get_name() != "--help") {
        cmd << ' ' << (a->get_name().rfind("-", 0) == 0 ? a->get_name() + " " : std::string());
        for (const auto& r : a->results()) cmd << r << ' ';
      }
    f->command_line = cmd.str();
    return runValidate(*f, *c);
  };
}

struct MergeFlags {
  std::string output;
  std::vector<std::string> shards;
};

mfcalib::cli::RunFn setupMerge(CLI::App& sub, const mfcalib::cli::CommonFlags&) {
  auto f = std::make_shared<MergeFlags>();
  sub.add_option("-o,--output", f->output, "Output folder of the merged report")->required();
  sub.add_option("shards", f->shards, "Shard output folders (each with plan.json and trials.jsonl)")->required();
  return [f]() {
    using namespace mfcalib;
    using namespace mfcalib::validate;
    std::string plan_text;
    std::vector<TrialRecord> records;
    for (const auto& dir : f->shards) {
      const std::string text = readText(fs::path(dir) / "plan.json");
      if (plan_text.empty()) plan_text = text;
      else if (text != plan_text)
        throw Error(fs::path(dir) / "plan.json", "belongs to another validation plan than the first shard");
      const auto r = readJsonLines(fs::path(dir) / "trials.jsonl");
      records.insert(records.end(), r.begin(), r.end());
    }
    const ValidationPlan plan = planFromJson(plan_text, f->shards.front() + "/plan.json");
    const size_t expected = expandPlan(plan).size();
    if (records.size() != expected)
      throw Error("merge: the shards hold " + std::to_string(records.size()) + " trials, the plan has " +
                  std::to_string(expected) + " (a shard is missing or incomplete)");
    writeTextAtomic(fs::path(f->output) / "plan.json", plan_text);
    finish(f->output, records, plan, "mfcalib merge -o " + f->output + " ...", "", {});
    return 0;
  };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("validate", "Accuracy sweeps on simulated captures with exact ground truth", 50, setupValidate);
MFCALIB_REGISTER_COMMAND("merge", "Combine `validate --shard` outputs into one report", 51, setupMerge);
#endif
