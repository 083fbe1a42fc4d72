#include "scenes/model_files.h"

#include <set>
#include <stdexcept>

#include "cad/file_io.h"
#include "cad/ply_io.h"
#include "scenes/bop_json.h"
#include "scenes/dataset_layout.h"
#include "scenes/json_reader.h"

namespace palletlab::scenes {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxJsonBytes = std::size_t{1} << 28;

json MatrixToJson16(const Eigen::Isometry3d& transform) {
  json out = json::array();
  const Eigen::Matrix4d& m = transform.matrix();
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) out.push_back(m(row, col));
  }
  return out;
}

Eigen::Isometry3d ReadRigid16(const json& value, const JsonLocation& at) {
  std::vector<double> numbers;
  ReadJsonValue(value, at, numbers);
  if (numbers.size() != 16) {
    ThrowJsonError(at,
                   "expected 16 numbers (4x4 row-major), got " + std::to_string(numbers.size()));
  }
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m(numbers.data());
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  if ((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      rotation.determinant() < 0.0 || m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 ||
      m(3, 3) != 1.0) {
    ThrowJsonError(at, "not a rigid transform (rotation with last row 0 0 0 1)");
  }
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = rotation;
  transform.translation() = m.topRightCorner<3, 1>();
  return transform;
}

bool IsIdentity(const Eigen::Isometry3d& transform) {
  return transform.matrix() == Eigen::Matrix4d::Identity();
}

json ContinuousToJson(const cad::ContinuousSymmetry& symmetry, const std::string& offset_key) {
  return {{"axis", ToJson(symmetry.axis)}, {offset_key, ToJson(symmetry.offset_mm)}};
}

cad::ContinuousSymmetry ReadContinuous(const json& value,
                                       const JsonLocation& at,
                                       const std::string& offset_key) {
  cad::ContinuousSymmetry symmetry;
  JsonObjectReader(value, at)
      .Required("axis", symmetry.axis)
      .Required(offset_key, symmetry.offset_mm)
      .Finish();
  if (std::abs(symmetry.axis.norm() - 1.0) > 1e-6) {
    ThrowJsonError(at.Child("axis"), "axis must be a unit vector");
  }
  return symmetry;
}

// Reads a JSON array at `key` of `reader` element by element.
template <typename Reader>
void ForEachElement(JsonObjectReader& reader, const std::string& key, const Reader& read) {
  const json* value = reader.Find(key);
  if (value == nullptr) return;
  const JsonLocation at = reader.At().Child(key);
  if (!value->is_array()) ThrowJsonError(at, "expected an array, got " + JsonTypeName(*value));
  for (size_t i = 0; i < value->size(); ++i) read((*value)[i], at.Child(i));
}

}  // namespace

ModelInfo ModelInfoOf(const cad::Part& part) {
  ModelInfo info;
  info.diameter_mm = cad::Diameter(part.mesh);
  info.box = cad::BoundingBox(part.mesh);
  info.symmetries = part.wireframe.symmetries;
  return info;
}

std::string ModelsInfoToJson(const std::map<int, ModelInfo>& infos) {
  std::map<int, json> entries;
  for (const auto& [obj_id, info] : infos) {
    const Eigen::Vector3d size = info.box.Size();
    json entry = {{"diameter", info.diameter_mm},
                  {"min_x", info.box.min_mm.x()},
                  {"min_y", info.box.min_mm.y()},
                  {"min_z", info.box.min_mm.z()},
                  {"size_x", size.x()},
                  {"size_y", size.y()},
                  {"size_z", size.z()}};
    // BOP lists the discrete symmetries without the identity and omits empty lists.
    json discrete = json::array();
    for (const Eigen::Isometry3d& s : info.symmetries.discrete) {
      if (!IsIdentity(s)) discrete.push_back(MatrixToJson16(s));
    }
    if (!discrete.empty()) entry["symmetries_discrete"] = discrete;
    if (!info.symmetries.continuous.empty()) {
      json continuous = json::array();
      for (const auto& s : info.symmetries.continuous) {
        continuous.push_back(ContinuousToJson(s, "offset"));
      }
      entry["symmetries_continuous"] = continuous;
    }
    entries.emplace(obj_id, entry);
  }
  return DumpFrameMap(entries);
}

