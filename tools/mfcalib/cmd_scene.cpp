// mfcalib scene: write a procedural calibration scene (.glb) and report its edge mix, or show one
// population member (its parameters as JSON, and its scene with -o).
// Thin: flags -> SceneGeneratorOptions | drawMember() -> generateScene() -> writeSceneGlb() [+ analyzeEdges()].
#if defined(MFCALIB_HAVE_SIM)
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "command.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/scene_generator.hpp"
#include "population_flags.hpp"

namespace {

namespace fs = std::filesystem;
using mfcalib::Error;
using mfcalib::ExitCode;

struct SceneFlags {
  std::string kind;
  std::string output;
  mfcalib::sim::SceneGeneratorOptions options;
  bool list = false, all = false, bundled = false, edges = false;
  std::string edges_json;
  mfcalib::cli::PopulationFlags population;
  std::vector<CLI::Option*> member_owned;  ///< flags a population member sets itself
};

void report(const SceneFlags& f, const mfcalib::sim::GeneratedScene& scene, bool quiet) {
  if (!f.edges && f.edges_json.empty()) return;
  const mfcalib::sim::SceneEdgeStats st = mfcalib::sim::analyzeEdges(scene);
  if (!quiet || f.edges_json.empty()) std::cout << mfcalib::sim::formatEdgeStats(st);
  if (!f.edges_json.empty()) {
    fs::path out = f.edges_json;
    if (f.all || f.bundled) out = fs::path(f.edges_json) / (scene.options.kind + ".edges.json");
    mfcalib::writeTextAtomic(out, mfcalib::sim::edgeStatsJson(st));
  }
}

/// The written file's summary line; on stderr when stdout carries a member's JSON.
void printWritten(const mfcalib::sim::SceneWriteResult& r, const mfcalib::sim::SceneGeneratorOptions& o, std::FILE* to) {
  std::fprintf(to, "%s: %s seed %llu, %.2f MB, %zu triangles, %zu meshes, %zu materials, %zu textures\n",
               r.file.string().c_str(), o.kind.c_str(), static_cast<unsigned long long>(o.seed),
               static_cast<double>(r.bytes) / 1e6, r.triangles, r.meshes, r.materials, r.textures);
}

void writeOne(const SceneFlags& f, const mfcalib::sim::SceneGeneratorOptions& o, const fs::path& file, bool quiet) {
  const mfcalib::sim::GeneratedScene scene = mfcalib::sim::generateScene(o);
  printWritten(mfcalib::sim::writeSceneGlb(scene, file), o, stdout);
  report(f, scene, quiet);
}

/// A population member: its JSON on stdout, its scene in -o when given.
int showMember(const SceneFlags& f, bool quiet) {
  if (!f.kind.empty() || f.all || f.bundled)
    throw Error("a population member names its own kind: give no KIND, --all or --bundled", ExitCode::kUsage);
  for (const CLI::Option* opt : f.member_owned)
    if (opt->count() > 0)
      throw Error(opt->get_name() + " is set by the population member; leave it out", ExitCode::kUsage);
  const mfcalib::sim::PopulationMember m = f.population.member();
  std::cout << m.toJson() << std::flush;
  if (f.output.empty() && !f.edges && f.edges_json.empty()) return 0;
  const mfcalib::sim::GeneratedScene scene = mfcalib::sim::generateMember(m);
  if (!f.output.empty()) {
    if (fs::path(f.output).extension() != ".glb")
      throw Error(fs::path(f.output), "the scene is written as glTF binary: use a .glb name", ExitCode::kUsage);
    printWritten(mfcalib::sim::writeSceneGlb(scene, f.output), m.scene, stderr);
  }
  report(f, scene, quiet);
  return 0;
}

mfcalib::cli::RunFn setupScene(CLI::App& sub, const mfcalib::cli::CommonFlags& common) {
  auto f = std::make_shared<SceneFlags>();
  sub.add_option("kind", f->kind, "Scene kind (see --list)");
  sub.add_option("-o,--output", f->output, "Output .glb file (with --all: a folder, one KIND.glb each)");
  f->member_owned = {
      sub.add_option("--seed", f->options.seed, "Random seed: another seed, another arrangement of the same kind")
          ->capture_default_str(),
      sub.add_option("--size", f->options.size, "Layout scale, 0.8-1.25 (room/street extent)")->capture_default_str(),
      sub.add_option("--texture-size", f->options.texture_size, "Texels along posters, signs and tiles (64-1024)")
          ->capture_default_str()};
  sub.add_flag("--list", f->list, "List the kinds with a one-line description");
  sub.add_flag("--all", f->all, "Write every kind into the folder given by -o");
  sub.add_flag("--bundled", f->bundled, "Write the bundled kinds (scenes/, seed 1 by default) into the folder -o");
  sub.add_flag("--edges", f->edges, "Print the edge mix (creases, silhouettes, texture) seen by the rig");
  sub.add_option("--edges-json", f->edges_json, "Write the edge mix as JSON (with --all or --bundled: a folder)");
  f->population.add(sub);
  const mfcalib::cli::CommonFlags* flags = &common;
  return [f, flags]() {
    if (f->list) {
      for (const auto& k : mfcalib::sim::sceneKinds())
        std::printf("%-13s %s\n%-13s   edge mix: %s%s\n", k.name.c_str(), k.description.c_str(), "", k.edge_mix.c_str(),
                    k.bundled ? " (bundled)" : "");
      return 0;
    }
    if (f->population.active()) return showMember(*f, flags->quiet);
    if (f->output.empty()) throw Error("give -o FILE.glb (or --list)", ExitCode::kUsage);
    if (f->all || f->bundled) {
      if (!f->kind.empty()) throw Error("give either KIND or --all / --bundled, not both", ExitCode::kUsage);
      for (const auto& k : mfcalib::sim::sceneKinds()) {
        if (f->bundled && !k.bundled) continue;
        mfcalib::sim::SceneGeneratorOptions o = f->options;
        o.kind = k.name;
        mfcalib::cli::rethrowAsUsage([&] { o.check(); });
        writeOne(*f, o, fs::path(f->output) / (k.name + ".glb"), flags->quiet);
      }
      return 0;
    }
    if (f->kind.empty()) throw Error("give a scene KIND (see --list)", ExitCode::kUsage);
    if (fs::path(f->output).extension() != ".glb")
      throw Error(fs::path(f->output), "the scene is written as glTF binary: use a .glb name", ExitCode::kUsage);
    std::error_code ec;
    if (fs::is_directory(fs::path(f->output), ec))
      throw Error(fs::path(f->output), "is a folder: give the name of the .glb file to write", ExitCode::kUsage);
    mfcalib::sim::SceneGeneratorOptions o = f->options;
    o.kind = f->kind;
    mfcalib::cli::rethrowAsUsage([&] { o.check(); });
    writeOne(*f, o, f->output, flags->quiet);
    return 0;
  };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("scene", "Generate a procedural calibration scene (.glb) with a sensor rig", 20, setupScene);
#endif
