// `palletlab dataset` and `palletlab render` as a user runs them, on tiny specs (64 × 48 px, one
// sample per pixel).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <Eigen/Geometry>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "scenes/dataset_reader.h"
#include "scenes/dataset_spec.h"
#include "scenes/default_rig.h"
#include "scenes/scene_json.h"
#include "tests/scenes/dataset_fixtures.h"
#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using scenes::testing::TempFolder;
using ::testing::HasSubstr;
using testing::RunPalletlab;

scenes::StereoRig SmallRig() {
  scenes::DefaultRigOptions rig;
  rig.width_px = 64;
  rig.height_px = 48;
  rig.margin_px = 2;
  return scenes::DefaultRig(rig);
}

std::filesystem::path WriteTinySpec(const std::filesystem::path& folder) {
  scenes::DatasetSpec spec;
  spec.generator = "random_pallet";
  spec.seed = 3;
  spec.base.rig = SmallRig();
  spec.base.render.samples_per_pixel = 1;
  spec.random_pallet.frames = 2;
  spec.random_pallet.parts = {{"small_block", 1.0}};
  spec.random_pallet.min_parts = 1;
  spec.random_pallet.max_parts = 1;
  std::filesystem::path file = folder / "tiny_spec.json";
  std::ofstream(file) << scenes::DatasetSpecToJson(spec);
  return file;
}

TEST(DatasetCommand, WritesRefusesANonEmptyFolderAndResumes) {
  const TempFolder folder("dataset_cmd");
  const std::filesystem::path spec = WriteTinySpec(folder.Path());
  const std::filesystem::path out = folder.Path() / "out";
  const std::string args = "dataset " + spec.string() + " --out " + out.string() + " --threads 2";

  const auto first = RunPalletlab(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_THAT(first.out, HasSubstr("2 frames written"));
  EXPECT_THAT(first.out, HasSubstr("s per stereo pair"));
  EXPECT_THAT(scenes::DatasetReader(out).FrameIds(), ::testing::ElementsAre(0, 1));

  const auto again = RunPalletlab(args);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_THAT(again.err, HasSubstr("not empty"));
  EXPECT_THAT(again.err, HasSubstr("--resume"));

  const auto resumed = RunPalletlab(args + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_THAT(resumed.out, HasSubstr("0 frames written, 2 already done"));
}

TEST(DatasetCommand, HelpAndBadArguments) {
  const auto help = RunPalletlab("dataset --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--out", "--resume", "--shard", "--threads", "--spp", "--frames"}) {
    EXPECT_THAT(help.out, HasSubstr(option));
  }
  const TempFolder folder("dataset_cmd_bad");
  const std::string out = (folder.Path() / "out").string();
  const auto no_out = RunPalletlab("dataset thesis_protocol");
  EXPECT_EQ(no_out.exit_code, 2);
  const auto shard = RunPalletlab("dataset thesis_protocol --out " + out + " --shard 2/2");
  EXPECT_EQ(shard.exit_code, 1);
  EXPECT_THAT(shard.err, HasSubstr("--shard"));
  const auto frames = RunPalletlab("dataset thesis_protocol --out " + out + " --frames 5");
  EXPECT_EQ(frames.exit_code, 1);
  EXPECT_THAT(frames.err, HasSubstr("--frames"));
  const auto unknown = RunPalletlab("dataset no_such_spec --out " + out);
  EXPECT_EQ(unknown.exit_code, 1);
}

// A scene file of `blocks` small blocks at the pallet centre, seen by SmallRig.
std::filesystem::path WriteBlocksScene(const std::filesystem::path& file, int blocks) {
  scenes::Scene scene = scenes::DefaultScene();
  scene.rig = SmallRig();
  scenes::PlacedPart part;
  part.part = "small_block";
  scene.parts.assign(static_cast<size_t>(blocks), part);
  std::ofstream(file) << scenes::SceneToJson(scene);
  return file;
}

TEST(RenderCommand, RendersOneSceneWithAPreview) {
  const TempFolder folder("render_cmd");
  const std::filesystem::path file = WriteBlocksScene(folder.Path() / "scene.json", 1);
  const std::filesystem::path out = folder.Path() / "out";
  const auto result =
      RunPalletlab("render " + file.string() + " --out " + out.string() + " --spp 1");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("1 parts"));
  const cv::Mat preview = cv::imread((out / "preview.png").string());
  ASSERT_FALSE(preview.empty());
  EXPECT_EQ(preview.cols, 128);
  EXPECT_EQ(preview.rows, 48);
  EXPECT_THAT(scenes::DatasetReader(out).FrameIds(), ::testing::ElementsAre(0));
}

