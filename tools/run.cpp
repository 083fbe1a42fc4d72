// `palletlab run`: the main job on a built-in default. It runs as much of the loop of DESIGN §1
// (generate → recognise → score → report) as the project has built, and says which stages are
// still missing.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "tools/command.h"

namespace palletlab::tools {
namespace {

struct RunOptions {
  std::string out_dir = "palletlab-out";
};

void Run(const RunOptions& options) {
  const std::filesystem::path out(options.out_dir);
  std::filesystem::create_directories(out);
  std::cout << "palletlab run: output folder " << std::filesystem::absolute(out).string() << "\n"
            << "  generate   not built yet (sim issue)\n"
            << "  recognise  not built yet (recog issues)\n"
            << "  score      not built yet (scoring issue)\n";
}

}  // namespace

Command AddRunCommand(CLI::App& parent) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* app = parent.add_subcommand(
      "run", "The main job: generate the built-in default dataset, recognise it, score it, report");
  app->add_option("--out", options->out_dir, "Output folder (created if missing)")
      ->capture_default_str();
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
