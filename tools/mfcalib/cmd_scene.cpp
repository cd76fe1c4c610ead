// mfcalib scene: write a procedural calibration scene (.glb) and report its edge mix.
// Thin: flags -> SceneGeneratorOptions -> generateScene() -> writeSceneGlb() [+ analyzeEdges()].
#if defined(MFCALIB_HAVE_SIM)
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/scene_generator.hpp"

namespace {

namespace fs = std::filesystem;
using mfcalib::Error;
using mfcalib::ExitCode;

struct SceneFlags {
  std::string kind;
  std::string output;
  mfcalib::sim::SceneGeneratorOptions options;
  bool list = false, all = false, edges = false;
  std::string edges_json;
};

void writeOne(const SceneFlags& f, const mfcalib::sim::SceneGeneratorOptions& o, const fs::path& file, bool quiet) {
  const mfcalib::sim::GeneratedScene scene = mfcalib::sim::generateScene(o);
  const mfcalib::sim::SceneWriteResult r = mfcalib::sim::writeSceneGlb(scene, file);
  std::printf("%s: %s seed %llu, %.2f MB, %zu triangles, %zu meshes, %zu materials, %zu textures\n",
              r.file.string().c_str(), o.kind.c_str(), static_cast<unsigned long long>(o.seed),
              static_cast<double>(r.bytes) / 1e6, r.triangles, r.meshes, r.materials, r.textures);
  if (!f.edges && f.edges_json.empty()) return;
  const mfcalib::sim::SceneEdgeStats st = mfcalib::sim::analyzeEdges(scene);
  if (!quiet || f.edges_json.empty()) std::cout << mfcalib::sim::formatEdgeStats(st);
  if (!f.edges_json.empty()) {
    fs::path out = f.edges_json;
    if (f.all) out = fs::path(f.edges_json) / (o.kind + ".edges.json");
    mfcalib::writeTextAtomic(out, mfcalib::sim::edgeStatsJson(st));
  }
}

mfcalib::cli::RunFn setupScene(CLI::App& sub, const mfcalib::cli::CommonFlags& common) {
  auto f = std::make_shared<SceneFlags>();
  sub.add_option("kind", f->kind, "Scene kind (see --list)");
  sub.add_option("-o,--output", f->output, "Output .glb file (with --all: a folder, one KIND.glb each)");
  sub.add_option("--seed", f->options.seed, "Random seed: another seed, another arrangement of the same kind")
      ->capture_default_str();
  sub.add_option("--size", f->options.size, "Layout scale, 0.8-1.25 (room/street extent)")->capture_default_str();
  sub.add_option("--texture-size", f->options.texture_size, "Texels along posters, signs and tiles (64-1024)")
      ->capture_default_str();
  sub.add_flag("--list", f->list, "List the kinds with a one-line description");
  sub.add_flag("--all", f->all, "Write every kind into the folder given by -o");
  sub.add_flag("--edges", f->edges, "Print the edge mix (creases, silhouettes, texture) seen by the rig");
  sub.add_option("--edges-json", f->edges_json, "Write the edge mix as JSON (with --all: a folder)");
  const mfcalib::cli::CommonFlags* flags = &common;
  return [f, flags]() {
    if (f->list) {
      for (const auto& k : mfcalib::sim::sceneKinds())
        std::printf("%-11s %s\n%-11s   edge mix: %s\n", k.name.c_str(), k.description.c_str(), "", k.edge_mix.c_str());
      return 0;
    }
    if (f->output.empty()) throw Error("give -o FILE.glb (or --list)", ExitCode::kUsage);
    if (f->all) {
      if (!f->kind.empty()) throw Error("give either KIND or --all, not both", ExitCode::kUsage);
      for (const auto& k : mfcalib::sim::sceneKinds()) {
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
