#include "scenes/dataset_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scenes/dataset_writer.h"
#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::scenes {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::ReadText;
using testing::TempFolder;
using testing::WriteText;

void WriteSmallDataset(const fs::path& folder) {
  DatasetWriter writer(folder, testing::MakeInfo());
  writer.WriteCalibration(DefaultRig());
  for (int im_id = 0; im_id < 2; ++im_id) writer.WriteFrame(testing::MakeFrame(im_id));
  writer.Finish();
}

// The message of the runtime_error `open` throws; fails the test when it throws nothing.
template <typename Open>
std::string ErrorOf(const Open& open) {
  try {
    open();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a std::runtime_error";
  return "";
}

void ReplaceInFile(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = ReadText(file);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  WriteText(file, text.replace(at, from.size(), to));
}

TEST(DatasetReader, MissingKeyNamesTheFileAndJsonPath) {
  const TempFolder folder("reader_missing_key");
  WriteSmallDataset(folder.Path());
  const fs::path file = folder.Path() / "test/000000/scene_gt_right.json";
  ReplaceInFile(file, "\"obj_id\":2", "\"obj_idx\":2");
  EXPECT_THAT(ErrorOf([&] { DatasetReader reader(folder.Path()); }),
              AllOf(HasSubstr("scene_gt_right.json"), HasSubstr("/0/1")));
}

TEST(DatasetReader, WrongTypeNamesTheFileAndJsonPath) {
  const TempFolder folder("reader_wrong_type");
  WriteSmallDataset(folder.Path());
  const fs::path file = folder.Path() / "test/000000/scene_gt_info_left.json";
  ReplaceInFile(file, "\"px_count_all\":200", "\"px_count_all\":\"200\"");
  EXPECT_THAT(ErrorOf([&] { DatasetReader reader(folder.Path()); }),
              AllOf(HasSubstr("scene_gt_info_left.json"),
                    HasSubstr("/0/0/px_count_all"),
                    HasSubstr("integer")));
}

TEST(DatasetReader, FrameMissingFromOneFileIsAnError) {
  const TempFolder folder("reader_missing_frame");
  WriteSmallDataset(folder.Path());
  const fs::path file = folder.Path() / "test/000000/features_left.json";
  const std::string text = ReadText(file);
  WriteText(file, text.substr(0, text.find(",\n  \"1\"")) + "\n}\n");
  EXPECT_THAT(ErrorOf([&] { DatasetReader reader(folder.Path()); }),
              AllOf(HasSubstr("features_left.json"), HasSubstr("im_id 1")));
}

TEST(DatasetReader, PngThatIsReallyATiffIsRefused) {
  const TempFolder folder("reader_tiff");
  WriteSmallDataset(folder.Path());
  const fs::path file = folder.Path() / "test/000000/gray_left/000001.png";
  WriteText(file, std::string("II*\0\x08\0\0\0", 8) + std::string(64, '\0'));
  const DatasetReader reader(folder.Path());
  EXPECT_THAT(ErrorOf([&] { reader.ReadFrame(1); }),
              AllOf(HasSubstr("gray_left/000001.png"), HasSubstr("not a PNG")));
  EXPECT_NO_THROW(reader.ReadFrame(0));
}

TEST(DatasetReader, TruncatedPngIsRefused) {
  const TempFolder folder("reader_truncated");
  WriteSmallDataset(folder.Path());
  const fs::path file = folder.Path() / "test/000000/mask_right/000000_000001.png";
  fs::resize_file(file, fs::file_size(file) - 20);
  const DatasetReader reader(folder.Path());
  EXPECT_THAT(ErrorOf([&] { reader.ReadFrame(0); }),
              AllOf(HasSubstr("mask_right/000000_000001.png"), HasSubstr("truncated")));
}

TEST(DatasetReader, BadDatasetJsonNamesTheFile) {
  const TempFolder folder("reader_bad_info");
  WriteSmallDataset(folder.Path());
  ReplaceInFile(folder.Path() / "dataset.json", "\"seed\"", "\"sead\"");
  EXPECT_THAT(ErrorOf([&] { DatasetReader reader(folder.Path()); }),
              AllOf(HasSubstr("dataset.json"), HasSubstr("seed")));
}

TEST(DatasetReader, TruthWithoutImagesMatchesTheWrittenFrame) {
  const TempFolder folder("reader_truth");
  WriteSmallDataset(folder.Path());
  const DatasetReader reader(folder.Path());
  const FrameTruth truth = reader.ReadFrameTruth(1);
  const FrameTruth expected = testing::MakeFrame(1);
  EXPECT_EQ(truth.left.gt, expected.left.gt);
  EXPECT_EQ(truth.right.gt_info, expected.right.gt_info);
  EXPECT_EQ(truth.left.features, expected.left.features);
  EXPECT_EQ(truth.world, expected.world);
  EXPECT_TRUE(truth.left.gray.pixels.empty());
  EXPECT_THROW(reader.ReadFrameTruth(7), std::invalid_argument);
  EXPECT_EQ(reader.ReadCalibration().rig.left.width_px, DefaultRig().left.width_px);
}

TEST(DatasetReader, GrayFrameHasTheGreyImagesAndNothingElseRead) {
  const TempFolder folder("reader_gray");
  WriteSmallDataset(folder.Path());
  // A broken mask and depth image do not stop a recogniser, which reads neither.
  fs::resize_file(folder.Path() / "test/000000/mask_right/000001_000001.png", 10);
  fs::resize_file(folder.Path() / "test/000000/depth_left/000001.png", 10);
  const DatasetReader reader(folder.Path());
  const FrameTruth gray = reader.ReadFrameGray(1);
  const FrameTruth expected = testing::MakeFrame(1);
  EXPECT_EQ(gray.left.gray.pixels, expected.left.gray.pixels);
  EXPECT_EQ(gray.right.gray.pixels, expected.right.gray.pixels);
  EXPECT_EQ(gray.left.gt, expected.left.gt);
  EXPECT_TRUE(gray.left.depth.pixels.empty());
  EXPECT_TRUE(gray.right.masks.empty());
  EXPECT_THROW(reader.ReadFrame(1), std::runtime_error);
}

TEST(DatasetReader, GrayFrameNamesAMissingOrBrokenGreyImage) {
  const TempFolder folder("reader_gray_missing");
  WriteSmallDataset(folder.Path());
  fs::remove(folder.Path() / "test/000000/gray_right/000000.png");
  fs::resize_file(folder.Path() / "test/000000/gray_left/000001.png", 30);
  const DatasetReader reader(folder.Path());
  EXPECT_THAT(ErrorOf([&] { reader.ReadFrameGray(0); }), HasSubstr("gray_right/000000.png"));
  EXPECT_THAT(ErrorOf([&] { reader.ReadFrameGray(1); }), HasSubstr("gray_left/000001.png"));
}

// Images and cameras alone (real images, or a dataset whose truth is withheld): the frames are
// read with no instances, and a recogniser reads their grey images.
TEST(DatasetReader, ADatasetWithoutGroundTruthIsReadWithNoInstances) {
  const TempFolder folder("reader_no_truth");
  WriteSmallDataset(folder.Path());
  const fs::path scene = folder.Path() / "test/000000";
  for (const char* file : {"scene_gt_left.json",
                           "scene_gt_right.json",
                           "scene_gt_info_left.json",
                           "scene_gt_info_right.json",
                           "features_left.json",
                           "features_right.json",
                           "scene_gt_world.json"}) {
    ASSERT_TRUE(fs::remove(scene / file)) << file;
  }
  fs::remove_all(scene / "mask_left");
  fs::remove_all(scene / "depth_right");
  const DatasetReader reader(folder.Path());
  EXPECT_FALSE(reader.HasGroundTruth());
  EXPECT_EQ(reader.FrameIds(), (std::vector<int>{0, 1}));
  const FrameTruth frame = reader.ReadFrameGray(1);
  EXPECT_TRUE(frame.world.empty());
  EXPECT_TRUE(frame.left.gt.empty());
  EXPECT_EQ(frame.left.gray.pixels, testing::MakeFrame(1).left.gray.pixels);
  EXPECT_EQ(frame.right.camera.cam_t_w2c_mm, testing::MakeFrame(1).right.camera.cam_t_w2c_mm);
  const TempFolder whole("reader_with_truth");
  WriteSmallDataset(whole.Path());
  EXPECT_TRUE(DatasetReader(whole.Path()).HasGroundTruth());
}

// Some of the truth files but not all: an incomplete dataset, and the missing file is named.
TEST(DatasetReader, PartOfTheGroundTruthMissingIsAnError) {
  const TempFolder folder("reader_part_truth");
  WriteSmallDataset(folder.Path());
  fs::remove(folder.Path() / "test/000000/scene_gt_info_right.json");
  EXPECT_THAT(ErrorOf([&] { DatasetReader reader(folder.Path()); }),
              HasSubstr("scene_gt_info_right.json"));
}

// Ground truth that parses but means nothing physically: each error names the file, the JSON
// path of the field and what is wrong with it.
TEST(DatasetReader, GroundTruthWithoutPhysicalSenseNamesTheFileAndField) {
  struct Case {
    std::string file;
    std::string pointer;
    nlohmann::json value;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"scene_gt_left.json", "/0/0/cam_R_m2c", {2, 0, 0, 0, 2, 0, 0, 0, 2}, "not a rotation"},
      {"scene_gt_right.json", "/1/0/cam_R_m2c", {1, 0, 0, 0, 1, 0, 0, 0, -1}, "det -1"},
      {"scene_gt_left.json", "/0/1/obj_id", 0, "object id >= 1"},
      {"scene_camera_left.json",
       "/0/cam_K",
       {0.0, 0, 256, 0, 600, 256, 0, 0, 1},
       "not an intrinsic matrix"},
      {"scene_camera_right.json",
       "/1/cam_K",
       {600, 0, 256, 0, 600, 256, 0, 0, 2},
       "not an intrinsic matrix"},
      {"scene_camera_left.json", "/1/cam_R_w2c", {0, 0, 0, 0, 0, 0, 0, 0, 0}, "not a rotation"},
      {"scene_camera_right.json", "/0/depth_scale", 0.0, "expected a scale > 0"},
      {"scene_gt_info_left.json", "/0/0/visib_fract", 1.5, "fraction in [0, 1]"},
      {"scene_gt_info_right.json", "/1/1/visib_fract_exact", -0.1, "fraction in [0, 1]"},
      {"scene_gt_info_right.json", "/0/0/px_count_visib", -3, "count >= 0"},
      {"scene_gt_world.json", "/1/0/stable_pose", -2, "stable-pose index"},
      {"scene_gt_world.json", "/0/1/obj_id", 0, "object id >= 1"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file + c.pointer);
    const TempFolder folder("reader_no_sense");
    WriteSmallDataset(folder.Path());
    const fs::path file = folder.Path() / "test/000000" / c.file;
    nlohmann::json root = nlohmann::json::parse(ReadText(file));
    const nlohmann::json::json_pointer pointer(c.pointer);
    ASSERT_TRUE(root.contains(pointer));
    root[pointer] = c.value;
    WriteText(file, root.dump());
    EXPECT_THAT(ErrorOf([&] { DatasetReader reader(folder.Path()); }),
                AllOf(HasSubstr(c.file), HasSubstr(c.pointer), HasSubstr(c.expected)));
  }
}

TEST(CheckGrayImagesMatchRig, NamesTheImageTheCalibrationAndBothSizes) {
  StereoRig rig;  // two 512 × 512 cameras
  FrameTruth frame;
  frame.im_id = 7;
  frame.left.gray.width_px = frame.right.gray.width_px = 512;
  frame.left.gray.height_px = frame.right.gray.height_px = 512;
  EXPECT_NO_THROW(CheckGrayImagesMatchRig(frame, rig, "calibration.yml"));
  rig.right.width_px = 640;
  EXPECT_THAT([&] { CheckGrayImagesMatchRig(frame, rig, "d/calibration.yml"); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  HasSubstr("im_id 7: the right grey image is 512 x 512 pixels, but "
                            "d/calibration.yml describes a right camera of 640 x 512")));
}

}  // namespace
}  // namespace palletlab::scenes
