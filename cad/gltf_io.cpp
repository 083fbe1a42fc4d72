#include "cad/gltf_io.h"

// Why tinygltf is compiled here rather than taken from Debian's libtinygltf.so: that library
// matches its header (built with stb_image and the default file-system callbacks; the class layout
// does not depend on the TINYGLTF_NO_* defines), but libdraco.so.7, which assimp links, exports its
// own, different tinygltf under the same mangled names (tinygltf::TinyGLTF::LoadBinaryFromMemory,
// ...). Whichever library the dynamic linker meets first wins, and in our executables that is
// draco: calls made through Debian's header land in draco's copy and corrupt the heap ("free():
// invalid pointer"). So we compile Debian's header (2.7.0, with the CVE-2022-3008 fix) once, in
// this file, under a namespace of our own, without images (we need geometry only) and without
// default file-system access (only our confined callbacks can open files).
#include <fstream>  // needed by the writer even under TINYGLTF_NO_FS

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
#define tinygltf palletlab_tinygltf
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "cad/file_io.h"

namespace palletlab::cad {
namespace {

std::runtime_error GltfError(const std::filesystem::path& file, const std::string& reason) {
  return std::runtime_error(file.string() + ": " + reason);
}

// State of the confined file-system callbacks.
struct ConfinedFs {
  std::filesystem::path folder;  // canonical
  std::size_t max_bytes = 0;
  std::vector<std::string> refused;
};

// The canonical form of `name` when it is a regular file inside the model's folder (symbolic
// links resolved first, so a link pointing out is refused too).
std::optional<std::filesystem::path> ConfinedPath(const ConfinedFs& fs,
                                                  const std::string& name,
                                                  std::string* why) {
  std::filesystem::path candidate(name);
  if (candidate.is_relative()) candidate = fs.folder / candidate;
  std::error_code error;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(candidate, error);
  if (error) {
    *why = "cannot resolve";
    return std::nullopt;
  }
  const auto [folder_end, unused] =
      std::mismatch(fs.folder.begin(), fs.folder.end(), canonical.begin(), canonical.end());
  if (folder_end != fs.folder.end()) {
    *why = "outside the model's folder " + fs.folder.string();
    return std::nullopt;
  }
  if (!std::filesystem::is_regular_file(canonical, error)) {
    *why = "not a regular file";
    return std::nullopt;
  }
  const std::uintmax_t size = std::filesystem::file_size(canonical, error);
  if (error || size > fs.max_bytes) {
    *why = "larger than the limit of " + std::to_string(fs.max_bytes) + " bytes";
    return std::nullopt;
  }
  return canonical;
}

bool ConfinedFileExists(const std::string& name, void* user_data) {
  auto* fs = static_cast<ConfinedFs*>(user_data);
  std::string why;
  if (ConfinedPath(*fs, name, &why)) return true;
  fs->refused.push_back("refused to open '" + name + "': " + why);
  return false;
}

// No `~` or variable expansion: paths are taken literally.
std::string LiteralPath(const std::string& name, void*) { return name; }

bool ConfinedReadWholeFile(std::vector<unsigned char>* out,
                           std::string* err,
                           const std::string& name,
                           void* user_data) {
  auto* fs = static_cast<ConfinedFs*>(user_data);
  std::string why;
  const std::optional<std::filesystem::path> path = ConfinedPath(*fs, name, &why);
  if (!path) {
    fs->refused.push_back("refused to open '" + name + "': " + why);
    if (err) *err += "refused to open '" + name + "': " + why + "\n";
    return false;
  }
  try {
    const std::string bytes = ReadFileCapped(*path, fs->max_bytes);
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const std::exception& e) {
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
}

bool RefuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is disabled while reading\n";
  return false;
}

// We need geometry only: images are neither decoded nor kept.
bool IgnoreImage(tinygltf::Image*,
                 const int,
                 std::string*,
                 std::string*,
                 int,
                 int,
                 const unsigned char*,
                 int,
                 void*) {
  return true;
}

std::uint32_t ReadU32(const std::string& bytes, std::size_t offset) {
  std::uint32_t value = 0;
  std::memcpy(&value, bytes.data() + offset, sizeof(value));
  return value;  // GLB is little-endian, as is every platform we build for.
}

// tinygltf and assimp trust the GLB chunk lengths; check the container before parsing.
void CheckGlbContainer(const std::filesystem::path& file, const std::string& bytes) {
  if (bytes.size() < 20)
    throw GltfError(file, "GLB file too short (" + std::to_string(bytes.size()) + " bytes)");
  if (bytes.compare(0, 4, "glTF") != 0) throw GltfError(file, "not a GLB file (no 'glTF' magic)");
  const std::uint32_t version = ReadU32(bytes, 4);
  if (version != 2)
    throw GltfError(file, "GLB version " + std::to_string(version) + ", only 2 is supported");
  const std::uint32_t length = ReadU32(bytes, 8);
  if (length != bytes.size()) {
    throw GltfError(file,
                    "GLB header says " + std::to_string(length) + " bytes but the file has " +
                        std::to_string(bytes.size()) + " (truncated or corrupt)");
  }
  std::size_t offset = 12;
  int chunk = 0;
  while (offset < bytes.size()) {
    if (bytes.size() - offset < 8) throw GltfError(file, "GLB chunk header truncated");
    const std::uint32_t chunk_length = ReadU32(bytes, offset);
    const std::uint32_t chunk_type = ReadU32(bytes, offset + 4);
    if (chunk_length > bytes.size() - offset - 8) {
      throw GltfError(file,
                      "GLB chunk " + std::to_string(chunk) + " claims " +
                          std::to_string(chunk_length) + " bytes, past the end of the file");
    }
    if (chunk == 0 && chunk_type != 0x4E4F534Au)
      throw GltfError(file, "first GLB chunk is not JSON");
    offset += 8 + chunk_length;
    ++chunk;
  }
}

// Byte range of `count` elements of `element_bytes` with `stride` inside a buffer, or an error.
struct ElementRange {
  const unsigned char* first = nullptr;
  std::size_t stride = 0;
};

ElementRange CheckedRange(const std::filesystem::path& file,
                          const tinygltf::Model& model,
                          const tinygltf::Accessor& accessor,
                          std::size_t element_bytes,
                          const std::string& what) {
  if (accessor.sparse.isSparse)
    throw GltfError(file, what + ": sparse accessors are not supported");
  if (accessor.bufferView < 0 ||
      accessor.bufferView >= static_cast<int>(model.bufferViews.size())) {
    throw GltfError(file, what + ": accessor has no valid bufferView");
  }
  const tinygltf::BufferView& view = model.bufferViews[accessor.bufferView];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) {
    throw GltfError(file, what + ": bufferView names no valid buffer");
  }
  const std::vector<unsigned char>& data = model.buffers[view.buffer].data;
  const std::size_t stride = view.byteStride == 0 ? element_bytes : view.byteStride;
  if (stride < element_bytes) throw GltfError(file, what + ": byteStride smaller than an element");
  // All in size_t with each step checked, so a crafted offset cannot wrap around.
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
    throw GltfError(file, what + ": bufferView extends past its buffer");
  }
  if (accessor.count == 0) return {data.data(), stride};
  if (accessor.byteOffset > view.byteLength)
    throw GltfError(file, what + ": accessor offset past its bufferView");
  const std::size_t available = view.byteLength - accessor.byteOffset;
  if (available < element_bytes || (accessor.count - 1) > (available - element_bytes) / stride) {
    throw GltfError(file,
                    what + ": accessor of " + std::to_string(accessor.count) +
                        " elements extends past its bufferView");
  }
  return {data.data() + view.byteOffset + accessor.byteOffset, stride};
}

