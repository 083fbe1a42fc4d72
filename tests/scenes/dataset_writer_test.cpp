#include "scenes/dataset_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "scenes/dataset_reader.h"
#include "scenes/dataset_spec.h"
#include "scenes/scene_json.h"
#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::scenes {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::MakeFrame;
using testing::MakeInfo;
using ::testing::Not;
using testing::ReadTree;
using testing::TempFolder;

constexpr int kFrames = 6;  // two scene folders of 4 frames (frames_per_scene = 4)

// Writes frames [first, last) and, when `finish`, assembles the folder files.
void WriteFrames(const fs::path& folder, int first, int last, bool finish) {
  DatasetWriter writer(folder, MakeInfo());
  writer.WriteCalibration(DefaultRig());
  for (int im_id = first; im_id < last; ++im_id) {
    if (!writer.IsFrameDone(im_id)) writer.WriteFrame(MakeFrame(im_id));
  }
  if (finish) writer.Finish();
}

// What a writer presenting `wanted` says when it refuses to resume the dataset of `folder`
// (written before with `written` when given); empty when it resumes.
std::string ResumeRefusal(const fs::path& folder,
                          const DatasetInfo& wanted,
                          const std::optional<DatasetInfo>& written = std::nullopt) {
  if (written) DatasetWriter(folder, *written).Finish();
  try {
    const DatasetWriter writer(folder, wanted);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

void ExpectSameFrame(const FrameTruth& actual, const FrameTruth& expected) {
  EXPECT_EQ(actual.im_id, expected.im_id);
  EXPECT_EQ(actual.left, expected.left);
  EXPECT_EQ(actual.right, expected.right);
  EXPECT_EQ(actual.world, expected.world);
  EXPECT_EQ(SceneToJson(actual.scene), SceneToJson(expected.scene));
}

TEST(DatasetWriter, WriteThenReadGivesBackEveryFrameExactly) {
  const TempFolder folder("dataset_round_trip");
  WriteFrames(folder.Path(), 0, kFrames, true);
  const DatasetReader reader(folder.Path());
  DatasetInfo expected_info = MakeInfo();
  expected_info.library_versions = LibraryVersions();
  EXPECT_EQ(reader.Info(), expected_info);
  EXPECT_THAT(reader.FrameIds(), ElementsAre(0, 1, 2, 3, 4, 5));
  EXPECT_EQ(reader.SceneIdOf(3), 0);
  EXPECT_EQ(reader.SceneIdOf(4), 1);
  for (int im_id = 0; im_id < kFrames; ++im_id) {
    SCOPED_TRACE("im_id " + std::to_string(im_id));
    ExpectSameFrame(reader.ReadFrame(im_id), MakeFrame(im_id));
  }
  EXPECT_TRUE(fs::exists(folder.Path() / "test/000001/gray_right/000005.png"));
  EXPECT_TRUE(fs::exists(folder.Path() / "test/000000/mask_visib_left/000002_000001.png"));
  EXPECT_TRUE(fs::exists(folder.Path() / "test/000000/scenes/000002.json"));
}

TEST(DatasetWriter, FolderFilesHaveBopKeysAndPlainIntegerImIds) {
  const TempFolder folder("dataset_bop_keys");
  WriteFrames(folder.Path(), 0, 2, true);
  const std::string gt = testing::ReadText(folder.Path() / "test/000000/scene_gt_left.json");
  EXPECT_THAT(gt, HasSubstr("\n  \"0\": [{\"cam_R_m2c\":["));
  EXPECT_THAT(gt, HasSubstr("\"cam_t_m2c\":[0.0,0.2857142857142857,900.0],\"obj_id\":1}"));
  const std::string camera =
      testing::ReadText(folder.Path() / "test/000000/scene_camera_right.json");
  EXPECT_THAT(camera, HasSubstr("\"1\": {\"cam_K\":[81.0,0.0,31.5,0.0,80.5,23.5,0.0,0.0,1.0]"));
  EXPECT_THAT(camera, HasSubstr("\"depth_scale\":0.1"));
  const std::string info = testing::ReadText(folder.Path() / "test/000000/scene_gt_info_left.json");
  for (const char* key : {"bbox_obj",
                          "bbox_visib",
                          "px_count_all",
                          "px_count_valid",
                          "px_count_visib",
                          "visib_fract",
                          "visib_fract_exact"}) {
    EXPECT_THAT(info, HasSubstr("\"" + std::string(key) + "\":"));
  }
}

TEST(DatasetWriter, ParallelWritesGiveTheFilesOfASequentialRun) {
  const TempFolder sequential("dataset_sequential");
  const TempFolder parallel("dataset_parallel");
  WriteFrames(sequential.Path(), 0, kFrames, true);
  {
    DatasetWriter writer(parallel.Path(), MakeInfo());
    writer.WriteCalibration(DefaultRig());
    std::vector<std::thread> threads;
    for (int t = 0; t < 3; ++t) {
      threads.emplace_back([&writer, t] {
        for (int im_id = kFrames - 1 - t; im_id >= 0; im_id -= 3) {
          writer.WriteFrame(MakeFrame(im_id));
        }
      });
    }
    for (std::thread& thread : threads) thread.join();
    writer.Finish();
  }
  EXPECT_TRUE(ReadTree(parallel.Path()) == ReadTree(sequential.Path()));
}

TEST(DatasetWriter, ResumeAfterInterruptionGivesByteIdenticalFiles) {
  const TempFolder reference("dataset_uninterrupted");
  const TempFolder resumed("dataset_resumed");
  WriteFrames(reference.Path(), 0, kFrames, true);

  constexpr int kDone = 3;
  WriteFrames(resumed.Path(), 0, kDone, false);  // "killed" after 3 frames, before Finish
  // What a kill during frame 3 leaves: some of its images, a half-written staging file under a
  // temporary name, and a stale temporary of a folder file.
  const fs::path scene = resumed.Path() / "test/000000";
  testing::WriteText(scene / "gray_left/000003.png", "partial");
  testing::WriteText(scene / ".frames/.000003.json.Ab12Cd", "{\"scene_camera_le");
  testing::WriteText(scene / ".manifest.json.x9Y8z7", "{");

  DatasetWriter writer(resumed.Path(), MakeInfo());
  EXPECT_EQ(writer.ResumeReport().finished_frames, kDone);
  EXPECT_EQ(writer.ResumeReport().removed_temporaries, 2);
  EXPECT_TRUE(writer.ResumeReport().redone.empty()) << writer.ResumeReport();
  EXPECT_THAT(writer.DoneFrames(), ElementsAre(0, 1, 2));
  EXPECT_FALSE(writer.IsFrameDone(3));
  writer.WriteCalibration(DefaultRig());
  for (int im_id = 0; im_id < kFrames; ++im_id) {
    if (!writer.IsFrameDone(im_id)) writer.WriteFrame(MakeFrame(im_id));
  }
  writer.Finish();

  const auto expected = ReadTree(reference.Path());
  const auto actual = ReadTree(resumed.Path());
  EXPECT_EQ(actual.size(), expected.size());
  for (const auto& [path, bytes] : expected) {
    ASSERT_TRUE(actual.count(path)) << path;
    EXPECT_TRUE(actual.at(path) == bytes) << path << " differs";
  }
}

TEST(DatasetWriter, CorruptFrameIsDetectedAndRedone) {
  const TempFolder reference("dataset_reference");
  const TempFolder damaged("dataset_damaged");
  WriteFrames(reference.Path(), 0, kFrames, true);
  WriteFrames(damaged.Path(), 0, kFrames, true);
  // Truncate an image of frame 5 after its manifest entry was written.
  const fs::path png = damaged.Path() / "test/000001/depth_right/000005.png";
  fs::resize_file(png, fs::file_size(png) / 2);

  DatasetWriter writer(damaged.Path(), MakeInfo());
  EXPECT_EQ(writer.ResumeReport().finished_frames, kFrames - 1);
  ASSERT_EQ(writer.ResumeReport().redone.size(), 1u);
  EXPECT_THAT(writer.ResumeReport().redone[0], HasSubstr("im_id 5"));
  EXPECT_THAT(writer.ResumeReport().redone[0], HasSubstr("depth_right/000005.png"));
  EXPECT_FALSE(writer.IsFrameDone(5));
  EXPECT_TRUE(writer.IsFrameDone(4));
  writer.WriteFrame(MakeFrame(5));
  writer.Finish();
  EXPECT_TRUE(ReadTree(damaged.Path()) == ReadTree(reference.Path()));
}

TEST(DatasetWriter, RefusesToResumeADatasetOfAnotherSpec) {
  const TempFolder folder("dataset_other_spec");
  WriteFrames(folder.Path(), 0, 1, true);
  DatasetInfo other = MakeInfo();
  other.seed = 43;
  const std::string refusal = ResumeRefusal(folder.Path(), other);
  EXPECT_THAT(refusal, HasSubstr("dataset.json"));
  EXPECT_THAT(refusal, HasSubstr("refusing to resume"));
  EXPECT_THAT(refusal, HasSubstr("(at /seed: 42 there, 43 now)"));
}

// A dataset.json written before a spec key was added (here render.smooth_shading, whose default
// is what every renderer before it did) describes the same spec: the dataset resumes.
TEST(DatasetWriter, ResumesADatasetWhoseSpecLacksAKeyWithItsDefault) {
  const TempFolder folder("dataset_older_spec");
  DatasetInfo info = MakeInfo();
  info.spec_json = DatasetSpecToJson(DatasetSpec{});
  nlohmann::json older = nlohmann::json::parse(info.spec_json);
  ASSERT_TRUE(older["base"]["render"].contains("smooth_shading"));
  older["base"]["render"].erase("smooth_shading");
  DatasetInfo older_info = info;
  older_info.spec_json = older.dump();
  EXPECT_EQ(ResumeRefusal(folder.Path(), info, older_info), "");
  // A key whose value differs is another spec.
  older["base"]["render"]["smooth_shading"] = true;
  older_info.spec_json = older.dump();
  const TempFolder other("dataset_other_render");
  EXPECT_THAT(ResumeRefusal(other.Path(), info, older_info),
              HasSubstr("/spec/base/render/smooth_shading: true there, false now"));
  // Another generator refused: the message names it, not the key the older text only lacks.
  older["base"]["render"].erase("smooth_shading");
  older_info.spec_json = older.dump();
  older_info.generator_version = "palletlab-test 0";
  const TempFolder older_generator("dataset_older_generator");
  const std::string refusal = ResumeRefusal(older_generator.Path(), info, older_info);
  EXPECT_THAT(refusal, HasSubstr("(at /generator_version: \"palletlab-test 0\" there, "));
  EXPECT_THAT(refusal, Not(HasSubstr("smooth_shading")));
  // A spec this version cannot read is another spec, and reformatting is no difference.
  DatasetInfo unreadable = info;
  unreadable.spec_json = R"({"generator": "no such"})";
  const TempFolder unknown("dataset_unreadable_spec");
  EXPECT_THAT(ResumeRefusal(unknown.Path(), info, unreadable), HasSubstr("refusing to resume"));
  DatasetInfo reformatted = info;
  reformatted.spec_json = nlohmann::json::parse(info.spec_json).dump(2);
  const TempFolder pretty("dataset_reformatted_spec");
  EXPECT_EQ(ResumeRefusal(pretty.Path(), info, reformatted), "");
}

TEST(DatasetWriter, SecondWriterOnTheSameFolderIsRefused) {
  const TempFolder folder("dataset_locked");
  const DatasetWriter first(folder.Path(), MakeInfo());
  EXPECT_THROW(DatasetWriter(folder.Path(), MakeInfo()), std::runtime_error);
}

TEST(DatasetWriter, RejectsAFrameWithInconsistentInstances) {
  const TempFolder folder("dataset_bad_frame");
  DatasetWriter writer(folder.Path(), MakeInfo());
  FrameTruth frame = MakeFrame(0);
  frame.right.masks.pop_back();
  EXPECT_THROW(writer.WriteFrame(frame), std::invalid_argument);
  EXPECT_FALSE(writer.IsFrameDone(0));
}

}  // namespace
}  // namespace palletlab::scenes
