// Dataset generation end to end on a tiny spec (3 frames of 64 × 48 px at 1 sample per pixel):
// the reader reads it back, and the bytes do not depend on threads, shards or resumption.
#include "sim/dataset_generation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "scenes/dataset_reader.h"
#include "scenes/default_rig.h"
#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::sim {
namespace {

using scenes::testing::TempFolder;

scenes::DatasetSpec TinySpec() {
  scenes::DatasetSpec spec;
  spec.generator = "random_pallet";
  spec.seed = 11;
  scenes::DefaultRigOptions rig;
  rig.width_px = 64;
  rig.height_px = 48;
  rig.margin_px = 2;
  spec.base.rig = scenes::DefaultRig(rig);
  spec.base.render.samples_per_pixel = 1;
  spec.random_pallet.frames = 3;
  spec.random_pallet.parts = {{"small_block", 1.0}, {"l_bracket", 1.0}};
  spec.random_pallet.min_parts = 1;
  spec.random_pallet.max_parts = 2;
  return spec;
}

// Every file under `folder` but the writer's lock, by relative path.
std::map<std::string, std::string> Files(const std::filesystem::path& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file() || entry.path().filename() == ".writer.lock") continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    files[std::filesystem::relative(entry.path(), folder).string()] = bytes.str();
  }
  return files;
}

DatasetGenerationOptions Options(const std::filesystem::path& folder, int threads) {
  DatasetGenerationOptions options;
  options.out_folder = folder.string();
  options.threads = threads;
  options.ground_truth.exact_samples_per_axis = 2;
  return options;
}

void ExpectSameFiles(const std::map<std::string, std::string>& expected,
                     const std::map<std::string, std::string>& actual) {
  ASSERT_EQ(expected.size(), actual.size());
  for (const auto& [name, bytes] : expected) {
    ASSERT_TRUE(actual.count(name)) << name;
    EXPECT_TRUE(actual.at(name) == bytes) << name << " differs";
  }
}

TEST(DatasetGeneration, WritesADatasetThatReadsBackAndIsTheSameForAnyThreadCountShardOrResume) {
  const scenes::DatasetSpec spec = TinySpec();
  const TempFolder one("dsgen_one"), two("dsgen_two"), sharded("dsgen_shard");

  int last_done = -1, last_total = -1;
  const DatasetGenerationResult result =
      GenerateDataset(Options(one.Path(), 1), spec, [&](int done, int total) {
        last_done = done;
        last_total = total;
      });
  EXPECT_EQ(result.frames_total, 3);
  EXPECT_EQ(result.frames_written, 3);
  EXPECT_EQ(result.frames_skipped, 0);
  EXPECT_EQ(last_done, 3);
  EXPECT_EQ(last_total, 3);

  const scenes::DatasetReader reader(one.Path());
  EXPECT_THAT(reader.FrameIds(), ::testing::ElementsAre(0, 1, 2));
  for (int im_id : reader.FrameIds()) {
    const scenes::FrameTruth frame = reader.ReadFrame(im_id);
    EXPECT_EQ(frame.left.gray.width_px, 64);
    EXPECT_EQ(frame.left.gray.height_px, 48);
    ASSERT_FALSE(frame.world.empty());
    EXPECT_EQ(frame.left.gt.size(), frame.world.size());
    EXPECT_EQ(frame.right.features.size(), frame.world.size());
    for (const scenes::GtInfo& info : frame.left.gt_info) {
      EXPECT_GE(info.px_count_all, info.px_count_visib);
    }
  }
  EXPECT_FALSE(reader.ReadModels().empty());
  const std::map<std::string, std::string> reference = Files(one.Path());

  GenerateDataset(Options(two.Path(), 2), spec);
  ExpectSameFiles(reference, Files(two.Path()));

  DatasetGenerationOptions shard = Options(sharded.Path(), 2);
  shard.shard_count = 2;
  shard.shard_index = 1;
  EXPECT_EQ(GenerateDataset(shard, spec).frames_written, 1);
  shard.shard_index = 0;
  shard.resume = true;
  EXPECT_EQ(GenerateDataset(shard, spec).frames_written, 2);
  ExpectSameFiles(reference, Files(sharded.Path()));

  // Resuming after losing one frame's image redoes just that frame.
  std::filesystem::remove(two.Path() / "test/000000" / scenes::GrayFile(scenes::Side::kRight, 1));
  DatasetGenerationOptions resume = Options(two.Path(), 2);
  resume.resume = true;
  const DatasetGenerationResult resumed = GenerateDataset(resume, spec);
  EXPECT_EQ(resumed.frames_written, 1);
  EXPECT_EQ(resumed.frames_skipped, 2);
  ExpectSameFiles(reference, Files(two.Path()));
}

// RGB on request: an RGB sensor adds rgb_left/ and rgb_right/ images, whose luma is the grey image.
TEST(DatasetGeneration, RgbSensorWritesColourImagesThatReadBack) {
  scenes::DatasetSpec spec = TinySpec();
  spec.random_pallet.frames = 1;
  spec.base.sensor.rgb = true;
  const TempFolder folder("dsgen_rgb");
  GenerateDataset(Options(folder.Path(), 2), spec);
  EXPECT_TRUE(std::filesystem::exists(folder.Path() / "test/000000" /
                                      scenes::RgbFile(scenes::Side::kRight, 0)));
  const scenes::FrameTruth frame = scenes::DatasetReader(folder.Path()).ReadFrame(0);
  for (const scenes::ViewTruth* view : {&frame.left, &frame.right}) {
    ASSERT_EQ(view->rgb.width_px, 64);
    ASSERT_EQ(view->rgb.height_px, 48);
    for (size_t i = 0; i < view->gray.pixels.size(); ++i) {
      const int r = view->rgb.pixels[3 * i], g = view->rgb.pixels[3 * i + 1],
                b = view->rgb.pixels[3 * i + 2];
      ASSERT_EQ(view->gray.pixels[i], (299 * r + 587 * g + 114 * b + 500) / 1000) << i;
    }
  }
  // A grey sensor writes no colour image.
  const TempFolder grey("dsgen_grey");
  spec.base.sensor.rgb = false;
  GenerateDataset(Options(grey.Path(), 2), spec);
  EXPECT_FALSE(std::filesystem::exists(grey.Path() / "test/000000" /
                                       scenes::RgbFile(scenes::Side::kLeft, 0)));
  EXPECT_TRUE(scenes::DatasetReader(grey.Path()).ReadFrame(0).left.rgb.Empty());
}

