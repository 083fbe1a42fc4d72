// The `palletlab` command as a user meets it: help, version, and clear failures.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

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

TEST(PalletlabCommand, BadLogLevelIsRejected) {
  const auto result = RunPalletlab("--log-level loud run --help");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("loud"));
}

}  // namespace
}  // namespace palletlab::tools