Eigen::Matrix4d NodeMatrix(const std::filesystem::path& file, const tinygltf::Node& node) {
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) matrix(i % 4, i / 4) = node.matrix[i];  // column-major
  } else {
    Eigen::Affine3d trs = Eigen::Affine3d::Identity();
    if (node.translation.size() == 3) {
      trs.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
    }
    if (node.rotation.size() == 4) {  // x, y, z, w
      Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      if (!(q.norm() > 0.0))
        throw GltfError(file, "node '" + node.name + "' has a zero rotation quaternion");
      trs.rotate(q.normalized());
    }
    if (node.scale.size() == 3)
      trs.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
    matrix = trs.matrix();
  }
  if (!matrix.allFinite())
    throw GltfError(file, "node '" + node.name + "' has a non-finite transform");
  return matrix;
}

class SceneFlattener {
 public:
  SceneFlattener(const std::filesystem::path& file,
                 const tinygltf::Model& model,
                 std::size_t max_triangles,
                 GltfReadResult& result)
      : file_(file), model_(model), max_triangles_(max_triangles), result_(result) {}

  void AddNode(int node_index, const Eigen::Matrix4d& scene_from_parent, int depth) {
    constexpr int kMaxDepth = 64;
    if (node_index < 0 || node_index >= static_cast<int>(model_.nodes.size())) {
      throw GltfError(file_, "node index " + std::to_string(node_index) + " out of range");
    }
    if (depth > kMaxDepth) {
      throw GltfError(file_,
                      "node hierarchy deeper than " + std::to_string(kMaxDepth) + " (a cycle?)");
    }
    const tinygltf::Node& node = model_.nodes[node_index];
    const Eigen::Matrix4d scene_from_node = scene_from_parent * NodeMatrix(file_, node);
    if (node.mesh >= 0) AddMesh(node.mesh, scene_from_node);
    for (const int child : node.children) AddNode(child, scene_from_node, depth + 1);
  }

