#include "validate/runner.hpp"

#include <fstream>

#include <tbb/global_control.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>

#include "mfcalib/calib/io/progress_text.hpp"
#include "mfcalib/calib/search/sweep_profile.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/sim/scene_population.hpp"
#include "mfcalib/sim/simulate.hpp"

namespace mfcalib::validate {

namespace fs = std::filesystem;

void SimSettings::check() const {
  if (sub_rays < 1) throw Error("simulation: sub_rays must be at least 1");
  if (edge_sub_rays < 0) throw Error("simulation: edge_sub_rays must be at least 0");
  if (camera_width < 16 || camera_height < 16) throw Error("simulation: camera must be at least 16x16 pixels");
  if (samples_per_pixel < 1) throw Error("simulation: samples_per_pixel must be at least 1");
}

std::string SimSettings::tag() const {
  // kSimulatorRevision names the simulator's physics: captures cached by an older one (before the
  // footprint was clipped at BeamModel::tail_sigmas, say) get another folder and are not reused.
  constexpr const char* kSimulatorRevision = "beam-clip-rim";
  const std::string text = std::string(kSimulatorRevision) + "|" + std::to_string(sub_rays) + "|edge" +
                           std::to_string(edge_sub_rays) + "|" + std::to_string(camera_width) + "x" +
                           std::to_string(camera_height) + "|" + std::to_string(samples_per_pixel) + "|" + distortion +
                           "|" + std::to_string(seed) +
                           // Local refinement makes other captures; full keeps the tags it always had.
                           (edge_refinement == sim::EdgeRefinement::kLocal ? "|local" : "");
  std::uint32_t h = 2166136261u;  // FNV-1a, 32 bits is plenty for a folder name
  for (unsigned char c : text) h = (h ^ c) * 16777619u;
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%08x", h);
  return buf;
}

void RunnerOptions::check() const {
  sim.check();
  pipeline.check();
  if (cache_dir.empty()) throw Error("validation: no cache folder for simulated captures");
  if (threads < 0) throw Error("validation: threads must be >= 0");
}

fs::path resolveScene(const std::string& scene, const fs::path& scenes_dir) {
  const fs::path p(scene);
  if (fs::is_directory(p) && fs::exists(p / "capture.yaml")) return {};
  if (fs::is_regular_file(p)) return p;
  const fs::path bundled = scenes_dir / (scene + ".glb");
  if (fs::is_regular_file(bundled)) return bundled;
  throw Error(p, "is neither a scene file, a capture folder, nor a bundled scene in " + scenes_dir.string());
}

namespace {

constexpr const char* kSceneFingerprintFile = "source_scene.fnv";

/// FNV-1a (64 bits) of the scene file's bytes: a cached capture is reused only if it was simulated
/// from these bytes, so that an edited or regenerated scene under the same name is simulated again
/// instead of being judged by its old capture.
std::string sceneFingerprint(const fs::path& scene) {
  std::ifstream in(scene, std::ios::binary);
  if (!in) throw Error(scene, "cannot read the scene to fingerprint it");
  std::uint64_t h = 1469598103934665603ull;
  char buf[1 << 16];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
    if (!in) break;
  }
  char out[24];
  std::snprintf(out, sizeof(out), "%016llx", static_cast<unsigned long long>(h));
  return out;
}

std::string readSmallFile(const fs::path& file) {
  std::ifstream in(file);
  std::string s;
  std::getline(in, s);
  return s;
}

}  // namespace

