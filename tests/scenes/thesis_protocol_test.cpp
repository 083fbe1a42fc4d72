#include "scenes/thesis_protocol.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>

#include "scenes/footprint.h"
#include "scenes/frame_random.h"
#include "scenes/scene_json.h"

namespace palletlab::scenes {
namespace {

TEST(ThesisProtocol, BuiltInSpecExpandsToTheDocumentedCountWithTheTableOfParts) {
  const DatasetSpec spec = BuiltInDatasetSpec("thesis_protocol");
  const std::vector<ThesisProtocolPart> plan = ThesisProtocolPlan(spec.thesis_protocol);
  ASSERT_EQ(plan.size(), 13u);
  std::cout << "thesis_protocol (min_pose_probability " << spec.thesis_protocol.min_pose_probability
            << "):\n  part             positions  frames  probabilities\n";
  int total = 0;
  for (const ThesisProtocolPart& part : plan) {
    std::cout << "  " << std::left << std::setw(17) << part.part << std::setw(11)
              << part.stable_poses.size() << std::setw(8) << part.frames;
    for (const double p : part.pose_probabilities) std::cout << " " << std::setprecision(3) << p;
    std::cout << "\n";
    EXPECT_GE(part.stable_poses.size(), 1u) << part;
    EXPECT_LE(part.stable_poses.size(), 3u) << part;
    EXPECT_EQ(part.frames % 8, 0) << part;
    EXPECT_EQ(part.frames, 8 * static_cast<int>(part.stable_poses.size())) << part;
    total += part.frames;
  }
  std::cout << "  total frames: " << total << "\n";
  // 28 positions (documented in scenes/thesis_protocol.h); the thesis had 200 pairs.
  EXPECT_EQ(total, 224);
  EXPECT_EQ(FrameCount(spec), 224);
  EXPECT_GE(total, 180);
  EXPECT_LE(total, 230);
}

TEST(ThesisProtocol, SomaProtocolCountsAndTable) {
  const DatasetSpec spec = BuiltInDatasetSpec("soma_protocol");
  int total = 0;
  std::cout << "soma_protocol:\n";
  for (const ThesisProtocolPart& part : ThesisProtocolPlan(spec.thesis_protocol)) {
    std::cout << "  " << part << "\n";
    EXPECT_GE(part.stable_poses.size(), 1u);
    EXPECT_LE(part.stable_poses.size(), 3u);
    total += part.frames;
  }
  EXPECT_EQ(total, 168);
  EXPECT_EQ(FrameCount(spec), 168);
}

TEST(ThesisProtocol, PositionsAreDistinctAndAboveTheThreshold) {
  const ThesisProtocolOptions options;
  for (const ThesisProtocolPart& part : ThesisProtocolPlan(options)) {
    const PartRestShapes& shapes = CataloguePartRestShapes(part.part);
    for (size_t i = 0; i < part.stable_poses.size(); ++i) {
      if (i > 0) {
        EXPECT_GE(part.pose_probabilities[i], options.min_pose_probability) << part;
        EXPECT_LE(part.pose_probabilities[i], part.pose_probabilities[i - 1]) << part;
      }
      // The representative pose belongs to exactly one position: no two used poses share one.
      int owners = 0;
      for (const cad::StablePosition& position : shapes.positions) {
        for (size_t j = 0; j < part.stable_poses.size(); ++j) {
          const bool has_i =
              std::count(position.poses.begin(), position.poses.end(), part.stable_poses[i]) > 0;
          const bool has_j =
              std::count(position.poses.begin(), position.poses.end(), part.stable_poses[j]) > 0;
          if (has_i && has_j && i != j) ADD_FAILURE() << part << ": poses share a position";
        }
        owners += std::count(position.poses.begin(), position.poses.end(), part.stable_poses[i]);
      }
      EXPECT_EQ(owners, 1) << part;
    }
  }
}

TEST(ThesisProtocol, FramesTurnByFortyFiveDegreesAboutTheFixedPoint) {
  DatasetSpec spec = BuiltInDatasetSpec("thesis_protocol");
  spec.thesis_protocol.centre_xy_mm << 10.0, -5.0;
  const std::vector<GeneratedFrame> frames = ExpandDatasetSpec(spec);
  ASSERT_EQ(frames.size(), 224u);
  std::map<std::string, int> per_part;
  for (size_t k = 0; k < frames.size(); ++k) {
    const GeneratedFrame& frame = frames[k];
    EXPECT_EQ(frame.frame_index, static_cast<int>(k));
    ASSERT_EQ(frame.scene.parts.size(), 1u);
    const PlacedPart& part = frame.scene.parts[0];
    EXPECT_EQ(part.yaw_deg, 45.0 * static_cast<double>(k % 8)) << frame;
    EXPECT_EQ(part.xy_mm, Eigen::Vector2d(10.0, -5.0)) << frame;
    EXPECT_EQ(frame.labels.at("part"), part.part);
    EXPECT_EQ(frame.labels.at("stable_pose"), std::to_string(part.stable_pose));
    EXPECT_EQ(frame.labels.at("yaw_deg"), LabelNumber(part.yaw_deg));
    EXPECT_EQ(frame.scene.render.seed, FrameStreamKey(spec.seed, static_cast<int>(k), "render"));
    // Within a series of eight, only the yaw changes.
    if (k % 8 != 0) {
      EXPECT_EQ(part.part, frames[k - 1].scene.parts[0].part);
      EXPECT_EQ(part.stable_pose, frames[k - 1].scene.parts[0].stable_pose);
    }
    ++per_part[part.part];
  }
  for (const auto& [name, count] : per_part) EXPECT_EQ(count % 8, 0) << name;
}

TEST(ThesisProtocol, FrameAloneEqualsFrameInFullExpansion) {
  const DatasetSpec spec = BuiltInDatasetSpec("thesis_protocol");
  const std::vector<GeneratedFrame> frames = ExpandDatasetSpec(spec);
  for (const int k : {0, 7, 8, 100, 223}) {
    const GeneratedFrame alone = GenerateFrame(spec, k);
    EXPECT_EQ(SceneToJson(alone.scene), SceneToJson(frames[k].scene)) << k;
    EXPECT_EQ(alone.labels, frames[k].labels) << k;
  }
  EXPECT_THROW(GenerateFrame(spec, 224), std::invalid_argument);
  EXPECT_THROW(GenerateFrame(spec, -1), std::invalid_argument);
}

TEST(ThesisProtocol, ThresholdZeroAndMaxPosesOneBoundTheCount) {
  ThesisProtocolOptions options;
  options.max_poses = 1;
  EXPECT_EQ(ThesisProtocolFrameCount(options), 13 * 8);
  options.max_poses = 3;
  options.min_pose_probability = 0.0;
  options.yaw_steps = 4;
  options.yaw_step_deg = 90;
  int expected = 0;
  for (const std::string& name : options.parts) {
    expected += 4 * std::min<int>(3, CataloguePartRestShapes(name).positions.size());
  }
  EXPECT_EQ(ThesisProtocolFrameCount(options), expected);
  EXPECT_GT(expected, 224 / 2);
  options.parts = {"no_such_part"};
  EXPECT_THROW(ThesisProtocolFrameCount(options), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::scenes
