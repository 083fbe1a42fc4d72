// The `palletlab` command: one executable, one subcommand per verb (tools/<verb>.cpp).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "tools/command.h"
#include "tools/number_checks.h"

namespace {

// Libraries log through spdlog's default logger; send it to stderr so stdout carries only what
// a command prints as its result.
void SetUpLogging(const std::string& level) {
  auto logger = spdlog::stderr_color_mt("palletlab");
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(level));
}

// The first word that is neither an option nor an option's value, if it names no subcommand.
// CLI11 would report it only as "a subcommand is required", which does not say what was wrong.
std::string UnknownVerb(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word == "--log-level") {
      ++i;
      continue;
    }
    if (word.starts_with("-")) continue;
    for (const CLI::App* sub : app.get_subcommands({})) {
      if (sub->get_name() == word) return "";
    }
    return word;
  }
  return "";
}

std::string SubcommandList(const CLI::App& app) {
  std::string list;
  for (const CLI::App* sub : app.get_subcommands({})) {
    list += (list.empty() ? "" : ", ") + sub->get_name();
  }
  return list;
}

std::string ChosenVerb(const CLI::App& app) {
  const auto chosen = app.get_subcommands();
  return chosen.empty() ? std::string() : chosen.front()->get_name();
}

}  // namespace

int main(int argc, char** argv) {
  using palletlab::tools::Command;
  CLI::App app{
      "palletlab: ray-traced stereo pairs of CAD parts on a pallet with exact ground truth, and "
      "their recognition (DIAC thesis pipeline), scored against that truth.",
      "palletlab"};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       palletlab::tools::VersionText,
                       "Print the version of palletlab and of every library linked, then exit");
  std::string log_level = "info";
  app.add_option("--log-level",
                 log_level,
                 "Logging to stderr: trace, debug, info, warn, error, critical, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();

  std::vector<Command> commands = {palletlab::tools::AddRunCommand(app),
                                   palletlab::tools::AddModelsCommand(app),
                                   palletlab::tools::AddSceneCommand(app),
                                   palletlab::tools::AddDatasetCommand(app),
                                   palletlab::tools::AddRenderCommand(app),
                                   palletlab::tools::AddCalibrateCommand(app),
                                   palletlab::tools::AddPrimitivesCommand(app),
                                   palletlab::tools::AddStereoCommand(app),
                                   palletlab::tools::AddRecognizeCommand(app),
                                   palletlab::tools::AddScoreCommand(app),
                                   palletlab::tools::AddBenchCommand(app),
                                   palletlab::tools::AddExperimentCommand(app),
                                   palletlab::tools::AddCircleSheetsCommand(app)};

  palletlab::tools::GuardNumericOptions(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (const std::string unknown = UnknownVerb(app, argc, argv); !unknown.empty()) {
      std::cerr << "palletlab: unknown command '" << unknown
                << "' (commands: " << SubcommandList(app)
                << ")\nRun 'palletlab --help' for the commands.\n";
      return 2;
    }
    const std::string verb = ChosenVerb(app);
    const std::string who = verb.empty() ? "palletlab" : "palletlab " + verb;
    std::cerr << who << ": " << e.what() << "\nRun '" << who << " --help' for the options.\n";
    return 2;
  }

  SetUpLogging(log_level);
  const std::string verb = ChosenVerb(app);
  for (const Command& command : commands) {
    if (command.app->get_name() != verb) continue;
    try {
      command.run();
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "palletlab " << verb << ": " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "palletlab: no command chosen\n";
  return 2;
}
