#include "cad/mesh_import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "cad/gltf_io.h"
#include "cad/ply_io.h"
#include "tests/testing/eigen_matchers.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::cad {
namespace {

using ::palletlab::testing::IsNear;
using ::testing::Contains;
using ::testing::HasSubstr;

const std::filesystem::path kModels = "/usr/share/assimp/models";

class MeshImportTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& name, const std::string& bytes) {
    return temp_.Write("models/" + name, bytes);
  }
  // Expects ImportMesh to throw a runtime_error naming `file` and containing `reason`.
  void ExpectError(const std::filesystem::path& file,
                   const std::string& reason,
                   const MeshImportOptions& options = {}) {
    try {
      const MeshImportResult result = ImportMesh(options, file);
      ADD_FAILURE() << file << " loaded: " << result;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(file.filename().string())) << file;
      EXPECT_THAT(e.what(), HasSubstr(reason)) << file;
    }
  }
  const ::palletlab::testing::TempFolder temp_{"import_" + ::palletlab::testing::CurrentTestName()};
  const std::filesystem::path folder_ = temp_.Subfolder("models");
};

const std::string kCubeObj =
    "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\nv 0 10 10\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

TEST_F(MeshImportTest, ObjCubeLoadsClosedWithReport) {
  const MeshImportResult result = ImportMesh({}, Write("cube.obj", kCubeObj));
  EXPECT_EQ(result.importer, "assimp:obj");
  EXPECT_EQ(result.mesh.triangles.size(), 12u);
  EXPECT_EQ(result.mesh.vertices_mm.size(), 8u);
  EXPECT_TRUE(result.edges.IsClosedManifold()) << result.edges;
  EXPECT_NEAR(Volume(result.mesh), 1000.0, 1e-9);
  EXPECT_THAT(result.notes, Contains(HasSubstr("assumed: the format carries no unit")));
  EXPECT_DOUBLE_EQ(result.mm_per_file_unit, 1.0);
}

TEST_F(MeshImportTest, UnitsScaleAndUpAxisAreApplied) {
  const std::filesystem::path file = Write("cube.obj", kCubeObj);
  const MeshImportResult inch = ImportMesh(
      {.units = LengthUnit::kInch, .scale = 0.5, .up_axis = UpAxis::kY, .isolate = false}, file);
  EXPECT_DOUBLE_EQ(inch.mm_per_file_unit, 12.7);
  const AxisAlignedBox box = BoundingBox(inch.mesh);
  // (x, y, z) → (x, -z, y): the file's y extent [0, 10] becomes z, its z extent becomes -y.
  EXPECT_THAT(box.min_mm, IsNear(Eigen::Vector3d(0, -127, 0), 1e-9));
  EXPECT_THAT(box.max_mm, IsNear(Eigen::Vector3d(127, 0, 127), 1e-9));
  EXPECT_NEAR(Volume(inch.mesh), 127.0 * 127.0 * 127.0, 1e-6);  // a rotation keeps the winding
}

TEST_F(MeshImportTest, GltfAndPlyRoundTripsGiveBackMillimetresZUp) {
  TriangleMesh mesh;
  mesh.vertices_mm = {{0, 0, 0}, {40, 0, 0}, {0, 30, 0}, {0, 0, 20}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  WriteGltf(mesh, folder_ / "part.glb");
  WritePly(mesh, folder_ / "part.ply", PlyFormat::kBinaryLittleEndian);
  for (const char* name : {"part.glb", "part.ply"}) {
    const MeshImportResult result = ImportMesh({}, folder_ / name);
    ASSERT_EQ(result.mesh.vertices_mm.size(), 4u) << name;
    ASSERT_EQ(result.mesh.triangles.size(), mesh.triangles.size()) << name;
    // Cleaning renumbers vertices in order of first use; compare corner positions.
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_THAT(result.mesh.vertices_mm[result.mesh.triangles[t][k]],
                    IsNear(mesh.vertices_mm[mesh.triangles[t][k]], 1e-9))
            << name << " triangle " << t;
      }
    }
    EXPECT_GT(Volume(result.mesh), 0.0) << name;
  }
  EXPECT_EQ(ImportMesh({}, folder_ / "part.glb").importer, "tinygltf");
  EXPECT_EQ(ImportMesh({}, folder_ / "part.ply").importer, "palletlab:ply");
}