std::map<int, ModelInfo> ModelsInfoFromJson(const std::string& text, const std::string& file) {
  std::map<int, ModelInfo> infos;
  const JsonLocation root{file, ""};
  for (const auto& [obj_id, value] : ParseFrameMap(text, file)) {
    const JsonLocation at = root.Child(std::to_string(obj_id));
    ModelInfo info;
    Eigen::Vector3d size;
    JsonObjectReader reader(value, at);
    reader.Required("diameter", info.diameter_mm)
        .Required("min_x", info.box.min_mm.x())
        .Required("min_y", info.box.min_mm.y())
        .Required("min_z", info.box.min_mm.z())
        .Required("size_x", size.x())
        .Required("size_y", size.y())
        .Required("size_z", size.z());
    info.box.max_mm = info.box.min_mm + size;
    ForEachElement(reader, "symmetries_discrete", [&](const json& element, const JsonLocation& a) {
      info.symmetries.discrete.push_back(ReadRigid16(element, a));
    });
    ForEachElement(
        reader, "symmetries_continuous", [&](const json& element, const JsonLocation& a) {
          info.symmetries.continuous.push_back(ReadContinuous(element, a, "offset"));
        });
    reader.Finish();
    infos.emplace(obj_id, std::move(info));
  }
  return infos;
}

std::string WireframeFileToJson(const cad::Part& part) {
  const cad::WireframeModel& model = part.wireframe;
  json vertices = json::array();
  for (const Eigen::Vector3d& v : model.vertices_mm) vertices.push_back(ToJson(v));
  json edges = json::array();
  for (const cad::WireframeEdge& e : model.edges) {
    edges.push_back({{"start", e.start}, {"end", e.end}, {"seam", e.seam}});
  }
  json circles = json::array();
  for (const cad::Circle3d& c : model.circles) {
    circles.push_back({{"centre_mm", ToJson(c.centre_mm)},
                       {"normal", ToJson(c.normal)},
                       {"radius_mm", c.radius_mm}});
  }
  json discrete = json::array();
  for (const Eigen::Isometry3d& s : model.symmetries.discrete)
    discrete.push_back(MatrixToJson16(s));
  json continuous = json::array();
  for (const auto& s : model.symmetries.continuous) {
    continuous.push_back(ContinuousToJson(s, "offset_mm"));
  }
  const json root = {{"obj_id", part.obj_id},
                     {"name", part.name},
                     {"material", std::string(cad::ToString(part.material))},
                     {"vertices_mm", vertices},
                     {"edges", edges},
                     {"circles", circles},
                     {"symmetries", {{"discrete", discrete}, {"continuous", continuous}}}};
  return root.dump(1) + "\n";
}

cad::Part WireframeFileFromJson(const std::string& text, const std::string& file) {
  const json root = ParseJsonText(text, file);
  const JsonLocation at{file, ""};
  cad::Part part;
  cad::WireframeModel& model = part.wireframe;
  JsonObjectReader reader(root, at);
  std::string material = std::string(cad::ToString(part.material));
  reader.Required("obj_id", part.obj_id).Required("name", part.name).Optional("material", material);
  try {
    part.material = cad::MaterialClassFromString(material);
  } catch (const std::invalid_argument& e) {
    ThrowJsonError(at.Child("material"), e.what());
  }
  ForEachElement(reader, "vertices_mm", [&](const json& element, const JsonLocation& a) {
    Eigen::Vector3d v;
    ReadJsonValue(element, a, v);
    model.vertices_mm.push_back(v);
  });
  const int vertex_count = static_cast<int>(model.vertices_mm.size());
  ForEachElement(reader, "edges", [&](const json& element, const JsonLocation& a) {
    cad::WireframeEdge edge;
    JsonObjectReader(element, a)
        .Required("start", edge.start)
        .Required("end", edge.end)
        .Optional("seam", edge.seam)
        .Finish();
    if (edge.start < 0 || edge.start >= vertex_count || edge.end < 0 || edge.end >= vertex_count) {
      ThrowJsonError(a, "vertex index out of range [0, " + std::to_string(vertex_count) + ")");
    }
    model.edges.push_back(edge);
  });
  ForEachElement(reader, "circles", [&](const json& element, const JsonLocation& a) {
    cad::Circle3d circle;
    JsonObjectReader(element, a)
        .Required("centre_mm", circle.centre_mm)
        .Required("normal", circle.normal)
        .Required("radius_mm", circle.radius_mm)
        .Finish();
    if (!(circle.radius_mm > 0.0)) ThrowJsonError(a.Child("radius_mm"), "must be positive");
    model.circles.push_back(circle);
  });
  if (const json* symmetries = reader.Find("symmetries")) {
    JsonObjectReader group(*symmetries, at.Child("symmetries"));
    if (group.Has("discrete")) model.symmetries.discrete.clear();
    ForEachElement(group, "discrete", [&](const json& element, const JsonLocation& a) {
      model.symmetries.discrete.push_back(ReadRigid16(element, a));
    });
    if (model.symmetries.discrete.empty() || !IsIdentity(model.symmetries.discrete.front())) {
      ThrowJsonError(at.Child("symmetries").Child("discrete"), "must start with the identity");
    }
    ForEachElement(group, "continuous", [&](const json& element, const JsonLocation& a) {
      model.symmetries.continuous.push_back(ReadContinuous(element, a, "offset_mm"));
    });
    group.Finish();
  }
  reader.Finish();
  return part;
}

