// `palletlab primitives` as a user runs it, on a one-frame dataset of one block rendered in the
// test (160 × 120 px, 2 samples per pixel).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "scenes/dataset_spec.h"
#include "scenes/default_rig.h"
#include "tests/scenes/dataset_fixtures.h"
#include "tests/testing/run_command.h"

namespace palletlab::tools {
namespace {

using scenes::testing::TempFolder;
using ::testing::HasSubstr;
using testing::RunPalletlab;

std::filesystem::path RenderTinyDataset(const std::filesystem::path& folder) {
  scenes::DatasetSpec spec;
  spec.generator = "random_pallet";
  spec.seed = 5;
  scenes::DefaultRigOptions rig;
  rig.width_px = 160;
  rig.height_px = 120;
  rig.region_mm = 120;
  spec.base.rig = scenes::DefaultRig(rig);
  spec.base.render.samples_per_pixel = 2;
  spec.random_pallet.frames = 1;
  spec.random_pallet.parts = {{"small_block", 1.0}};
  spec.random_pallet.min_parts = 1;
  spec.random_pallet.max_parts = 1;
  const std::filesystem::path spec_file = folder / "spec.json";
  std::ofstream(spec_file) << scenes::DatasetSpecToJson(spec);
  std::filesystem::path dataset = folder / "dataset";
  const auto made =
      RunPalletlab("dataset " + spec_file.string() + " --out " + dataset.string() + " --threads 2");
  EXPECT_EQ(made.exit_code, 0) << made.err;
  return dataset;
}

TEST(PrimitivesCommand, ScoresOursAndThePeersAndWritesSummaryAndOverlays) {
  const TempFolder folder("primitives_cmd");
  const std::filesystem::path dataset = RenderTinyDataset(folder.Path());
  const std::filesystem::path out = folder.Path() / "scored";
  const auto result =
      RunPalletlab("primitives --dataset " + dataset.string() + " --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("1 frames (2 images)"));
  EXPECT_THAT(result.out, HasSubstr("ours (thesis)"));
  EXPECT_THAT(result.out, HasSubstr("OpenCV LSD"));
  EXPECT_THAT(result.out, HasSubstr("small_block"));
  // The ellipse eligibility: exclusions by reason and the recall counting thin circles.
  EXPECT_THAT(result.out, HasSubstr("thin (minor axis < 3.0 px"));
  EXPECT_THAT(result.out, HasSubstr("counting the thin ones"));

  std::ifstream summary_file(out / "primitives.json");
  ASSERT_TRUE(summary_file.good());
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(summary["images"].size(), 2u);
  const nlohmann::json& ours = summary["methods"]["ours"]["overall"];
  EXPECT_EQ(ours["images"], 2);
  EXPECT_GT(ours["truth_lines"].get<int>(), 4);  // a block shows several edges in each view
  EXPECT_GT(ours["truth_lines_found"].get<int>(), 0);
  EXPECT_TRUE(ours.contains("truth_ellipses_excluded_thin"));
  EXPECT_TRUE(ours.contains("ellipse_recall_with_thin"));
  EXPECT_TRUE(ours.contains("truth_ellipses_edge_supported"));
  EXPECT_TRUE(summary["images"][0]["ours"]["truth_circles"].is_array());
  // A block has no cylinder, so no silhouette lines; every true detection lies on a model edge.
  EXPECT_EQ(ours["truth_limbs"], 0);
  EXPECT_EQ(ours["true_detected_lines"], ours["true_detected_lines_on_edges"]);
  EXPECT_TRUE(summary["images"][0]["ours"]["truth_limb_pieces"].is_array());
  EXPECT_TRUE(ours["truth_limbs_by_contrast"].contains("strong"));
  EXPECT_THAT(result.out, HasSubstr("'limb rec': the silhouette lines"));
  EXPECT_EQ(summary["scoring"]["min_ellipse_edge_fraction"], 0.4);
  EXPECT_THAT(result.out, HasSubstr("edge-supported circles"));
  // Where our time goes: every stage ran, and edges (smoothing, morphology, zero crossings,
  // thinning) cannot take no time on a 512 x 512 image.
  const nlohmann::json& stages = summary["methods"]["ours"]["stage_ms_per_image"];
  for (const char* stage : {"edges", "chains", "lines", "ellipses"}) {
    ASSERT_TRUE(stages.contains(stage)) << stage;
    EXPECT_GE(stages[stage].get<double>(), 0.0) << stage;
  }
  EXPECT_GT(stages["edges"].get<double>(), 0.0);
  EXPECT_THAT(result.out, HasSubstr("stages, ms per image (wall-clock): edges"));
  EXPECT_EQ(summary["scoring"]["min_minor_axis_px"], 3.0);
  EXPECT_TRUE(summary["methods"].contains("lsd"));
  const bool edge_drawing = summary["methods"].contains("edge_drawing");
  EXPECT_EQ(result.out.find("OpenCV EdgeDrawing") != std::string::npos, edge_drawing);

  // Ground truth, ours, LSD (and EdgeDrawing) side by side.
  const cv::Mat overlay = cv::imread((out / "overlays" / "000000_left.png").string());
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.rows, 120);
  EXPECT_EQ(overlay.cols, 160 * (edge_drawing ? 4 : 3));
  EXPECT_TRUE(std::filesystem::exists(out / "overlays" / "000000_right.png"));

  const auto canny = RunPalletlab("primitives --dataset " + dataset.string() +
                                  " --method canny --no-peers --no-limbs --frames 0:1");
  ASSERT_EQ(canny.exit_code, 0) << canny.err;
  EXPECT_THAT(canny.out, HasSubstr("ours (canny)"));
  EXPECT_THAT(canny.out, HasSubstr("limbs not scored (--no-limbs)"));
  EXPECT_THAT(canny.out, ::testing::Not(HasSubstr("OpenCV LSD")));

  const auto none = RunPalletlab("primitives --dataset " + dataset.string() + " --frames 3:5");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_THAT(none.err, HasSubstr("no frames"));
  const auto bad_range = RunPalletlab("primitives --dataset " + dataset.string() + " --frames 5");
  EXPECT_EQ(bad_range.exit_code, 1);
  EXPECT_THAT(bad_range.err, HasSubstr("--frames"));
}

TEST(PrimitivesCommand, HelpAndBadArguments) {
  const auto help = RunPalletlab("primitives --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option :
       {"--dataset", "--frames", "--out", "--method", "--preset", "--no-peers", "--no-limbs"}) {
    EXPECT_THAT(help.out, HasSubstr(option));
  }
  EXPECT_EQ(RunPalletlab("primitives").exit_code, 2);
  const TempFolder folder("primitives_cmd_bad");
  EXPECT_EQ(
      RunPalletlab("primitives --dataset " + folder.Path().string() + " --method sobel").exit_code,
      2);
  const auto missing = RunPalletlab("primitives --dataset " + (folder.Path() / "nope").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("nope"));
}

}  // namespace
}  // namespace palletlab::tools
