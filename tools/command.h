// How a subcommand of `palletlab` is declared: each verb lives in tools/<verb>.cpp and adds its
// CLI11 subcommand (options with defaults and units) plus the function that runs it. main.cpp
// parses, sets up logging, runs the chosen verb and turns exceptions into
// "palletlab <verb>: <message>" with a non-zero exit.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace palletlab::tools {

struct Command {
  CLI::App* app = nullptr;    // the subcommand, owned by the parent CLI::App
  std::function<void()> run;  // runs the verb once its options are parsed; throws on failure
};

Command AddRunCommand(CLI::App& parent);
Command AddModelsCommand(CLI::App& parent);
Command AddSceneCommand(CLI::App& parent);
Command AddDatasetCommand(CLI::App& parent);
Command AddRenderCommand(CLI::App& parent);
Command AddCalibrateCommand(CLI::App& parent);
Command AddPrimitivesCommand(CLI::App& parent);
Command AddStereoCommand(CLI::App& parent);
Command AddRecognizeCommand(CLI::App& parent);
Command AddScoreCommand(CLI::App& parent);
Command AddBenchCommand(CLI::App& parent);
Command AddExperimentCommand(CLI::App& parent);
Command AddCircleSheetsCommand(CLI::App& parent);

// The text of `palletlab --version`: our version and every library linked, with its version.
std::string VersionText();

}  // namespace palletlab::tools