std::string ModelPlyName(int obj_id) { return "obj_" + SixDigits(obj_id) + ".ply"; }

std::string ModelWireName(int obj_id) {
  std::string ply = ModelPlyName(obj_id);
  return ply.substr(0, ply.size() - 4) + ".wire.json";
}

void WriteModelFiles(const std::vector<cad::Part>& parts,
                     const std::filesystem::path& models_folder) {
  std::map<int, ModelInfo> infos;
  for (const cad::Part& part : parts) {
    if (part.obj_id <= 0 || part.obj_id > 999999) {
      throw std::invalid_argument("WriteModelFiles: obj_id " + std::to_string(part.obj_id) +
                                  " of '" + part.name + "' is outside [1, 999999]");
    }
    if (!infos.emplace(part.obj_id, ModelInfoOf(part)).second) {
      throw std::invalid_argument("WriteModelFiles: duplicate obj_id " +
                                  std::to_string(part.obj_id));
    }
  }
  std::filesystem::create_directories(models_folder);
  for (const cad::Part& part : parts) {
    cad::WritePly(
        part.mesh, models_folder / ModelPlyName(part.obj_id), cad::PlyFormat::kBinaryLittleEndian);
    cad::WriteFileAtomically(models_folder / ModelWireName(part.obj_id), WireframeFileToJson(part));
  }
  // Last, so a models_info.json present means every model file it lists was written.
  cad::WriteFileAtomically(models_folder / "models_info.json", ModelsInfoToJson(infos));
}

std::map<int, ModelInfo> ReadModelsInfoFile(const std::filesystem::path& file) {
  return ModelsInfoFromJson(cad::ReadFileCapped(file, kMaxJsonBytes), file.string());
}

std::vector<cad::Part> ReadModelFiles(const std::filesystem::path& models_folder) {
  const std::filesystem::path info_file = models_folder / "models_info.json";
  std::vector<cad::Part> parts;
  for (const auto& [obj_id, info] : ReadModelsInfoFile(info_file)) {
    const std::filesystem::path wire_file = models_folder / ModelWireName(obj_id);
    cad::Part part =
        WireframeFileFromJson(cad::ReadFileCapped(wire_file, kMaxJsonBytes), wire_file.string());
    if (part.obj_id != obj_id) {
      throw std::runtime_error(wire_file.string() + ": /obj_id: " + std::to_string(part.obj_id) +
                               " differs from the file name's " + std::to_string(obj_id));
    }
    part.mesh = cad::ReadPly(models_folder / ModelPlyName(obj_id));
    parts.push_back(std::move(part));
  }
  return parts;
}

std::ostream& operator<<(std::ostream& os, const ModelInfo& info) {
  os << "ModelInfo(diameter_mm=" << info.diameter_mm << ", box=" << info.box
     << ", discrete symmetries=" << info.symmetries.discrete.size() << ", continuous=[";
  for (size_t i = 0; i < info.symmetries.continuous.size(); ++i) {
    os << (i ? ", " : "") << info.symmetries.continuous[i];
  }
  return os << "])";
}

}  // namespace palletlab::scenes