  void AddMesh(int mesh_index, const Eigen::Matrix4d& scene_from_mesh) {
    if (mesh_index >= static_cast<int>(model_.meshes.size())) {
      throw GltfError(file_, "mesh index " + std::to_string(mesh_index) + " out of range");
    }
    const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      AddPrimitive(mesh.primitives[p],
                   scene_from_mesh,
                   "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(p));
    }
  }

 private:
  void AddPrimitive(const tinygltf::Primitive& primitive,
                    const Eigen::Matrix4d& scene_from_mesh,
                    const std::string& what) {
    if (primitive.mode != TINYGLTF_MODE_TRIANGLES &&
        primitive.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        primitive.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      result_.notes.push_back("skipped " + what + ": points or lines (mode " +
                              std::to_string(primitive.mode) + ")");
      return;
    }
    const auto position = primitive.attributes.find("POSITION");
    if (position == primitive.attributes.end() || position->second < 0 ||
        position->second >= static_cast<int>(model_.accessors.size())) {
      result_.notes.push_back("skipped " + what + ": no POSITION attribute");
      return;
    }
    const tinygltf::Accessor& positions = model_.accessors[position->second];
    if (positions.type != TINYGLTF_TYPE_VEC3 ||
        positions.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
      result_.notes.push_back("skipped " + what + ": POSITION is not float VEC3 (quantized?)");
      return;
    }
    const ElementRange range =
        CheckedRange(file_, model_, positions, 3 * sizeof(float), what + " POSITION");
    const std::size_t base = result_.mesh.vertices_mm.size();
    const int vertex_count =
        static_cast<int>(std::min<std::size_t>(positions.count, std::numeric_limits<int>::max()));
    for (int i = 0; i < vertex_count; ++i) {
      float xyz[3];
      std::memcpy(xyz, range.first + static_cast<std::size_t>(i) * range.stride, sizeof(xyz));
      const Eigen::Vector4d p(xyz[0], xyz[1], xyz[2], 1.0);
      result_.mesh.vertices_mm.push_back((scene_from_mesh * p).head<3>());
    }

    std::vector<int> indices;
    if (primitive.indices >= 0) {
      if (primitive.indices >= static_cast<int>(model_.accessors.size())) {
        throw GltfError(file_, what + ": indices accessor out of range");
      }
      const tinygltf::Accessor& accessor = model_.accessors[primitive.indices];
      std::size_t bytes = 0;
      if (accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) bytes = 1;
      if (accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) bytes = 2;
      if (accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) bytes = 4;
      if (bytes == 0 || accessor.type != TINYGLTF_TYPE_SCALAR) {
        throw GltfError(file_, what + ": indices are not unsigned byte/short/int scalars");
      }
      const ElementRange index_range =
          CheckedRange(file_, model_, accessor, bytes, what + " indices");
      indices.reserve(accessor.count);
      for (std::size_t i = 0; i < accessor.count; ++i) {
        std::uint32_t value = 0;
        std::memcpy(&value, index_range.first + i * index_range.stride, bytes);
        indices.push_back(value < static_cast<std::uint32_t>(vertex_count) ? static_cast<int>(value)
                                                                           : -1);
      }
    } else {
      for (int i = 0; i < vertex_count; ++i) indices.push_back(i);
    }

    // A mirroring transform reverses the winding; swap two corners to keep it counter-clockwise.
    const bool mirrored = scene_from_mesh.topLeftCorner<3, 3>().determinant() < 0.0;
    auto add = [&](int a, int b, int c) {
      if (result_.mesh.triangles.size() >= max_triangles_) {
        throw GltfError(file_, "more than " + std::to_string(max_triangles_) + " triangles");
      }
      auto global = [&](int local) { return local < 0 ? -1 : static_cast<int>(base) + local; };
      if (mirrored) std::swap(b, c);
      result_.mesh.triangles.emplace_back(global(a), global(b), global(c));
    };
    const std::size_t n = indices.size();
    if (primitive.mode == TINYGLTF_MODE_TRIANGLES) {
      for (std::size_t i = 0; i + 2 < n; i += 3) add(indices[i], indices[i + 1], indices[i + 2]);
    } else if (primitive.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t i = 0; i + 2 < n; ++i) {
        if (i % 2 == 0) {
          add(indices[i], indices[i + 1], indices[i + 2]);
        } else {
          add(indices[i + 1], indices[i], indices[i + 2]);
        }
      }
    } else {
      for (std::size_t i = 1; i + 1 < n; ++i) add(indices[0], indices[i], indices[i + 1]);
    }
  }

  const std::filesystem::path& file_;
  const tinygltf::Model& model_;
  std::size_t max_triangles_;
  GltfReadResult& result_;
};

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

}  // namespace

