// The `palletlab` command as a user meets it: help, version, and clear failures.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunPalletlab;

TEST(PalletlabCommand, HelpListsTheSubcommands) {
  const auto result = RunPalletlab("--help");
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("run"));
  EXPECT_THAT(result.out, HasSubstr("--log-level"));
}

TEST(PalletlabCommand, EverySubcommandHasHelp) {
  for (const char* verb : {"run",
                           "models",
                           "scene",
                           "dataset",
                           "render",
                           "calibrate",
                           "primitives",
                           "stereo",
                           "recognize",
                           "score",
                           "experiment",
                           "bench"}) {
    const auto result = RunPalletlab(std::string(verb) + " --help");
    EXPECT_EQ(result.exit_code, 0) << verb << ": " << result.err;
    EXPECT_THAT(result.out, HasSubstr("Usage: palletlab " + std::string(verb))) << verb;
    EXPECT_THAT(result.err, Not(HasSubstr("error"))) << verb;
  }
}

TEST(PalletlabCommand, VersionNamesEveryLinkedLibrary) {
  const auto result = RunPalletlab("--version");
  EXPECT_EQ(result.exit_code, 0) << result.err;
  for (const char* library : {"palletlab",
                              "Embree",
                              "assimp",
                              "tinygltf",
                              "OpenCV",
                              "Eigen",
                              "oneTBB",
                              "nlohmann_json",
                              "CLI11",
                              "spdlog"}) {
    EXPECT_THAT(result.out, HasSubstr(library));
  }
}

TEST(PalletlabCommand, UnknownSubcommandFailsWithAClearMessage) {
  const auto result = RunPalletlab("frobnicate");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("palletlab: unknown command 'frobnicate'"));
  EXPECT_EQ(result.out, "");
}

TEST(PalletlabCommand, MissingSubcommandFails) {
  const auto result = RunPalletlab("");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("palletlab: "));
}

TEST(PalletlabCommand, UnknownOptionNamesTheVerb) {
  const auto result = RunPalletlab("run --no-such-option");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("palletlab run: "));
  EXPECT_THAT(result.err, HasSubstr("--no-such-option"));
}

TEST(PalletlabCommand, NonFiniteNumbersAndNegativeUnsignedOptionsAreRejectedEverywhere) {
  // NaN passed CLI11's range checks and then meant "off"; -1 wrapped to 2^64 - 1. Refused while
  // parsing, so nothing runs.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"score --dataset /nonexistent --results truth --perturb-mm nan",
       "--perturb-mm: must not be negative, got nan"},
      {"stereo --dataset /nonexistent --match-mm inf", "--match-mm: must be a finite number"},
      {"recognize --dataset /nonexistent --out /nonexistent/r.csv --scale-mm nan",
       "--scale-mm: must be positive, got nan"},
      {"bench render --indirect-clamp nan", "--indirect-clamp: must be a finite number"},
      {"primitives --dataset /nonexistent --weak-min-length-px 1e400", "must be a finite number"}};
  for (const auto& [command, message] : cases) {
    const auto result = RunPalletlab(command);
    EXPECT_EQ(result.exit_code, 2) << command;
    EXPECT_THAT(result.err, HasSubstr(message)) << command;
  }
  const auto seed = RunPalletlab("calibrate --seed -1 --out /nonexistent/calibrate");
  EXPECT_EQ(seed.exit_code, 2);
  EXPECT_THAT(seed.err, HasSubstr("--seed: must not be negative, got -1"));
  // Ordinary values still parse.
  EXPECT_EQ(RunPalletlab("primitives --weak-min-length-px 12.5 --help").exit_code, 0);
}

TEST(PalletlabCommand, BadLogLevelIsRejected) {
  const auto result = RunPalletlab("--log-level loud run --help");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("loud"));
}

}  // namespace
}  // namespace palletlab::tools
