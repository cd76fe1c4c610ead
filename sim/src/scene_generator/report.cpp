// Text and JSON forms of the edge analysis (the CLI prints them; docs/scenes.md quotes them).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim {
namespace {
nlohmann::json classJson(const EdgeClassStats& c) { return {{"edges", c.edges}, {"length_m", c.length_m}}; }
}  // namespace

std::string edgeStatsJson(const SceneEdgeStats& s) {
  nlohmann::json j;
  j["crease_convex"] = classJson(s.crease_convex);
  j["crease_concave"] = classJson(s.crease_concave);
  j["silhouette"] = classJson(s.silhouette);
  j["texture"] = classJson(s.texture);
  j["narrow"] = classJson(s.narrow);
  j["crease_length_m"] = s.creaseLength();
  j["total_length_m"] = s.totalLength();
  j["samples"] = s.samples;
  j["samples_in_view"] = s.samples_in_view;
  j["constraint_eigenvalues"] = std::vector<double>(s.constraint_eigenvalues.data(), s.constraint_eigenvalues.data() + 6);
  j["constrained_dof"] = s.constrained_dof;
  j["seconds"] = s.seconds;
  return j.dump(2) + "\n";
}

std::string formatEdgeStats(const SceneEdgeStats& s) {
  std::ostringstream os;
  char line[160];
  const double total = std::max(1e-9, s.totalLength());
  auto row = [&](const char* name, const EdgeClassStats& c) {
    std::snprintf(line, sizeof(line), "  %-16s %5zu edges %8.1f m  %5.1f%%\n", name, c.edges, c.length_m,
                  100.0 * c.length_m / total);
    os << line;
  };
  os << "edge mix in view of the LiDAR and the camera:\n";
  row("crease convex", s.crease_convex);
  row("crease concave", s.crease_concave);
  row("silhouette", s.silhouette);
  row("texture", s.texture);
  std::snprintf(line, sizeof(line), "  (narrow steps, not counted: %.1f m)\n", s.narrow.length_m);
  os << line;
  std::snprintf(line, sizeof(line), "  constrained DoF: %d of 6 (weakest normalised eigenvalue %.2e)\n",
                s.constrained_dof, s.constraint_eigenvalues(0));
  os << line;
  return os.str();
}

}  // namespace mfcalib::sim