// Two blocks in one place cannot be real: refused before anything is written, naming the file
// and the part, unless --no-validate asks for it.
TEST(RenderCommand, RefusesAnImpossibleSceneUnlessAskedTo) {
  const TempFolder folder("render_cmd_impossible");
  const std::filesystem::path file = WriteBlocksScene(folder.Path() / "coincident.json", 2);
  const std::filesystem::path out = folder.Path() / "out";
  const auto refused =
      RunPalletlab("render " + file.string() + " --out " + out.string() + " --spp 1");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.err, HasSubstr("1 problem in 1 scene"));
  EXPECT_THAT(refused.err, HasSubstr(file.string() + ": parts[1]: intersects parts[0]"));
  EXPECT_THAT(refused.err, HasSubstr("--no-validate"));
  EXPECT_FALSE(std::filesystem::exists(out));
  const auto forced =
      RunPalletlab("render " + file.string() + " --out " + out.string() + " --spp 1 --no-validate");
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_THAT(forced.out, HasSubstr("2 parts"));
}

// The same for a spec's frames: the frame is named by its index.
TEST(DatasetCommand, RefusesImpossibleFramesNamingThem) {
  const TempFolder folder("dataset_cmd_impossible");
  scenes::DatasetSpec spec;
  spec.generator = "random_pallet";
  spec.base.rig = SmallRig();
  spec.base.render.samples_per_pixel = 1;
  spec.random_pallet.frames = 1;
  spec.random_pallet.parts = {{"small_block", 1.0}};
  spec.random_pallet.min_parts = 1;
  spec.random_pallet.max_parts = 1;
  // A camera that looks away from the pallet (its optical axis turned to the horizon).
  spec.base.rig.left.world_from_cam.linear() =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const std::filesystem::path file = folder.Path() / "spec.json";
  std::ofstream(file) << scenes::DatasetSpecToJson(spec);
  const std::filesystem::path out = folder.Path() / "out";
  const auto refused = RunPalletlab("dataset " + file.string() + " --out " + out.string());
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.err, HasSubstr("frame 0: rig.left:"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(RenderCommand, SaysWhatIsWrongWithASpecOrAFileForOut) {
  const TempFolder folder("render_cmd_wrong");
  const std::filesystem::path spec = folder.Path() / "spec.json";
  std::ofstream(spec) << R"({"generator": "random_pallet"})";
  const auto with_spec =
      RunPalletlab("render " + spec.string() + " --out " + (folder.Path() / "a").string());
  EXPECT_EQ(with_spec.exit_code, 1);
  EXPECT_THAT(with_spec.err, HasSubstr("a dataset spec, not a scene file"));
  const std::filesystem::path scene = folder.Path() / "scene.json";
  std::ofstream(scene) << scenes::SceneToJson(scenes::DefaultScene());
  const std::filesystem::path file = folder.Path() / "notes.txt";
  std::ofstream(file) << "notes";
  const auto onto_file = RunPalletlab("render " + scene.string() + " --out " + file.string());
  EXPECT_EQ(onto_file.exit_code, 1);
  EXPECT_THAT(onto_file.err, HasSubstr("is a file, not a folder"));
}

// A render that fails once it has begun writing (here the disk refuses files beyond 2 KiB, as a
// full disk would) removes what it wrote, so the rerun does not meet "not empty".
TEST(RenderCommand, AFailedRenderLeavesNoFolderBehind) {
  const TempFolder folder("render_cmd_fail");
  scenes::Scene scene = scenes::DefaultScene();
  scene.rig = SmallRig();
  const std::filesystem::path file = folder.Path() / "scene.json";
  std::ofstream(file) << scenes::SceneToJson(scene);
  const std::filesystem::path out = folder.Path() / "out";
  const std::filesystem::path empty = folder.Path() / "empty";
  std::filesystem::create_directories(empty);
  // The child inherits the limit and the ignored SIGXFSZ, so its writes fail with EFBIG.
  rlimit before{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &before), 0);
  rlimit small = before;
  small.rlim_cur = 2048;
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const auto into_new = RunPalletlab("render " + file.string() + " --out " + out.string());
  const auto into_empty = RunPalletlab("render " + file.string() + " --out " + empty.string());
  ::setrlimit(RLIMIT_FSIZE, &before);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(into_new.exit_code, 1);
  EXPECT_THAT(into_new.err, HasSubstr("dataset.json: write failed"));
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(into_empty.exit_code, 1);
  EXPECT_TRUE(std::filesystem::is_directory(empty));
  EXPECT_TRUE(std::filesystem::is_empty(empty));
}

}  // namespace
}  // namespace palletlab::tools
