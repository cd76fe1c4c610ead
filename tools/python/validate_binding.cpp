// mfcalib.validate: a validation sweep (plan.hpp) run in this process, returning its trial records
// and, unless sharded, writing the same report folder as `mfcalib validate`. Without the GIL.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include "mfcalib/calib/io/config.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "validate/beam_section.hpp"
#include "validate/report.hpp"
#include "validate/runner.hpp"

namespace mfcalib::py_binding {

namespace py = pybind11;

namespace {

struct ValidateArgs {
  validate::ValidationPlan plan;
  validate::SimSettings sim;
  std::string output, cache, scenes_dir, shard, config_yaml;
  int threads = 0;
};

/// {"records": [...], "report": "OUT/report.md" or "", "figures_drawn": bool, "figures_note": "..."}.
std::string validateJson(ValidateArgs a) {
  using namespace validate;
  namespace fs = std::filesystem;
  RunnerOptions ro;
  ro.scenes_dir = a.scenes_dir;
  ro.cache_dir = !a.cache.empty() ? fs::path(a.cache) : fs::path(a.output) / "captures";
  ro.sim = a.sim;
  ro.threads = a.threads;
  ValidationPlan& plan = a.plan;
  plan.calibrator_config = a.config_yaml;
  if (!plan.calibrator_config.empty()) {
    calib::applyConfigText(plan.calibrator_config, "config", &ro.pipeline);
  }
  plan.check();
  ro.check();
  const auto [si, sn] = a.shard.empty() ? std::make_pair(0, 1) : parseShard(a.shard);
  const auto records = runTrials(selectShard(expandPlan(plan), si, sn), plan, ro);
  nlohmann::json out;
  out["records"] = nlohmann::json::array();
  std::string jsonl;
  for (const auto& r : records) {
    jsonl += toJsonLine(r);
    out["records"].push_back(nlohmann::json::parse(toJsonLine(r)));
  }
  out["report"] = "";
  out["figures_drawn"] = false;
  out["figures_note"] = "";
  if (a.output.empty()) return out.dump();
  const fs::path dir(a.output);
  writeTextAtomic(dir / "plan.json", planToJson(plan));
  writeTextAtomic(dir / "trials.jsonl", jsonl);
  if (sn > 1) return out.dump();  // a shard: `mfcalib merge` writes the report
  ReportContext ctx;
  ctx.command = "mfcalib.validate(...) (Python)";
  ctx.configuration = planToJson(plan);
  if (plan.beam_study) ctx.extra_markdown = beamSection(plan, ro, dir, &ctx.extra_figures);
  const ReportSummary s = writeReport(dir, orderLikePlan(records, plan), plan, ctx);
  out["report"] = (dir / "report.md").string();
  out["figures_drawn"] = s.figures_drawn;
  out["figures_note"] = s.figures_note;
  return out.dump();
}

}  // namespace

void registerValidate(py::module_& m) {
  m.def("_validate", [](const std::vector<std::string>& scenes, const std::string& output, const std::string& cache,
                        const std::string& scenes_dir, const std::vector<std::string>& lidar_models,
                        const std::vector<std::string>& configs, int trials, double time_s, double perturb_deg,
                        double perturb_cm, std::uint64_t seed, double max_rotation_deg, double max_translation_cm,
                        bool ablation, bool beam, bool basin, bool time_sweep, int sub_rays, int edge_sub_rays, int width,
                        int height, int samples_per_pixel, std::uint64_t sim_seed, const std::string& config,
                        const std::string& shard, int threads) {
    ValidateArgs a;
    a.plan.scenes = scenes;
    a.plan.lidar_models = lidar_models;
    a.plan.configs = configs;
    a.plan.trials = trials;
    a.plan.integration_s = time_s;
    a.plan.perturb_deg = perturb_deg;
    a.plan.perturb_cm = perturb_cm;
    a.plan.seed = seed;
    a.plan.max_rotation_deg = max_rotation_deg;
    a.plan.max_translation_cm = max_translation_cm;
    a.plan.ablation = ablation;
    a.plan.beam_study = beam;
    a.plan.basin = basin;
    a.plan.time_sweep = time_sweep;
    a.sim.sub_rays = sub_rays;
    a.sim.edge_sub_rays = edge_sub_rays;
    a.sim.camera_width = width;
    a.sim.camera_height = height;
    a.sim.samples_per_pixel = samples_per_pixel;
    a.sim.seed = sim_seed;
    a.output = output;
    a.cache = cache;
    a.scenes_dir = scenes_dir;
    a.config_yaml = config;
    a.shard = shard;
    a.threads = threads;
    py::gil_scoped_release release;
    return validateJson(a);
  });
}

}  // namespace mfcalib::py_binding
