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

std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

void rethrowAsUsage(const std::function<void()>& check) {
  try {
    check();
  } catch (const Error& e) {
    throw Error(e.what(), ExitCode::kUsage);
  }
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
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line, exit 2 (docs/calibrator.md), whatever CLI11's own code for the kind of mistake.
    std::cerr << "mfcalib: usage error: " << cli::oneLine(e.what()) << " (see mfcalib --help)\n";
    return static_cast<int>(ExitCode::kUsage);
  }
  try {
    for (auto& [sub, run] : runs)
      if (sub->parsed()) return run();
  } catch (const mfcalib::Error& e) {
    std::cerr << "mfcalib: " << (e.code() == ExitCode::kUsage ? "usage error: " : "error: ") << cli::oneLine(e.what())
              << "\n";
    return static_cast<int>(e.code());
  } catch (const std::bad_alloc&) {
    // The libraries turn this into a message naming the file they were reading; what is left is
    // the work itself.
    std::cerr << "mfcalib: error: not enough memory for this run\n";
    return static_cast<int>(ExitCode::kFailure);
  } catch (const std::exception& e) {
    std::cerr << "mfcalib: error: " << cli::oneLine(e.what()) << "\n";
    return static_cast<int>(ExitCode::kFailure);
  }
  return static_cast<int>(ExitCode::kUsage);
}