GltfReadResult ReadGltf(const std::filesystem::path& file,
                        std::size_t max_file_bytes,
                        std::size_t max_triangles) {
  const std::string bytes = ReadFileCapped(file, max_file_bytes);
  if (bytes.empty()) throw GltfError(file, "empty file");
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    throw GltfError(file, "file too large for tinygltf");
  const bool binary = bytes.compare(0, 4, "glTF") == 0;
  if (binary) CheckGlbContainer(file, bytes);

  std::error_code error;
  ConfinedFs fs;
  fs.folder = std::filesystem::canonical(std::filesystem::absolute(file).parent_path(), error);
  if (error) throw GltfError(file, "cannot resolve its folder: " + error.message());
  fs.max_bytes = max_file_bytes;

  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltf::FsCallbacks{
      &ConfinedFileExists, &LiteralPath, &ConfinedReadWholeFile, &RefuseWrite, &fs});
  loader.SetImageLoader(&IgnoreImage, nullptr);
  tinygltf::Model model;
  std::string err;
  std::string warn;
  bool ok = false;
  try {
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    const auto size = static_cast<unsigned int>(bytes.size());
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, size, fs.folder.string())
                : loader.LoadASCIIFromString(
                      &model, &err, &warn, bytes.data(), size, fs.folder.string());
  } catch (const std::exception& e) {
    throw GltfError(file, std::string("tinygltf failed: ") + e.what());
  }
  GltfReadResult result;
  for (std::string& line : SplitLines(warn)) result.notes.push_back("tinygltf: " + line);
  for (std::string& line : fs.refused) result.notes.push_back(line);
  if (!ok) {
    std::string reason = err.empty() ? "tinygltf could not parse it" : err;
    while (!reason.empty() && reason.back() == '\n') reason.pop_back();
    for (char& c : reason) c = c == '\n' ? ';' : c;
    // tinygltf only says "File not found"; say why we refused it.
    for (const std::string& refusal : fs.refused) reason += "; " + refusal;
    throw GltfError(file, reason);
  }
  for (const std::string& extension : model.extensionsRequired) {
    if (extension == "KHR_draco_mesh_compression" || extension == "EXT_meshopt_compression" ||
        extension == "KHR_mesh_quantization") {
      throw GltfError(file,
                      "requires extension " + extension + " (compressed geometry), not supported");
    }
    result.notes.push_back("ignored required extension " + extension);
  }

  SceneFlattener flattener(file, model, max_triangles, result);
  if (!model.scenes.empty()) {
    const int scene =
        model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size())
            ? model.defaultScene
            : 0;
    for (const int node : model.scenes[scene].nodes)
      flattener.AddNode(node, Eigen::Matrix4d::Identity(), 0);
  } else if (!model.nodes.empty()) {
    std::vector<bool> is_child(model.nodes.size(), false);
    for (const tinygltf::Node& node : model.nodes) {
      for (const int child : node.children) {
        if (child >= 0 && child < static_cast<int>(is_child.size())) is_child[child] = true;
      }
    }
    for (int i = 0; i < static_cast<int>(model.nodes.size()); ++i) {
      if (!is_child[i]) flattener.AddNode(i, Eigen::Matrix4d::Identity(), 0);
    }
  } else {
    for (int i = 0; i < static_cast<int>(model.meshes.size()); ++i)
      flattener.AddMesh(i, Eigen::Matrix4d::Identity());
  }
  return result;
}

