#include "cad/gltf_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "tests/testing/eigen_matchers.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::cad {
namespace {

using ::palletlab::testing::IsNear;
using ::testing::HasSubstr;

constexpr std::size_t kMaxBytes = std::size_t{1} << 26;
constexpr std::size_t kMaxTriangles = std::size_t{1} << 22;

class GltfIoTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& name, const std::string& bytes) {
    return temp_.Write("models/" + name, bytes);
  }
  // A one-triangle glTF whose buffer is the external file `uri` of `byte_length` bytes.
  std::string TriangleGltf(const std::string& uri, int byte_length) {
    return R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
           R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
           R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
           R"("min":[0,0,0],"max":[1,1,0]}],)"
           R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
           R"("buffers":[{"uri":")" +
           uri + R"(","byteLength":)" + std::to_string(byte_length) + "}]}";
  }
  std::string TriangleBin() {
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    return std::string(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  const ::palletlab::testing::TempFolder temp_{"gltf_" + ::palletlab::testing::CurrentTestName()};
  const std::filesystem::path folder_ = temp_.Subfolder("models");
};

TriangleMesh Tetrahedron() {
  TriangleMesh mesh;
  mesh.vertices_mm = {{0, 0, 0}, {40, 0, 0}, {0, 30, 0}, {0, 0, 20}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return mesh;
}

TEST_F(GltfIoTest, WrittenFilesAreMetresYUpForEveryViewer) {
  for (const char* name : {"part.glb", "part.gltf"}) {
    const std::filesystem::path file = folder_ / name;
    WriteGltf(Tetrahedron(), file);
    const GltfReadResult read = ReadGltf(file, kMaxBytes, kMaxTriangles);
    ASSERT_EQ(read.mesh.vertices_mm.size(), 4u) << name;
    EXPECT_EQ(read.mesh.triangles, Tetrahedron().triangles) << name;
    // (x, y, z) mm → (x, z, -y) m.
    EXPECT_THAT(read.mesh.vertices_mm[1], IsNear(Eigen::Vector3d(0.040, 0, 0), 1e-12)) << name;
    EXPECT_THAT(read.mesh.vertices_mm[2], IsNear(Eigen::Vector3d(0, 0, -0.030), 1e-12)) << name;
    EXPECT_THAT(read.mesh.vertices_mm[3], IsNear(Eigen::Vector3d(0, 0.020, 0), 1e-12)) << name;
  }
  std::ifstream glb(folder_ / "part.glb", std::ios::binary);
  char magic[4] = {};
  glb.read(magic, 4);
  EXPECT_EQ(std::string(magic, 4), "glTF");
}

TEST_F(GltfIoTest, ReadsExternalBufferInsideTheFolder) {
  Write("tri.bin", TriangleBin());
  const GltfReadResult read =
      ReadGltf(Write("tri.gltf", TriangleGltf("tri.bin", 36)), kMaxBytes, kMaxTriangles);
  ASSERT_EQ(read.mesh.triangles.size(), 1u);
  EXPECT_THAT(read.mesh.vertices_mm[1], IsNear(Eigen::Vector3d(1, 0, 0), 0.0));
}

TEST_F(GltfIoTest, RefusesUriOutsideTheFolder) {
  // The parent folder holds a readable file, so only the confinement can refuse it.
  std::ofstream(folder_.parent_path() / "outside.bin", std::ios::binary) << TriangleBin();
  for (const std::string uri : {"../outside.bin", "../../etc/hostname", "/etc/hostname"}) {
    const std::filesystem::path file = Write("escape.gltf", TriangleGltf(uri, 36));
    try {
      ReadGltf(file, kMaxBytes, kMaxTriangles);
      ADD_FAILURE() << uri << " was read";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(file.string())) << uri;
      EXPECT_THAT(e.what(), HasSubstr("refused to open")) << uri;
      // tinygltf joins an absolute uri to the folder, so that one is merely missing inside it.
      if (uri[0] == '.') {
        EXPECT_THAT(e.what(), HasSubstr("outside the model's folder")) << uri;
      }
    }
  }
}

TEST_F(GltfIoTest, RefusesUriNamingAFolder) {
  std::filesystem::create_directories(folder_ / "sub");
  const std::filesystem::path file = Write("folder.gltf", TriangleGltf("sub", 36));
  try {
    ReadGltf(file, kMaxBytes, kMaxTriangles);
    ADD_FAILURE() << "a folder was read as a buffer";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(file.string()));
    EXPECT_THAT(e.what(), HasSubstr("not a regular file"));
  }
}

TEST_F(GltfIoTest, RejectsGlbWithHugeChunkLength) {
  WriteGltf(Tetrahedron(), folder_ / "good.glb");
  std::ifstream stream(folder_ / "good.glb", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(stream)), {});
  const std::uint32_t huge = 0xfffffff0u;
  std::string chunk = bytes;
  std::memcpy(chunk.data() + 12, &huge, 4);  // JSON chunk length
  std::string truncated = bytes.substr(0, bytes.size() - 10);
  for (const auto& [name, content, expected] :
       {std::tuple<std::string, std::string, std::string>{"chunk.glb", chunk, "past the end"},
        {"truncated.glb", truncated, "truncated"},
        {"short.glb", "glTF\x02", "too short"}}) {
    const std::filesystem::path file = Write(name, content);
    try {
      ReadGltf(file, kMaxBytes, kMaxTriangles);
      ADD_FAILURE() << name << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(file.string())) << name;
      EXPECT_THAT(e.what(), HasSubstr(expected)) << name;
    }
  }
}

TEST_F(GltfIoTest, RejectsAccessorPastItsBuffer) {
  Write("tri.bin", TriangleBin());
  std::string gltf = TriangleGltf("tri.bin", 36);
  gltf.replace(gltf.find("\"count\":3"), 9, "\"count\":4000");
  const std::filesystem::path file = Write("overrun.gltf", gltf);
  EXPECT_THROW(ReadGltf(file, kMaxBytes, kMaxTriangles), std::runtime_error);
}

TEST(GltfIo, ReadsTwoCylinderEngine) {
  const std::filesystem::path file =
      "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "assimp-testmodels not installed";
  const GltfReadResult read = ReadGltf(file, kMaxBytes, kMaxTriangles);
  EXPECT_GT(read.mesh.triangles.size(), 100000u);
  EXPECT_LT(read.mesh.triangles.size(), 150000u);
}

}  // namespace
}  // namespace palletlab::cad