TEST(MeshImport, TwoCylinderEngineGlb) {
  const std::filesystem::path file =
      kModels / "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "assimp-testmodels not installed";
  // The model's numbers are millimetres although glTF means metres: say so explicitly.
  const MeshImportResult result = ImportMesh({.units = LengthUnit::kMillimetre}, file);
  EXPECT_EQ(result.importer, "tinygltf");
  EXPECT_GT(result.mesh.triangles.size(), 100000u);
  const Eigen::Vector3d size_mm = BoundingBox(result.mesh).Size();
  EXPECT_GT(size_mm.maxCoeff(), 100.0) << size_mm.transpose();
  EXPECT_LT(size_mm.maxCoeff(), 2000.0) << size_mm.transpose();
  // With the spec's metres the engine would be ~1 km long: refused as an absurd size.
  try {
    ImportMesh({}, file);
    ADD_FAILURE() << "an engine in metres was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("absurd size"));
  }
}

TEST(MeshImport, SpiderBinaryStl) {
  const std::filesystem::path file = kModels / "STL/Spider_binary.stl";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "assimp-testmodels not installed";
  const MeshImportResult result = ImportMesh({}, file);
  EXPECT_EQ(result.importer, "assimp:stl");
  EXPECT_EQ(result.mesh.triangles.size() + static_cast<std::size_t>(result.dropped_triangles),
            (68484u - 84u) / 50u);
  EXPECT_GT(result.merged_vertices, 0);
  const double size_mm = BoundingBox(result.mesh).Size().maxCoeff();
  EXPECT_GT(size_mm, 1.0);
  EXPECT_LT(size_mm, 1000.0);
}

TEST(MeshImport, EveryInvalidTestModelGivesAnErrorOrAMesh) {
  const std::filesystem::path folder = kModels / "invalid";
  if (!std::filesystem::exists(folder)) GTEST_SKIP() << "assimp-testmodels not installed";
  int errors = 0;
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().filename() == "readme.txt") continue;
    try {
      const MeshImportResult result =
          ImportMesh({.cpu_limit_s = 10, .timeout_s = 20}, entry.path());
      EXPECT_FALSE(result.mesh.triangles.empty()) << entry.path();
      ++loaded;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(entry.path().filename().string()));
      ++errors;
    }
  }
  EXPECT_GE(errors, 11);  // the eleven empty files at least
  std::cerr << "invalid/: " << errors << " errors, " << loaded << " loaded\n";
}

TEST_F(MeshImportTest, EmptyFile) { ExpectError(Write("empty.stl", ""), "empty file"); }

TEST_F(MeshImportTest, TruncatedBinaryStl) {
  std::string stl(80, 'x');
  stl.replace(0, 5, "solid");  // binary STLs often start so; must not be taken for ASCII
  const std::uint32_t count = 1000;
  stl.append(reinterpret_cast<const char*>(&count), 4);
  stl.append(std::string(std::size_t{50} * 10, '\0'));
  ExpectError(Write("truncated.stl", stl), "truncated or corrupt binary STL");
}

TEST_F(MeshImportTest, Utf32BomStlIsRefused) {
  ExpectError(Write("bom.stl", std::string("\xFF\xFE\x00\x00s\0\0\0o\0\0\0", 12)),
              "UTF-32 byte-order mark");
}

TEST_F(MeshImportTest, NanVertexTrianglesAreDroppedWithARepairNote) {
  const MeshImportResult result =
      ImportMesh({}, Write("nan.obj", kCubeObj + "v nan 0 0\nf 1 2 9\n"));
  EXPECT_EQ(result.mesh.triangles.size(), 12u);
  EXPECT_EQ(result.dropped_triangles, 1);
  EXPECT_THAT(result.repairs, Contains(HasSubstr("NaN")));
}

