#include "scenes/sweep.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "scenes/scene_json.h"

namespace palletlab::scenes {
namespace {

// The scene JSON with the fields a sweep axis may change removed.
nlohmann::json WithoutAxisFields(const Scene& scene, const std::string& axis) {
  nlohmann::json json = nlohmann::json::parse(SceneToJson(scene));
  if (axis == "occlusion") {
    json.erase("clutter");
  } else if (axis == "light_intensity" || axis == "light_direction" || axis == "tube_count") {
    json.erase("lights");
  } else if (axis == "roughness" || axis == "metalness") {
    json.erase("materials");
    for (nlohmann::json& part : json.at("parts")) part.erase("material");
  } else if (axis == "sensor_noise") {
    json.at("sensor").erase("read_noise_electrons");
  } else if (axis == "baseline" || axis == "distance") {
    json.erase("rig");
  }
  return json;
}

TEST(Sweep, EveryBuiltInSweepChangesOnlyItsAxis) {
  for (const std::string& axis : SweepAxisNames()) {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_" + axis);
    // The render seed differs per frame by design (one noise realisation per frame).
    Scene base = spec.base;
    const nlohmann::json expected = WithoutAxisFields(base, axis);
    const std::vector<GeneratedFrame> frames = ExpandDatasetSpec(spec);
    ASSERT_GE(frames.size(), 4u) << axis;
    for (const GeneratedFrame& frame : frames) {
      Scene seeded = frame.scene;
      seeded.render.seed = base.render.seed;
      EXPECT_EQ(WithoutAxisFields(seeded, axis), expected) << axis << " " << frame;
      EXPECT_EQ(frame.labels.at("sweep_axis"), axis);
      EXPECT_EQ(frame.labels.at("sweep_value"),
                LabelNumber(spec.sweep.Values()[frame.frame_index]));
    }
    // ... and does change it: consecutive frames differ.
    for (size_t k = 1; k < frames.size(); ++k) {
      EXPECT_NE(SceneToJson(frames[k].scene), SceneToJson(frames[k - 1].scene)) << axis << k;
    }
    for (const int k : {0, static_cast<int>(frames.size()) - 1}) {
      EXPECT_EQ(SceneToJson(GenerateFrame(spec, k).scene), SceneToJson(frames[k].scene)) << axis;
    }
  }
}

TEST(Sweep, OcclusionMovesABoxAcrossThePartOnTheCamerasSide) {
  const DatasetSpec spec = BuiltInDatasetSpec("sweep_occlusion");
  const std::vector<GeneratedFrame> frames = ExpandDatasetSpec(spec);
  const std::vector<double> values = spec.sweep.Values();
  for (const GeneratedFrame& frame : frames) {
    ASSERT_EQ(frame.scene.clutter.size(), 1u);
    const Eigen::Vector3d centre = frame.scene.clutter[0].world_from_item.translation();
    const double offset = values[frame.frame_index];
    EXPECT_NEAR(centre.x(), spec.base.parts[0].xy_mm.x() + offset, 1e-9);
    EXPECT_LT(centre.y(), spec.base.parts[0].xy_mm.y() - 10.0);  // towards the cameras (−y)
    EXPECT_NEAR(centre.z(), spec.sweep.occluder_size_mm.z() / 2, 1e-9);
    EXPECT_EQ(frame.labels.at("occluder_offset_mm"), LabelNumber(offset));
  }
}

TEST(Sweep, AxisValuesReachTheScene) {
  {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_light_intensity");
    const GeneratedFrame frame = GenerateFrame(spec, 7);  // factor 2
    EXPECT_NEAR(frame.scene.lights[0].radiance.x(), 2.0 * spec.base.lights[0].radiance.x(), 1e-12);
    EXPECT_EQ(frame.scene.lights.back().radiance, spec.base.lights.back().radiance);  // ambient
  }
  {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_light_direction");
    const GeneratedFrame frame = GenerateFrame(spec, 6);  // 90°
    EXPECT_NEAR(frame.scene.lights[0].axis.y(), 1.0, 1e-12);
    EXPECT_NEAR(frame.scene.lights[0].position_mm.x(), 300.0, 1e-9);
  }
  {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_tube_count");
    for (int k = 0; k < 4; ++k) {
      int tubes = 0;
      for (const Light& l : GenerateFrame(spec, k).scene.lights)
        tubes += l.type == LightType::kTube;
      EXPECT_EQ(tubes, k + 1);
    }
  }
  {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_roughness");
    const GeneratedFrame frame = GenerateFrame(spec, 0);
    EXPECT_EQ(frame.scene.materials.at(frame.scene.parts[0].material).roughness, 0.02);
  }
  {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_metalness");
    const Material zero = GenerateFrame(spec, 0).scene.materials.at("sweep_material");
    EXPECT_EQ(zero.kappa, Eigen::Vector3d::Zero());
    EXPECT_EQ(zero.eta, Eigen::Vector3d::Constant(1.5));
    const Material one = GenerateFrame(spec, 4).scene.materials.at("sweep_material");
    EXPECT_EQ(one.kappa, MaterialPreset("steel")->kappa);
  }
  {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_baseline");
    const Scene scene = GenerateFrame(spec, 0).scene;  // 60 mm
    EXPECT_NEAR(
        (scene.rig.left.world_from_cam.translation() - scene.rig.right.world_from_cam.translation())
            .norm(),
        60.0,
        1e-9);
  }
  {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_distance");
    const Scene scene = GenerateFrame(spec, 5).scene;  // 1000 mm
    EXPECT_NEAR(scene.rig.left.world_from_cam.translation().norm(), 1000.0, 1e-9);
  }
  {
    const DatasetSpec spec = BuiltInDatasetSpec("sweep_sensor_noise");
    EXPECT_EQ(GenerateFrame(spec, 4).scene.sensor.read_noise_electrons, 40.0);
  }
}

TEST(Sweep, FromToStepsAndErrors) {
  SweepOptions options;
  options.from = 1.0;
  options.to = 2.0;
  options.steps = 3;
  EXPECT_EQ(options.Values(), (std::vector<double>{1.0, 1.5, 2.0}));
  options.values = {4.0};
  EXPECT_EQ(options.Values(), (std::vector<double>{4.0}));
  options.axis = "colour";
  EXPECT_THROW(options.Check(), std::invalid_argument);
  DatasetSpec spec = BuiltInDatasetSpec("sweep_occlusion");
  spec.base.parts.clear();
  EXPECT_THROW(spec.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::scenes
