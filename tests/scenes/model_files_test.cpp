#include "scenes/model_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;

// A 40 × 20 × 10 mm box centred at (0, 0, 5), with its 8 corners as the wireframe's vertices, a
// circle on top and the box's half-turn about z as symmetry.
cad::Part BoxPart(int obj_id) {
  cad::Part part;
  part.obj_id = obj_id;
  part.name = "box_" + std::to_string(obj_id);
  part.material = cad::MaterialClass::kAluminium;
  for (int i = 0; i < 8; ++i) {
    part.mesh.vertices_mm.emplace_back(
        i & 1 ? 20.0 : -20.0, i & 2 ? 10.0 : -10.0, i & 4 ? 10.0 : 0.0);
  }
  // Outward-wound faces of the box (corner i has bits x, y, z).
  const int faces[6][4] = {
      {0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    part.mesh.triangles.emplace_back(f[0], f[1], f[2]);
    part.mesh.triangles.emplace_back(f[0], f[2], f[3]);
  }
  part.wireframe.vertices_mm = part.mesh.vertices_mm;
  part.wireframe.edges = {{0, 1, false}, {1, 3, false}, {3, 2, true}};
  part.wireframe.circles.push_back(
      {Eigen::Vector3d(1.0 / 3.0, 0, 10), Eigen::Vector3d::UnitZ(), 2.5});
  part.wireframe.symmetries.discrete.push_back(
      testing::Pose(M_PI, Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0, 0, 0)));
  return part;
}

cad::Part CylinderLikePart() {
  cad::Part part = BoxPart(2);
  part.name = "round";
  part.wireframe.symmetries.discrete = {
      Eigen::Isometry3d::Identity(),
      testing::Pose(M_PI, Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 0, 10))};
  part.wireframe.symmetries.continuous.push_back(
      {Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0.5, 0, 0)});
  return part;
}

TEST(ModelFiles, ModelsInfoHasBopKeysAndOmitsTheIdentity) {
  const std::map<int, ModelInfo> infos = {{1, ModelInfoOf(BoxPart(1))},
                                          {2, ModelInfoOf(CylinderLikePart())}};
  const nlohmann::json json = nlohmann::json::parse(ModelsInfoToJson(infos));
  const nlohmann::json& box = json.at("1");
  EXPECT_DOUBLE_EQ(box.at("diameter").get<double>(), std::sqrt(40.0 * 40 + 20 * 20 + 10 * 10));
  EXPECT_EQ(box.at("min_x").get<double>(), -20.0);
  EXPECT_EQ(box.at("size_y").get<double>(), 20.0);
  EXPECT_EQ(box.at("size_z").get<double>(), 10.0);
  ASSERT_EQ(box.at("symmetries_discrete").size(), 1u);  // the half-turn; no identity
  EXPECT_EQ(box.at("symmetries_discrete")[0].size(), 16u);
  EXPECT_EQ(box.at("symmetries_discrete")[0][0].get<double>(), -1.0);
  EXPECT_FALSE(box.contains("symmetries_continuous"));
  const nlohmann::json& round = json.at("2");
  EXPECT_EQ(round.at("symmetries_discrete")[0][11].get<double>(), 10.0);  // t_z in mm, row-major
  EXPECT_EQ(round.at("symmetries_continuous")[0].at("offset")[0].get<double>(), 0.5);

  const std::map<int, ModelInfo> read = ModelsInfoFromJson(ModelsInfoToJson(infos), "mi.json");
  ASSERT_EQ(read.size(), 2u);
  const cad::SymmetryGroup& group = read.at(2).symmetries;
  ASSERT_EQ(group.discrete.size(), 2u);
  EXPECT_EQ(group.discrete[0].matrix(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(group.discrete[1].matrix(),
            CylinderLikePart().wireframe.symmetries.discrete[1].matrix());
  EXPECT_EQ(group.continuous[0].offset_mm, Eigen::Vector3d(0.5, 0, 0));
  EXPECT_EQ(read.at(1).box.max_mm, Eigen::Vector3d(20, 10, 10));
}

TEST(ModelFiles, FolderRoundTripKeepsWireframesExactlyAndMeshesAsFloat) {
  const testing::TempFolder folder("model_files");
  const std::vector<cad::Part> parts = {BoxPart(1), CylinderLikePart()};
  WriteModelFiles(parts, folder.Path() / "models");
  EXPECT_TRUE(std::filesystem::exists(folder.Path() / "models/obj_000002.ply"));
  const std::vector<cad::Part> read = ReadModelFiles(folder.Path() / "models");
  ASSERT_EQ(read.size(), 2u);
  for (size_t i = 0; i < parts.size(); ++i) {
    SCOPED_TRACE(parts[i].name);
    EXPECT_EQ(read[i].obj_id, parts[i].obj_id);
    EXPECT_EQ(read[i].name, parts[i].name);
    EXPECT_EQ(read[i].material, parts[i].material);
    const cad::WireframeModel& a = read[i].wireframe;
    const cad::WireframeModel& b = parts[i].wireframe;
    EXPECT_EQ(a.vertices_mm, b.vertices_mm);
    ASSERT_EQ(a.edges.size(), b.edges.size());
    for (size_t e = 0; e < a.edges.size(); ++e) {
      EXPECT_EQ(a.edges[e].start, b.edges[e].start);
      EXPECT_EQ(a.edges[e].end, b.edges[e].end);
      EXPECT_EQ(a.edges[e].seam, b.edges[e].seam);
    }
    EXPECT_EQ(a.circles[0].centre_mm, b.circles[0].centre_mm);
    EXPECT_EQ(a.circles[0].radius_mm, b.circles[0].radius_mm);
    ASSERT_EQ(a.symmetries.discrete.size(), b.symmetries.discrete.size());
    for (size_t s = 0; s < a.symmetries.discrete.size(); ++s) {
      EXPECT_EQ(a.symmetries.discrete[s].matrix(), b.symmetries.discrete[s].matrix());
    }
    EXPECT_EQ(a.symmetries.continuous.size(), b.symmetries.continuous.size());
    // The PLY stores float32; these coordinates are exact in float.
    EXPECT_EQ(read[i].mesh.vertices_mm, parts[i].mesh.vertices_mm);
    EXPECT_EQ(read[i].mesh.triangles, parts[i].mesh.triangles);
  }
}

TEST(ModelFiles, BadWireFileNamesFileAndPath) {
  const std::string text = WireframeFileToJson(BoxPart(1));
  const auto message = [](const std::string& json) {
    try {
      WireframeFileFromJson(json, "w.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  std::string bad_edge = text;
  bad_edge.replace(bad_edge.find("\"end\": 3"), 8, "\"end\": 9");
  EXPECT_THAT(message(bad_edge), HasSubstr("w.json: /edges/1"));
  std::string bad_type = text;
  bad_type.replace(bad_type.find("\"radius_mm\": 2.5"), 16, "\"radius_mm\": \"2.5\"");
  EXPECT_THAT(message(bad_type), HasSubstr("w.json: /circles/0/radius_mm"));
  std::string unknown = text;
  unknown.replace(unknown.find("\"name\""), 6, "\"nmae\"");
  EXPECT_THAT(message(unknown), HasSubstr("w.json"));
}

TEST(ModelFiles, DuplicateObjIdsAreRefused) {
  const testing::TempFolder folder("model_files_duplicate");
  EXPECT_THROW(WriteModelFiles({BoxPart(1), BoxPart(1)}, folder.Path()), std::invalid_argument);
}

}  // namespace
}  // namespace palletlab::scenes