TEST_F(MeshImportTest, ZeroAreaTrianglesAreDroppedWithCounts) {
  const MeshImportResult result =
      ImportMesh({}, Write("zero.obj", kCubeObj + "v 5 0 0\nf 1 9 2\nf 1 1 2\n"));
  EXPECT_EQ(result.mesh.triangles.size(), 12u);
  EXPECT_GE(result.dropped_triangles, 1);  // assimp may itself drop the repeated-index face
  EXPECT_THAT(result.repairs, Contains(HasSubstr("zero area")));
}

TEST_F(MeshImportTest, OnlyDegenerateTrianglesIsAnError) {
  ExpectError(Write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), "no valid triangle left");
}

TEST_F(MeshImportTest, AbsurdSizeIsAnError) {
  ExpectError(Write("huge.obj", "v 0 0 0\nv 1e9 0 0\nv 0 1e9 0\nf 1 2 3\n"), "absurd size");
  ExpectError(Write("tiny.obj", "v 0 0 0\nv 1e-3 0 0\nv 0 1e-3 0\nf 1 2 3\n"), "absurd size");
}

TEST_F(MeshImportTest, GlbWithHugeChunkLength) {
  TriangleMesh mesh;
  mesh.vertices_mm = {{0, 0, 0}, {40, 0, 0}, {0, 30, 0}};
  mesh.triangles = {{0, 1, 2}};
  WriteGltf(mesh, folder_ / "good.glb");
  std::ifstream stream(folder_ / "good.glb", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(stream)), {});
  const std::uint32_t huge = 0x7ffffff0u;
  std::memcpy(bytes.data() + 12, &huge, 4);
  // Also under a misleading extension: the magic bytes route it to tinygltf, not assimp.
  ExpectError(Write("huge_chunk.glb", bytes), "past the end of the file");
  ExpectError(Write("huge_chunk.obj", bytes), "past the end of the file");
}

TEST_F(MeshImportTest, GltfUriEscapesAndFoldersAreRefused) {
  std::filesystem::create_directories(folder_ / "sub");
  const std::string prefix =
      R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
      R"("bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36,"uri":")";
  ExpectError(Write("escape.gltf", prefix + R"(../../etc/hostname"}]})"),
              "outside the model's folder");
  ExpectError(Write("folder.gltf", prefix + R"(sub"}]})"), "not a regular file");
}

TEST_F(MeshImportTest, ObjMtllibOutsideTheFolderIsRefusedAndReported) {
  std::ofstream(folder_.parent_path() / "x.mtl") << "newmtl red\nKd 1 0 0\n";
  const MeshImportResult result =
      ImportMesh({}, Write("mtl.obj", "mtllib ../x.mtl\nmtllib ../../x\nusemtl red\n" + kCubeObj));
  EXPECT_EQ(result.mesh.triangles.size(), 12u);
  EXPECT_THAT(result.notes, Contains(HasSubstr("outside the model's folder")));
}

TEST_F(MeshImportTest, MissingFileAndFolder) {
  ExpectError(folder_ / "missing.stl", "no such file");
  ExpectError(folder_, "not a regular file");
}

TEST_F(MeshImportTest, FileSizeCap) {
  ExpectError(Write("big.obj", kCubeObj), "over max_file_bytes", {.max_file_bytes = 16});
}

TEST(MeshImportOptions, CheckRejectsBadValues) {
  EXPECT_THROW((MeshImportOptions{.scale = 0.0}.Check()), std::invalid_argument);
  EXPECT_THROW((MeshImportOptions{.cpu_limit_s = 0}.Check()), std::invalid_argument);
  EXPECT_THROW((MeshImportOptions{.max_size_mm = 0.001}.Check()), std::invalid_argument);
}

TEST(AssimpVersion, ReportsTheRuntimeLibrary) {
  EXPECT_THAT(AssimpVersion(), ::testing::StartsWith("5."));
}

}  // namespace
}  // namespace palletlab::cad
