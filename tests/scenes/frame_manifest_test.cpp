#include "scenes/frame_manifest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;

TEST(Fnv1a64, MatchesPublishedTestVectors) {
  // Test vectors of the FNV reference (isthe.com/chongo/tech/comp/fnv).
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST(FrameManifest, JsonRoundTripIsExact) {
  FrameManifest manifest;
  manifest[3].file_hashes = {{"gray_left/000003.png", 0x0123456789abcdefull},
                             {".frames/000003.json", 0xffffffffffffffffull}};
  manifest[10].file_hashes = {{"depth_right/000010.png", 0}};
  const std::string text = ManifestToJson(manifest);
  EXPECT_THAT(text, HasSubstr("\"gray_left/000003.png\":\"0123456789abcdef\""));
  EXPECT_EQ(ManifestFromJson(text, "m.json"), manifest);
}

TEST(FrameManifest, MalformedHashNamesFileAndPath) {
  try {
    ManifestFromJson(R"({"4": {"a.png": "12"}})", "m.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.json: /4/a.png"));
  }
  EXPECT_THROW(ManifestFromJson(R"({"4": {"../a.png": "0123456789abcdef"}})", "m.json"),
               std::runtime_error);
}

TEST(FrameManifest, FindMismatchReportsMissingAndChangedFiles) {
  const testing::TempFolder folder("manifest_mismatch");
  testing::WriteText(folder.Path() / "a.txt", "alpha");
  testing::WriteText(folder.Path() / "b.txt", "beta");
  const ManifestEntry entry = HashFiles(folder.Path(), {"a.txt", "b.txt"});
  EXPECT_EQ(entry.file_hashes.at("a.txt"), Fnv1a64("alpha"));
  EXPECT_EQ(FindMismatch(entry, folder.Path()), std::nullopt);
  testing::WriteText(folder.Path() / "b.txt", "bet");
  EXPECT_THAT(FindMismatch(entry, folder.Path()).value_or(""), HasSubstr("b.txt: content hash"));
  std::filesystem::remove(folder.Path() / "a.txt");
  EXPECT_THAT(FindMismatch(entry, folder.Path()).value_or(""), HasSubstr("a.txt: no such file"));
}

}  // namespace
}  // namespace palletlab::scenes