TEST(DatasetGeneration, RefusesANonEmptyFolderWithoutResume) {
  const TempFolder folder("dsgen_refuse");
  std::ofstream(folder.Path() / "something.txt") << "x";
  EXPECT_THROW(GenerateDataset(Options(folder.Path(), 1), TinySpec()), std::runtime_error);
}

// Resume continues a dataset, not any folder: one with other files and no dataset.json is
// refused, and nothing is written into it. A folder that holds only the writer's lock (a run
// killed before it wrote dataset.json) resumes.
TEST(DatasetGeneration, ResumeRefusesAFolderThatHoldsNoDataset) {
  const TempFolder folder("dsgen_resume_other");
  std::filesystem::create_directories(folder.Path() / "photos");
  std::ofstream(folder.Path() / "notes.txt") << "x";
  DatasetGenerationOptions options = Options(folder.Path(), 1);
  options.resume = true;
  EXPECT_THAT([&] { GenerateDataset(options, TinySpec()); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr(
                  "holds no dataset.json but other files (notes.txt, photos)")));
  EXPECT_FALSE(std::filesystem::exists(folder.Path() / "dataset.json"));
  EXPECT_FALSE(std::filesystem::exists(folder.Path() / "models"));

  const TempFolder killed("dsgen_resume_lock_only");
  std::ofstream(killed.Path() / ".writer.lock") << "";
  DatasetGenerationOptions resume = Options(killed.Path(), 1);
  resume.resume = true;
  GenerateDataset(resume, TinySpec());
  EXPECT_TRUE(std::filesystem::exists(killed.Path() / "dataset.json"));
}

// dataset.json names the generator with its renderer revision; a dataset rendered by another
// revision is not resumed into (its frames would differ from this one's under the same spec).
TEST(DatasetGeneration, ResumeRefusesADatasetOfAnotherRendererRevision) {
  EXPECT_EQ(DatasetGenerationOptions{}.generator_version, GeneratorVersion());
  EXPECT_THAT(GeneratorVersion(),
              ::testing::MatchesRegex(R"(palletlab [0-9.]+, renderer revision [0-9]+)"));

  const TempFolder folder("dsgen_resume_revision");
  DatasetGenerationOptions options = Options(folder.Path(), 1);
  options.frames = std::make_pair(0, 1);
  GenerateDataset(options, TinySpec());
  const nlohmann::json written =
      nlohmann::json::parse(std::ifstream(folder.Path() / "dataset.json"));
  EXPECT_EQ(written.at("generator_version"), GeneratorVersion());

  DatasetGenerationOptions older = Options(folder.Path(), 1);
  older.resume = true;
  older.generator_version = "palletlab 0.1.0, renderer revision 0";
  EXPECT_THAT([&] { GenerateDataset(older, TinySpec()); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr(
                  "/generator_version: \"" + GeneratorVersion() + "\" there")));
}

TEST(DatasetGeneration, FramesSubsetAndBadOptions) {
  const TempFolder folder("dsgen_subset");
  DatasetGenerationOptions options = Options(folder.Path(), 2);
  options.frames = std::make_pair(1, 2);
  const DatasetGenerationResult result = GenerateDataset(options, TinySpec());
  EXPECT_EQ(result.frames_selected, 1);
  EXPECT_EQ(result.frames_written, 1);
  EXPECT_THAT(scenes::DatasetReader(folder.Path()).FrameIds(), ::testing::ElementsAre(1));

  // A range past the spec's frames selects nothing: an error, before any file is written.
  const TempFolder past("dsgen_past_the_end");
  DatasetGenerationOptions beyond = Options(past.Path() / "dataset", 1);
  beyond.frames = std::make_pair(5, 6);
  EXPECT_THAT([&] { GenerateDataset(beyond, TinySpec()); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("frames 5:6 select none of the")));
  EXPECT_FALSE(std::filesystem::exists(past.Path() / "dataset"));

  options.shard_index = 2;
  options.shard_count = 2;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = Options(folder.Path(), 1);
  options.adaptive_max_samples_per_pixel = 65537;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(DatasetGeneration, SamplingOverridesReachTheRecordedSpec) {
  const TempFolder folder("dsgen_sampling");
  DatasetGenerationOptions options = Options(folder.Path(), 1);
  options.frames = std::make_pair(0, 1);
  options.samples_per_pixel = 2;
  options.adaptive_max_samples_per_pixel = 0;
  options.smooth_shading = true;
  GenerateDataset(options, TinySpec());
  const nlohmann::json spec =
      nlohmann::json::parse(scenes::DatasetReader(folder.Path()).Info().spec_json);
  EXPECT_EQ(spec["base"]["render"]["samples_per_pixel"], 2);
  EXPECT_EQ(spec["base"]["render"]["adaptive_max_samples_per_pixel"], 0);
  EXPECT_EQ(spec["base"]["render"]["smooth_shading"], true);
}

}  // namespace
}  // namespace palletlab::sim
