// `palletlab circle-sheets` on its first sheet placement (24 disks of radius 14.85 mm) at four
// samples per pixel: both methods find most disks, with centre errors of a few % of the radius.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/scenes/dataset_fixtures.h"
#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using scenes::testing::TempFolder;
using ::testing::HasSubstr;
using testing::RunPalletlab;

TEST(CircleSheetsCommand, OnePlacementReproducesTheTables) {
  const TempFolder folder("circle_sheets_cmd");
  const auto result =
      RunPalletlab("circle-sheets --frames 0:1 --spp 4 --out " + (folder.Path() / "out").string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("1 sheet placements"));
  EXPECT_THAT(result.out, HasSubstr("Table 4-2"));
  EXPECT_THAT(result.out, HasSubstr("Table 4-3"));
  EXPECT_THAT(result.out, HasSubstr("circles by the closed-form method"));
  // The Table 4-3 row of radius 14.85 of the thesis method: n/printed, the mean radius.
  std::smatch row;
  ASSERT_TRUE(
      std::regex_search(result.out, row, std::regex(R"(\n\s+14\.85\s+(\d+)/24\s+([0-9.]+))")))
      << result.out;
  EXPECT_GE(std::stoi(row[1]), 18) << result.out;            // of 24 disks
  EXPECT_NEAR(std::stod(row[2]), 14.85, 0.5) << result.out;  // mean radius, mm
  EXPECT_TRUE(std::filesystem::exists(folder.Path() / "out" / "circle_sheets_summary.json"));
  EXPECT_TRUE(std::filesystem::exists(folder.Path() / "out" / "scene_000.json"));
  // The scene written is a valid scene file that `palletlab render` could take.
  std::ifstream in(folder.Path() / "out" / "scene_000.json");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("\"printed_sheets\""));
}

}  // namespace
}  // namespace palletlab::tools
