#include "validate/figures.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"

extern char** environ;

namespace mfcalib::validate {

namespace fs = std::filesystem;

PlotterOptions PlotterOptions::fromEnvironment() {
  PlotterOptions o;
  const char* py = std::getenv("MFCALIB_PYTHON");
  o.python = py && *py ? py : MFCALIB_PYTHON_EXECUTABLE;
  const char* script = std::getenv("MFCALIB_PLOTTER");
  o.script = script && *script ? fs::path(script) : fs::path(MFCALIB_PLOTTER_SCRIPT);
  return o;
}

namespace {

// Runs argv without a shell (paths may hold spaces); returns the exit status (-1: could not start)
// and the combined output.
int run(const std::vector<std::string>& argv, std::string* output) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return -1;
  }
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof(buf))) > 0;) output->append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string lastLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  const auto p = s.rfind('\n');
  return p == std::string::npos ? s : s.substr(p + 1);
}

}  // namespace

FigureOutcome drawFigures(const fs::path& out, const std::vector<FigureSpec>& figures, const PlotterOptions& plotter) {
  FigureOutcome o;
  if (figures.empty()) {
    o.drawn = true;
    return o;
  }
  nlohmann::ordered_json j;
  j["format"] = "mfcalib-figures/1";
  j["figures"] = nlohmann::json::array();
  for (const auto& f : figures)
    j["figures"].push_back({{"kind", f.kind}, {"title", f.title}, {"data", f.data}, {"output", f.output},
                            {"study", f.study}, {"x", f.x}, {"log_x", f.log_x}});
  const fs::path manifest = out / "figures.json";
  writeTextAtomic(manifest, j.dump(2) + "\n");
  if (!fs::exists(plotter.script)) {
    o.message = "the plotter " + plotter.script.string() + " is missing";
    return o;
  }
  std::string text;
  const int rc = run({plotter.python, plotter.script.string(), manifest.string()}, &text);
  // plots.py exits 3 when matplotlib (or numpy) cannot be imported, and says which.
  if (rc == -1) o.message = plotter.python + " cannot be run: no figures drawn";
  else if (rc == 3) o.message = lastLine(text);
  else if (rc != 0) o.message = "the plotter failed (exit " + std::to_string(rc) + "): " + lastLine(text);
  if (rc != 0) return o;
  o.drawn = true;
  for (const auto& f : figures) o.files.push_back(out / f.output);
  return o;
}

}  // namespace mfcalib::validate
