// `palletlab models` as a user runs it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "cad/file_io.h"
#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;
using testing::RunPalletlab;

TEST(ModelsCommand, ListsTheWholeCatalogue) {
  const auto result = RunPalletlab("models");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (const char* name :
       {"small_block", "l_bracket", "hex_prism_bore", "spool", "glass_tube", "soma_p"}) {
    EXPECT_THAT(result.out, HasSubstr(name));
  }
  EXPECT_THAT(result.out, HasSubstr("20 parts"));
}

TEST(ModelsCommand, ShowsFeaturesSymmetriesAndPosesAndDraws) {
  const std::filesystem::path png =
      std::filesystem::temp_directory_path() / "palletlab_models_test_pin.png";
  const auto result = RunPalletlab("models --show pin --draw " + png.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("circles (4)"));
  EXPECT_THAT(result.out, HasSubstr("1 continuous"));
  EXPECT_THAT(result.out, HasSubstr("stable positions (2"));
  EXPECT_FALSE(cv::imread(png.string()).empty());
  std::filesystem::remove(png);
}

TEST(ModelsCommand, BuildsAModelFromAMeshFile) {
  const std::string stl = "/usr/share/assimp/models/STL/Spider_binary.stl";
  if (!std::filesystem::exists(stl)) GTEST_SKIP() << stl << " missing (package assimp-testmodels)";
  const auto result = RunPalletlab("models --show " + stl);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("imported " + stl));
  EXPECT_THAT(result.out, HasSubstr("extracted"));
  EXPECT_THAT(result.out, HasSubstr("stable positions"));
}

TEST(ModelsCommand, UnknownPartOrBrokenFileFailsNamingIt) {
  const auto unknown = RunPalletlab("models --show no_such_part");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err,
              HasSubstr("palletlab models: 'no_such_part' is neither a catalogue part nor a file"));

  const std::filesystem::path broken =
      std::filesystem::temp_directory_path() / "palletlab_models_test_broken.stl";
  { std::ofstream(broken) << "solid broken\nfacet normal 0 0 1\n"; }
  const auto bad = RunPalletlab("models --show " + broken.string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("palletlab models: " + broken.string()));
  std::filesystem::remove(broken);
}

}  // namespace
}  // namespace palletlab::tools

namespace palletlab::tools {
namespace {

TEST(ModelsCommand, ExportsTheBopModelsFolderOfTheCatalogue) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "palletlab_models_test_export";
  std::filesystem::remove_all(dir);
  const auto result = testing::RunPalletlab("models --export " + dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "models_info.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "obj_000001.ply"));
  EXPECT_TRUE(std::filesystem::exists(dir / "obj_000020.wire.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "obj_000021.ply"));

  // The same export again is fine; one model over the catalogue would drop the other 19.
  EXPECT_EQ(testing::RunPalletlab("models --export " + dir.string()).exit_code, 0);
  const std::string info = cad::ReadFileCapped(dir / "models_info.json", 1 << 24);
  const auto one = testing::RunPalletlab("models --show pin --export " + dir.string());
  EXPECT_EQ(one.exit_code, 1);
  EXPECT_THAT(one.err, HasSubstr("its models_info.json lists objects 1, 2, 3,"));
  EXPECT_EQ(cad::ReadFileCapped(dir / "models_info.json", 1 << 24), info);
  std::filesystem::remove_all(dir);
}

TEST(ModelsCommand, DrawingToAFileNotNamedPngIsRefused) {
  const std::filesystem::path text =
      std::filesystem::temp_directory_path() / "palletlab_models_test_notes.txt";
  cad::WriteFileAtomically(text, "notes\n");
  const auto result = RunPalletlab("models --show pin --draw " + text.string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("name the file *.png"));
  EXPECT_EQ(cad::ReadFileCapped(text, 100), "notes\n");
  std::filesystem::remove(text);
}

}  // namespace
}  // namespace palletlab::tools
