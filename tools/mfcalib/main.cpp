// mfcalib: one executable, subcommands registered by the cmd_*.cpp files beside this one.
#include <algorithm>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::cli {
std::vector<CommandInfo>& commandRegistry() {
  static std::vector<CommandInfo> registry;
  return registry;
}
}  // namespace mfcalib::cli

int main(int argc, char** argv) {
  using namespace mfcalib;
  CLI::App app{"mfcalib: targetless LiDAR-camera extrinsic calibration (MFCalib) and a Livox simulator"};
  app.set_version_flag("--version", std::string("mfcalib ") + MFCALIB_VERSION);
  app.require_subcommand(1);
  cli::CommonFlags flags;
  app.add_flag("-q,--quiet", flags.quiet, "No progress output (for scripts)");

  auto& registry = cli::commandRegistry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  cli::RunFn selected;
  std::vector<std::pair<CLI::App*, cli::RunFn>> runs;
  for (auto& cmd : registry) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
    sub->add_flag("-q,--quiet", flags.quiet, "No progress output (for scripts)");
    runs.emplace_back(sub, cmd.setup(*sub, flags));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);  // prints help/version (exit 0) or the parse error (exit 2-ish)
  }
  try {
    for (auto& [sub, run] : runs)
      if (sub->parsed()) return run();
  } catch (const mfcalib::Error& e) {
    std::cerr << "mfcalib: error: " << e.what() << "\n";
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::cerr << "mfcalib: error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kFailure);
  }
  return static_cast<int>(ExitCode::kUsage);
}