namespace {

// The cache folder a scene's capture is simulated into (the scene itself for a capture folder).
fs::path sceneCaptureDir(const fs::path& file, const std::string& scene, const std::string& model, double integration_s,
                         const RunnerOptions& o) {
  if (file.empty()) return fs::path(scene);  // an existing capture folder
  char name[256];
  std::snprintf(name, sizeof(name), "%s-%s-%gs-%s", file.stem().string().c_str(), model.c_str(), integration_s,
                o.sim.tag().c_str());
  return o.cache_dir / name;
}

// A population member's cache folder: its parameters and the simulation settings, hashed.
fs::path memberCaptureDir(const sim::PopulationMember& m, const RunnerOptions& o) {
  const std::string text = m.toJson() + "|" + std::to_string(o.sim.sub_rays) + "|edge" +
                           std::to_string(o.sim.edge_sub_rays) + "|" + std::to_string(o.sim.samples_per_pixel) + "|" +
                           o.sim.tag();
  std::uint32_t h = 2166136261u;  // FNV-1a, as SimSettings::tag
  for (unsigned char c : text) h = (h ^ c) * 16777619u;
  char name[256];
  std::snprintf(name, sizeof(name), "pop-%s-%llu-%s-%08x", m.scene.kind.c_str(), static_cast<unsigned long long>(m.seed),
                m.lidar_model.c_str(), h);
  return o.cache_dir / name;
}

}  // namespace

fs::path ensureCapture(const std::string& scene, const std::string& model, double integration_s,
                       const RunnerOptions& o) {
  const fs::path file = resolveScene(scene, o.scenes_dir);
  if (file.empty()) return fs::path(scene);  // an existing capture folder
  const fs::path dir = sceneCaptureDir(file, scene, model, integration_s, o);
  const std::string fingerprint = sceneFingerprint(file);
  // The folder is written whole (simulateCapture), so capture.yaml means a complete capture; it is
  // reused only when it was simulated from the same scene bytes.
  if (fs::exists(dir / "capture.yaml")) {
    if (readSmallFile(dir / kSceneFingerprintFile) == fingerprint) {
      if (o.progress) o.progress("reusing capture " + dir.string());
      return dir;
    }
    if (o.progress) o.progress("the cached capture " + dir.string() + " was simulated from another version of the scene");
  }
  if (o.progress) o.progress("simulating " + file.string() + " (" + model + ", " + std::to_string(integration_s) + " s)");
  sim::SimulateOptions so;
  so.scene = file;
  so.output_dir = dir;
  so.lidar_model = model;
  so.lidar.integration_time_s = integration_s;
  so.lidar.sub_rays = o.sim.sub_rays;
  so.lidar.edge_sub_rays = o.sim.edge_sub_rays;
  so.lidar.edge_refinement = o.sim.edge_refinement;
  so.lidar.seed = o.sim.seed;
  so.camera.width = o.sim.camera_width;
  so.camera.height = o.sim.camera_height;
  so.camera.distortion = o.sim.distortion;
  so.render.samples_per_pixel = o.sim.samples_per_pixel;
  so.render.seed = o.sim.seed;
  so.extra_files = [&](const fs::path& d) { writeTextAtomic(d / kSceneFingerprintFile, fingerprint + "\n"); };
  sim::simulateCapture(so);
  return dir;
}

fs::path ensureMemberCapture(const sim::PopulationMember& m, const RunnerOptions& o) {
  const fs::path dir = memberCaptureDir(m, o);
  const std::string name = dir.filename().string();
  if (fs::exists(dir / "capture.yaml")) {
    if (o.progress) o.progress("reusing capture " + dir.string());
    return dir;
  }
  if (o.progress) {
    char line[256];
    std::snprintf(line, sizeof(line), "simulating population member %llu (%s, %s, %g s)",
                  static_cast<unsigned long long>(m.seed), m.scene.kind.c_str(), m.lidar_model.c_str(),
                  m.integration_time_s);
    o.progress(line);
  }
  const fs::path glb = o.cache_dir / (name + ".glb");
  sim::writeSceneGlb(sim::generateMember(m), glb);
  sim::SimulateOptions base;
  base.lidar.sub_rays = o.sim.sub_rays;
  base.lidar.edge_sub_rays = o.sim.edge_sub_rays;
  base.lidar.edge_refinement = o.sim.edge_refinement;
  base.render.samples_per_pixel = o.sim.samples_per_pixel;
  sim::SimulateOptions so = sim::simulateOptionsFor(m, base);
  so.scene = glb;
  so.output_dir = dir;
  sim::simulateCapture(so);
  return dir;
}