void WriteGltf(const TriangleMesh& mesh, const std::filesystem::path& file) {
  if (mesh.vertices_mm.empty() || mesh.triangles.empty()) {
    throw std::invalid_argument("WriteGltf " + file.string() + ": the mesh is empty");
  }
  const int vertex_count = static_cast<int>(mesh.vertices_mm.size());
  std::vector<unsigned char> buffer;
  buffer.reserve(mesh.vertices_mm.size() * 12 + mesh.triangles.size() * 12);
  std::vector<double> min_mm(3, std::numeric_limits<double>::infinity());
  std::vector<double> max_mm(3, -std::numeric_limits<double>::infinity());
  auto append = [&buffer](const void* value, std::size_t size) {
    const auto* raw = static_cast<const unsigned char*>(value);
    buffer.insert(buffer.end(), raw, raw + size);
  };
  for (const Eigen::Vector3d& v : mesh.vertices_mm) {
    for (int k = 0; k < 3; ++k) {
      const float c = static_cast<float>(v[k]);
      if (!std::isfinite(c))
        throw std::invalid_argument("WriteGltf " + file.string() + ": non-finite vertex");
      append(&c, sizeof(c));
      // The spec wants the accessor bounds of the stored (float) values.
      min_mm[k] = std::min(min_mm[k], static_cast<double>(c));
      max_mm[k] = std::max(max_mm[k], static_cast<double>(c));
    }
  }
  const std::size_t positions_bytes = buffer.size();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if ((t.array() < 0).any() || (t.array() >= vertex_count).any()) {
      throw std::invalid_argument("WriteGltf " + file.string() + ": triangle index out of range");
    }
    for (int k = 0; k < 3; ++k) {
      const auto index = static_cast<std::uint32_t>(t[k]);
      append(&index, sizeof(index));
    }
  }

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "palletlab";
  tinygltf::Buffer gltf_buffer;
  gltf_buffer.data = std::move(buffer);
  const std::size_t total_bytes = gltf_buffer.data.size();
  model.buffers.push_back(std::move(gltf_buffer));

  tinygltf::BufferView positions_view;
  positions_view.buffer = 0;
  positions_view.byteOffset = 0;
  positions_view.byteLength = positions_bytes;
  positions_view.target = TINYGLTF_TARGET_ARRAY_BUFFER;
  tinygltf::BufferView indices_view;
  indices_view.buffer = 0;
  indices_view.byteOffset = positions_bytes;
  indices_view.byteLength = total_bytes - positions_bytes;
  indices_view.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
  model.bufferViews = {positions_view, indices_view};

  tinygltf::Accessor positions;
  positions.bufferView = 0;
  positions.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  positions.type = TINYGLTF_TYPE_VEC3;
  positions.count = mesh.vertices_mm.size();
  positions.minValues = min_mm;
  positions.maxValues = max_mm;
  tinygltf::Accessor indices;
  indices.bufferView = 1;
  indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  indices.type = TINYGLTF_TYPE_SCALAR;
  indices.count = mesh.triangles.size() * 3;
  model.accessors = {positions, indices};

  tinygltf::Primitive primitive;
  primitive.attributes["POSITION"] = 0;
  primitive.indices = 1;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh gltf_mesh;
  gltf_mesh.primitives.push_back(primitive);
  model.meshes.push_back(gltf_mesh);

  // Column-major: scale mm → m and rotate z-up (part frame) into glTF's y-up: (x, y, z) → (x, z,
  // -y).
  tinygltf::Node node;
  node.name =
      "palletlab part (vertices in mm; this node scales to metres and turns z-up into y-up)";
  node.mesh = 0;
  constexpr double kMetresPerMm = 1e-3;
  node.matrix = {kMetresPerMm, 0, 0, 0, 0, 0, -kMetresPerMm, 0, 0, kMetresPerMm, 0, 0, 0, 0, 0, 1};
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::string extension = file.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) {
    return static_cast<char>(std::tolower(c));
  });
  const bool binary = extension == ".glb";
  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(
          &model, stream, /*prettyPrint=*/!binary, /*writeBinary=*/binary)) {
    throw std::runtime_error(file.string() + ": tinygltf could not serialise the model");
  }
  WriteFileAtomically(file, stream.str());
}

}  // namespace palletlab::cad
