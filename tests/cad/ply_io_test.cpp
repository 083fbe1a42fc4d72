#include "cad/ply_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "cad/mesh_repair.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::cad {
namespace {

class PlyIoTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& name, const std::string& bytes) {
    return temp_.Write(name, bytes);
  }
  const ::palletlab::testing::TempFolder temp_{"ply_" + ::palletlab::testing::CurrentTestName()};
  const std::filesystem::path folder_ = temp_.Path();
};

// Random float-representable vertices (so float32 storage is exact) and random triangles.
TriangleMesh RandomMesh(int vertices, int triangles, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coordinate(-150.0f, 150.0f);
  std::uniform_int_distribution<int> index(0, vertices - 1);
  TriangleMesh mesh;
  for (int i = 0; i < vertices; ++i) {
    mesh.vertices_mm.emplace_back(coordinate(rng), coordinate(rng), coordinate(rng));
  }
  for (int i = 0; i < triangles; ++i)
    mesh.triangles.emplace_back(index(rng), index(rng), index(rng));
  return mesh;
}

TEST_F(PlyIoTest, BinaryRoundTripIsExact) {
  const TriangleMesh mesh = RandomMesh(500, 900, 7);
  const std::filesystem::path file = folder_ / "model.ply";
  WritePly(mesh, file, PlyFormat::kBinaryLittleEndian);
  const TriangleMesh read = ReadPly(file);
  EXPECT_EQ(read.vertices_mm, mesh.vertices_mm);
  EXPECT_EQ(read.triangles, mesh.triangles);
  // Nothing left behind by the atomic write.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder_), {}), 1);
}

TEST_F(PlyIoTest, AsciiRoundTripIsExactForFloatValues) {
  const TriangleMesh mesh = RandomMesh(200, 300, 11);
  const std::filesystem::path file = folder_ / "model_ascii.ply";
  WritePly(mesh, file, PlyFormat::kAscii);
  const TriangleMesh read = ReadPly(file);
  EXPECT_EQ(read.vertices_mm, mesh.vertices_mm);
  EXPECT_EQ(read.triangles, mesh.triangles);
}

TEST_F(PlyIoTest, DoubleCoordinatesKeepFloatPrecision) {
  TriangleMesh mesh;
  mesh.vertices_mm = {{0.1, 0.2, 0.3}, {100.123456789, 0, 0}, {0, 1.0 / 3.0, 0}};
  mesh.triangles = {{0, 1, 2}};
  const std::filesystem::path file = folder_ / "double.ply";
  WritePly(mesh, file, PlyFormat::kBinaryLittleEndian);
  const TriangleMesh read = ReadPly(file);
  ASSERT_EQ(read.vertices_mm.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((read.vertices_mm[i] - mesh.vertices_mm[i]).norm(), 1e-5) << i;  // float32, mm
  }
}

TEST_F(PlyIoTest, WritesBopHeader) {
  TriangleMesh mesh;
  mesh.vertices_mm = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  const std::filesystem::path file = folder_ / "obj_000001.ply";
  WritePly(mesh, file, PlyFormat::kBinaryLittleEndian);
  std::ifstream stream(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(stream)), {});
  for (const char* line : {"format binary_little_endian 1.0\n",
                           "element vertex 3\n",
                           "property float x\n",
                           "property float nz\n",
                           "element face 1\n",
                           "property list uchar int vertex_indices\n"}) {
    EXPECT_THAT(bytes, ::testing::HasSubstr(line));
  }
}

TEST_F(PlyIoTest, ReadsBigEndianQuadsAndExtraProperties) {
  std::string ply =
      "ply\nformat binary_big_endian 1.0\ncomment x\nelement vertex 4\nproperty double x\n"
      "property double y\nproperty double z\nproperty uchar red\nelement face 1\n"
      "property list uchar uint vertex_indices\nproperty float quality\nend_header\n";
  auto put_be = [&ply](const void* value, std::size_t size) {
    const auto* raw = static_cast<const char*>(value);
    for (std::size_t i = size; i-- > 0;) ply.push_back(raw[i]);
  };
  const double corners[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
  for (const auto& corner : corners) {
    for (const double c : corner) put_be(&c, sizeof(c));
    ply.push_back('\x07');
  }
  ply.push_back('\x04');
  for (std::uint32_t i = 0; i < 4; ++i) put_be(&i, sizeof(i));
  const float quality = 1.0f;
  put_be(&quality, sizeof(quality));
  const TriangleMesh mesh = ReadPly(Write("be.ply", ply));
  ASSERT_EQ(mesh.vertices_mm.size(), 4u);
  EXPECT_EQ(mesh.vertices_mm[2], Eigen::Vector3d(2, 2, 0));
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.triangles[1], Eigen::Vector3i(0, 2, 3));
}

TEST_F(PlyIoTest, MalformedFilesGiveErrorsNamingTheFile) {
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  const std::pair<std::string, std::string> cases[] = {
      {"empty.ply", ""},
      {"no_magic.ply", "plyx\n"},
      {"no_end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"},
      {"truncated.ply", header + std::string(20, '\0')},
      {"huge_count.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000000\nproperty float x\n"
       "property float y\nproperty float z\nend_header\n"},
      {"huge_list.ply", header + std::string(36, '\0') + "\xff" + std::string(8, '\0')},
      {"bad_ascii.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"
       "1 2 banana\n"},
      {"no_faces.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n1 2 3\n"},
  };
  for (const auto& [name, bytes] : cases) {
    const std::filesystem::path file = Write(name, bytes);
    try {
      ReadPly(file);
      ADD_FAILURE() << name << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(file.string())) << name;
    }
  }
}

}  // namespace
}  // namespace palletlab::cad