calib::PipelineOptions optionsForConfig(const std::string& config, const calib::PipelineOptions& base) {
  const ConfigSpec c = parseConfig(config);
  calib::PipelineOptions o = base;
  o.calibrator.use_types = {c.depth_continuous, c.depth_discontinuous, c.intensity};
  o.calibrator.beam.enabled = c.beam_correction && base.calibrator.beam.enabled;
  return o;
}

void fillErrors(const Isometry3d& T_initial, const Isometry3d& T_final, const Isometry3d& T_gt, TrialRecord* r) {
  const PoseError e0 = poseError(T_initial, T_gt), e1 = poseError(T_final, T_gt);
  r->initial_rotation_deg = e0.rotation_deg;
  r->initial_translation_cm = e0.translation_cm;
  r->rotation_deg = e1.rotation_deg;
  r->translation_cm = e1.translation_cm;
  const PoseDelta d = poseDelta(T_final, T_gt);
  r->delta = {d.rotation_deg.x(), d.rotation_deg.y(),    d.rotation_deg.z(),
              d.translation_cm.x(), d.translation_cm.y(), d.translation_cm.z()};
}

namespace {

// A capture prepared once for all trials that use it.
struct Prepared {
  std::vector<calib::CalibrationView> views;
  calib::VerdictProfileChoice profile;  ///< chosen from the capture, as the pipeline chooses it
  Isometry3d T_gt = Isometry3d::Identity();
  std::string error;  ///< non-empty when the capture could not be prepared
};

// The folder a trial's capture lives in, known before it is simulated (trials that share it share
// one simulation and one preparation), and what it is simulated from (the scene file, the member,
// the capture folder itself).
struct PlannedCapture {
  std::string dir, source;
};
PlannedCapture plannedCapture(const TrialSpec& t, const ValidationPlan& plan, const RunnerOptions& o) {
  try {
    if (t.study == kPopulationStudy)
      return {memberCaptureDir(sim::drawMember(plan.population.options, t.member_seed), o).string(), t.scene};
    const fs::path file = resolveScene(t.scene, o.scenes_dir);
    std::error_code ec;
    const fs::path source = file.empty() ? fs::path(t.scene) : fs::weakly_canonical(file, ec);
    return {sceneCaptureDir(file, t.scene, t.lidar_model, t.integration_s, o).string(), ec ? file.string() : source.string()};
  } catch (const Error&) {
    const std::string key = "!" + t.scene + "|" + t.lidar_model + "|" + std::to_string(t.integration_s);
    return {key, key};  // fails again, with its error, below
  }
}

// Simulates (or reuses) a trial's capture and prepares it (edges, verdict profile); a capture that
// fails is a Prepared with the error.
Prepared prepareCapture(const TrialSpec& t, const ValidationPlan& plan, const RunnerOptions& o) {
  Prepared p;
  try {
    const std::string dir = t.study == kPopulationStudy
                                ? ensureMemberCapture(sim::drawMember(plan.population.options, t.member_seed), o).string()
                                : ensureCapture(t.scene, t.lidar_model, t.integration_s, o).string();
    Capture capture = loadCapture(readCaptureManifest(dir), calib::pipelineLoadOptions(o.pipeline));
    if (!capture.ground_truth) throw Error(fs::path(dir), "capture has no ground truth: it cannot be validated");
    p.T_gt = capture.ground_truth->T_camera_lidar;
    const Image8 image = readImage8(capture.manifest.resolve(capture.manifest.image));
    std::vector<std::string> warnings;
    std::vector<calib::StageTiming> timings;
    if (o.progress) o.progress("extracting edges of " + dir);
    p.views.push_back(calib::prepareView(capture, image, o.pipeline, &warnings, &timings));
    p.profile = calib::chooseVerdictProfile(std::vector<const Capture*>{&capture}, o.pipeline.verdict_profile,
                                            o.pipeline.lidar_edges.spherical.image.ring_field);
  } catch (const Error& e) {
    p.error = e.what();
  }
  return p;
}

}  // namespace

std::vector<TrialRecord> runTrials(const std::vector<TrialSpec>& trials, const ValidationPlan& plan,
                                   const RunnerOptions& o) {
  o.check();
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);

  // Studies share trials (the main table's "all" runs are also the beam study's "all" runs): each
  // distinct trial runs once and is copied.
  std::vector<size_t> first_of(trials.size()), unique;
  {
    std::map<std::string, size_t> seen;
    for (size_t i = 0; i < trials.size(); ++i) {
      TrialSpec s = trials[i];
      s.study.clear();
      const auto [it, inserted] = seen.emplace(s.key() + "|" + std::to_string(s.seed), i);
      first_of[i] = it->second;
      if (inserted) unique.push_back(i);
    }
  }
  // The distinct trials grouped by capture folder, in the order of their first trial.
  std::vector<std::vector<size_t>> groups;
  {
    std::map<std::string, size_t> group_of;
    std::map<std::string, std::string> source_of;  // folder -> what is simulated into it
    for (const size_t i : unique) {
      const PlannedCapture c = plannedCapture(trials[i], plan, o);
      // Two scene files of one name in different folders would share a cache folder (it is named
      // by the file's stem): one would be judged on the other's capture.
      const auto [known, first] = source_of.emplace(c.dir, c.source);
      if (!first && known->second != c.source)
        throw Error("validation: the scenes " + known->second + " and " + c.source + " would share the cache folder " + c.dir +
                    " (same file name): rename one");
      const auto [it, inserted] = group_of.emplace(c.dir, groups.size());
      if (inserted) groups.emplace_back();
      groups[it->second].push_back(i);
    }
  }
  std::mutex progress_mutex;
  RunnerOptions lo = o;  // progress lines from captures prepared side by side, one at a time
  if (o.progress)
    lo.progress = [&](const std::string& line) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      o.progress(line);
    };

  // Each capture is simulated (or reused) and prepared, then its trials run; captures run side by
  // side, so one capture's serial stretches (writing its files, image edges) overlap another's
  // parallel ones instead of idling a core. Isolated: a thread waiting inside a capture's parallel
  // loops takes only that capture's work, so no more captures are in flight than threads. Every
  // record depends on its capture and start alone, not on the schedule.
  std::vector<TrialRecord> records(trials.size());
  size_t done = 0;
  const auto runOne = [&](size_t i, const Prepared& p) {
    TrialRecord& r = records[i];
    r.spec = trials[i];
    const auto start = std::chrono::steady_clock::now();
    if (!p.error.empty()) {
      r.reason = p.error;
    } else {
      try {
        const Isometry3d T0 = applyPerturbation(p.T_gt, makePerturbation(r.spec.perturb_deg, r.spec.perturb_cm / 100.0,
                                                                          r.spec.seed));
        // The options `mfcalib calibrate` would use on this capture: the verdict profile included.
        calib::PipelineOptions po = optionsForConfig(r.spec.config, o.pipeline);
        calib::applyVerdictProfile(p.profile.profile, &po.calibrator);
        r.verdict_profile = calib::verdictProfileName(p.profile.profile);
        std::string log;
        const calib::ProgressFn narrate =
            o.trial_log_dir.empty() ? calib::ProgressFn() : calib::progressLines([&log](const std::string& m) { log += m + "\n"; });
        const calib::CalibrationResult res = calib::calibrate(p.views, T0, po.calibrator, narrate);
        if (!o.trial_log_dir.empty()) {
          log += "result: " + std::string(res.converged ? "converged" : "not converged") + ": " + res.reason + "\n";
          writeTextAtomic(o.trial_log_dir / r.spec.logFileName(), log);
        }
        r.ran = true;
        r.calibrator_converged = res.converged;
        r.reason = res.reason;
        r.iterations = res.iterations;
        r.offset_share = res.offset_share;
        r.equally_good_runs = res.equally_good_runs;
        r.equally_good_rotation_deg = res.equally_good_rotation_deg;
        for (int k = 0; k < 3; ++k) {
          const auto u = static_cast<std::size_t>(k);
          r.equally_good_translation_cm[u] = res.equally_good_translation_cm[k];
          r.refine_shift[u] = res.refine_shift_rotation_deg[k];
          r.refine_shift[u + 3] = res.refine_shift_translation_cm[k];
        }
        for (int k = 0; k < calib::kNumEdgeTypes; ++k) {
          r.edge_points[k] = static_cast<int>(res.per_type[k].edge_points);
          r.matches[k] = static_cast<int>(res.per_type[k].matches);
        }
        fillErrors(T0, res.T_camera_lidar, p.T_gt, &r);
        for (int a = 0; a < 3; ++a) {
          const auto u = static_cast<std::size_t>(a);
          r.sigma[u] = res.reported_sigma_rotation_deg[a];
          r.sigma[u + 3] = res.reported_sigma_translation_cm[a];
          r.sigma_hessian[u] = res.sigma_rotation_deg[a];
          r.sigma_hessian[u + 3] = res.sigma_translation_cm[a];
          r.sigma_jackknife[u] = res.jackknife_sigma_rotation_deg[a];
          r.sigma_jackknife[u + 3] = res.jackknife_sigma_translation_cm[a];
          r.sigma_edge_bias[u] = res.edge_bias_sigma_rotation_deg[a];
          r.sigma_edge_bias[u + 3] = res.edge_bias_sigma_translation_cm[a];
        }
        r.worst_direction_ratio = res.worst_direction_ratio;
        r.match_fraction = res.match_fraction;
        r.residual_variance = res.residual_variance;
        double sq = 0.0;
        std::size_t n = 0;
        for (const auto& t : res.per_type) {
          sq += t.residual_rms_px * t.residual_rms_px * static_cast<double>(t.matches);
          n += t.matches;
        }
        r.rms_px = n ? std::sqrt(sq / static_cast<double>(n)) : 0.0;
        r.warnings = res.warnings;
        const ErrorBounds bounds = convergedBounds(plan, r.spec);
        r.converged = res.converged && r.rotation_deg <= bounds.rotation_deg && r.translation_cm <= bounds.translation_cm;
      } catch (const Error& e) {
        r.reason = e.what();
      }
    }
    r.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      char line[512];
      std::snprintf(line, sizeof(line), "[%zu/%zu] %s %s trial %d: %s, %.3f deg / %.2f cm", ++done, unique.size(),
                    r.spec.scene.c_str(), r.spec.config.c_str(), r.spec.trial,
                    r.converged ? "converged" : r.calibrator_converged ? "ACCEPTED beyond the bounds" : (r.ran ? "NOT converged" : "error"), r.rotation_deg, r.translation_cm);
      o.progress(line);
    }
  };
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, groups.size(), 1),
      [&](const tbb::blocked_range<size_t>& range) {
        for (size_t g = range.begin(); g != range.end(); ++g)
          tbb::this_task_arena::isolate([&] {
            const Prepared p = prepareCapture(trials[groups[g].front()], plan, lo);
            tbb::parallel_for(size_t(0), groups[g].size(), [&](size_t k) { runOne(groups[g][k], p); });
          });
      },
      tbb::simple_partitioner());
  for (size_t i = 0; i < trials.size(); ++i)
    if (first_of[i] != i) {
      records[i] = records[first_of[i]];
      records[i].spec = trials[i];
    }
  return records;
}

}  // namespace mfcalib::validate
