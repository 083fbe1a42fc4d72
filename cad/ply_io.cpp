#include "cad/ply_io.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "cad/file_io.h"

namespace palletlab::cad {
namespace {

// Hand-written rather than a library because assimp's PLY importer is the hazard we avoid and no
// other PLY reader is among our dependencies; the format is small.

std::runtime_error PlyError(const std::filesystem::path& file, const std::string& reason) {
  return std::runtime_error(file.string() + ": " + reason);
}

enum class ScalarType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<ScalarType> ParseScalarType(std::string_view name) {
  if (name == "char" || name == "int8") return ScalarType::kInt8;
  if (name == "uchar" || name == "uint8") return ScalarType::kUint8;
  if (name == "short" || name == "int16") return ScalarType::kInt16;
  if (name == "ushort" || name == "uint16") return ScalarType::kUint16;
  if (name == "int" || name == "int32") return ScalarType::kInt32;
  if (name == "uint" || name == "uint32") return ScalarType::kUint32;
  if (name == "float" || name == "float32") return ScalarType::kFloat32;
  if (name == "double" || name == "float64") return ScalarType::kFloat64;
  return std::nullopt;
}

std::size_t SizeOf(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
    case ScalarType::kUint8:
      return 1;
    case ScalarType::kInt16:
    case ScalarType::kUint16:
      return 2;
    case ScalarType::kInt32:
    case ScalarType::kUint32:
    case ScalarType::kFloat32:
      return 4;
    case ScalarType::kFloat64:
      return 8;
  }
  return 1;
}

bool IsIntegral(ScalarType type) {
  return type != ScalarType::kFloat32 && type != ScalarType::kFloat64;
}

struct Property {
  std::string name;
  ScalarType type = ScalarType::kFloat32;  // item type for a list
  std::optional<ScalarType> list_count_type;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

enum class Encoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct Header {
  Encoding encoding = Encoding::kAscii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;
};

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

Header ParseHeader(const std::filesystem::path& file, std::string_view bytes) {
  if (bytes.empty()) throw PlyError(file, "empty file");
  if (bytes.substr(0, 4) != "ply\n" && bytes.substr(0, 5) != "ply\r\n") {
    throw PlyError(file, "not a PLY file (no 'ply' magic line)");
  }
  Header header;
  bool have_format = false;
  std::size_t pos = 0;
  int line_number = 0;
  while (true) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) throw PlyError(file, "header has no 'end_header' line");
    const std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    const std::vector<std::string_view> words = SplitWords(line);
    const std::string where = "header line " + std::to_string(line_number) + ": ";
    if (words.empty() || words[0] == "comment" || words[0] == "obj_info") continue;
    if (words[0] == "ply") continue;
    if (words[0] == "end_header") break;
    if (words[0] == "format") {
      if (words.size() != 3) throw PlyError(file, where + "malformed 'format' line");
      if (words[1] == "ascii") {
        header.encoding = Encoding::kAscii;
      } else if (words[1] == "binary_little_endian") {
        header.encoding = Encoding::kBinaryLittleEndian;
      } else if (words[1] == "binary_big_endian") {
        header.encoding = Encoding::kBinaryBigEndian;
      } else {
        throw PlyError(file, where + "unknown format '" + std::string(words[1]) + "'");
      }
      have_format = true;
    } else if (words[0] == "element") {
      if (words.size() != 3) throw PlyError(file, where + "malformed 'element' line");
      Element element;
      element.name = std::string(words[1]);
      const auto [ptr, ec] =
          std::from_chars(words[2].data(), words[2].data() + words[2].size(), element.count);
      if (ec != std::errc() || ptr != words[2].data() + words[2].size()) {
        throw PlyError(file, where + "bad element count '" + std::string(words[2]) + "'");
      }
      header.elements.push_back(std::move(element));
    } else if (words[0] == "property") {
      if (header.elements.empty()) throw PlyError(file, where + "property before any element");
      Property property;
      if (words.size() == 5 && words[1] == "list") {
        property.list_count_type = ParseScalarType(words[2]);
        const std::optional<ScalarType> item = ParseScalarType(words[3]);
        if (!property.list_count_type || !item || !IsIntegral(*property.list_count_type)) {
          throw PlyError(file, where + "bad list property types");
        }
        property.type = *item;
        property.name = std::string(words[4]);
      } else if (words.size() == 3) {
        const std::optional<ScalarType> type = ParseScalarType(words[1]);
        if (!type) throw PlyError(file, where + "unknown type '" + std::string(words[1]) + "'");
        property.type = *type;
        property.name = std::string(words[2]);
      } else {
        throw PlyError(file, where + "malformed 'property' line");
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      throw PlyError(file, where + "unknown keyword '" + std::string(words[0]) + "'");
    }
  }
  if (!have_format) throw PlyError(file, "header has no 'format' line");
  header.body_offset = pos;
  return header;
}

// Reads scalars from the body in either encoding, never past its end.
class BodyReader {
 public:
  BodyReader(const std::filesystem::path& file, std::string_view body, Encoding encoding)
      : file_(file), body_(body), encoding_(encoding) {}

  double ReadReal(ScalarType type) {
    if (encoding_ == Encoding::kAscii) {
      // A float property holds a float: round the decimal to it, as a binary file would store it.
      const double value = ReadAsciiReal();
      return type == ScalarType::kFloat32 ? static_cast<double>(static_cast<float>(value)) : value;
    }
    return ReadBinary(type);
  }

  // An integer value; ASCII tokens must be integers when the type is integral.
  std::int64_t ReadInteger(ScalarType type) {
    if (encoding_ == Encoding::kAscii) {
      if (!IsIntegral(type)) return RealToInteger(ReadAsciiReal());
      std::string_view token = NextToken();
      std::int64_t value = 0;
      const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
      if (ec != std::errc() || ptr != token.data() + token.size()) {
        throw PlyError(file_, "bad integer '" + std::string(token) + "' in the body");
      }
      return value;
    }
    return RealToInteger(ReadBinary(type));
  }

  std::size_t Remaining() const { return body_.size() - pos_; }

 private:
  // Integral value of a real; -1 (an invalid index and list length) when not representable.
  static std::int64_t RealToInteger(double value) {
    if (!std::isfinite(value) || std::fabs(value) > 9.0e18) return -1;
    return static_cast<std::int64_t>(value);
  }

  std::string_view NextToken() {
    while (pos_ < body_.size() && std::isspace(static_cast<unsigned char>(body_[pos_]))) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < body_.size() && !std::isspace(static_cast<unsigned char>(body_[pos_]))) ++pos_;
    if (pos_ == start) throw PlyError(file_, "truncated: the body ends before all elements");
    return body_.substr(start, pos_ - start);
  }

  double ReadAsciiReal() {
    const std::string_view token = NextToken();
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ptr != token.data() + token.size() ||
        (ec != std::errc() && ec != std::errc::result_out_of_range)) {
      // nan/inf spelled out are accepted by from_chars; anything else is an error.
      throw PlyError(file_, "bad number '" + std::string(token) + "' in the body");
    }
    return value;
  }

  double ReadBinary(ScalarType type) {
    const std::size_t size = SizeOf(type);
    if (Remaining() < size) throw PlyError(file_, "truncated: the body ends before all elements");
    unsigned char raw[8];
    std::memcpy(raw, body_.data() + pos_, size);
    pos_ += size;
    const bool swap =
        (encoding_ == Encoding::kBinaryBigEndian) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(raw, raw + size);
    switch (type) {
      case ScalarType::kInt8:
        return static_cast<double>(static_cast<std::int8_t>(raw[0]));
      case ScalarType::kUint8:
        return static_cast<double>(raw[0]);
      case ScalarType::kInt16:
        return Decode<std::int16_t>(raw);
      case ScalarType::kUint16:
        return Decode<std::uint16_t>(raw);
      case ScalarType::kInt32:
        return Decode<std::int32_t>(raw);
      case ScalarType::kUint32:
        return Decode<std::uint32_t>(raw);
      case ScalarType::kFloat32:
        return Decode<float>(raw);
      case ScalarType::kFloat64:
        return Decode<double>(raw);
    }
    return 0.0;
  }

  template <typename T>
  static double Decode(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return static_cast<double>(value);
  }

  const std::filesystem::path& file_;
  std::string_view body_;
  Encoding encoding_;
  std::size_t pos_ = 0;
};

// Smallest number of body bytes one instance of `element` can take, so a count in the header can
// be checked against the file size before anything is allocated.
std::size_t MinBytesPerInstance(const Element& element, Encoding encoding) {
  std::size_t bytes = 0;
  for (const Property& property : element.properties) {
    if (encoding == Encoding::kAscii) {
      bytes += 2;  // one digit and one separator
    } else {
      bytes += SizeOf(property.list_count_type.value_or(property.type));
    }
  }
  return bytes;
}

int ToIndex(std::int64_t value) {
  if (value < 0 || value > std::numeric_limits<int>::max()) return -1;  // RepairMesh drops it
  return static_cast<int>(value);
}

void AppendScalar(std::string& out, float value) {
  unsigned char raw[sizeof(float)];
  std::memcpy(raw, &value, sizeof(float));
  if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(float));
  out.append(reinterpret_cast<const char*>(raw), sizeof(float));
}

void AppendScalar(std::string& out, std::int32_t value) {
  unsigned char raw[sizeof(value)];
  std::memcpy(raw, &value, sizeof(value));
  if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(value));
  out.append(reinterpret_cast<const char*>(raw), sizeof(value));
}

// Area-weighted vertex normals (the BOP models carry nx ny nz); zero for isolated vertices.
std::vector<Eigen::Vector3d> VertexNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.vertices_mm.size(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_mm[t[0]];
    const Eigen::Vector3d weighted = (mesh.vertices_mm[t[1]] - a).cross(mesh.vertices_mm[t[2]] - a);
    for (int i = 0; i < 3; ++i) normals[t[i]] += weighted;
  }
  for (Eigen::Vector3d& n : normals) {
    const double norm = n.norm();
    n = norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
  }
  return normals;
}

}  // namespace

void WritePly(const TriangleMesh& mesh, const std::filesystem::path& file, PlyFormat format) {
  const int vertex_count = static_cast<int>(mesh.vertices_mm.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if ((t.array() < 0).any() || (t.array() >= vertex_count).any()) {
      throw std::invalid_argument("WritePly " + file.string() + ": triangle index out of range");
    }
  }
  const std::vector<Eigen::Vector3d> normals = VertexNormals(mesh);
  std::string out;
  out += "ply\n";
  out += format == PlyFormat::kAscii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
  out += "comment palletlab model, units mm\n";
  out += "element vertex " + std::to_string(mesh.vertices_mm.size()) + "\n";
  for (const char* name : {"x", "y", "z", "nx", "ny", "nz"}) {
    out += std::string("property float ") + name + "\n";
  }
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  if (format == PlyFormat::kAscii) {
    out.reserve(out.size() + mesh.vertices_mm.size() * 90 + mesh.triangles.size() * 30);
    char line[256];
    for (std::size_t i = 0; i < mesh.vertices_mm.size(); ++i) {
      const Eigen::Vector3f v = mesh.vertices_mm[i].cast<float>();
      const Eigen::Vector3f n = normals[i].cast<float>();
      // %.9g prints every float exactly (round-trips through strtof).
      std::snprintf(line,
                    sizeof(line),
                    "%.9g %.9g %.9g %.9g %.9g %.9g\n",
                    static_cast<double>(v.x()),
                    static_cast<double>(v.y()),
                    static_cast<double>(v.z()),
                    static_cast<double>(n.x()),
                    static_cast<double>(n.y()),
                    static_cast<double>(n.z()));
      out += line;
    }
    for (const Eigen::Vector3i& t : mesh.triangles) {
      std::snprintf(line, sizeof(line), "3 %d %d %d\n", t[0], t[1], t[2]);
      out += line;
    }
  } else {
    out.reserve(out.size() + mesh.vertices_mm.size() * 24 + mesh.triangles.size() * 13);
    for (std::size_t i = 0; i < mesh.vertices_mm.size(); ++i) {
      for (int k = 0; k < 3; ++k) AppendScalar(out, static_cast<float>(mesh.vertices_mm[i][k]));
      for (int k = 0; k < 3; ++k) AppendScalar(out, static_cast<float>(normals[i][k]));
    }
    for (const Eigen::Vector3i& t : mesh.triangles) {
      out.push_back(static_cast<char>(3));
      for (int k = 0; k < 3; ++k) AppendScalar(out, static_cast<std::int32_t>(t[k]));
    }
  }
  WriteFileAtomically(file, out);
}

TriangleMesh ReadPly(const std::filesystem::path& file, std::size_t max_file_bytes) {
  const std::string bytes = ReadFileCapped(file, max_file_bytes);
  const Header header = ParseHeader(file, bytes);
  const std::string_view body = std::string_view(bytes).substr(header.body_offset);
  BodyReader reader(file, body, header.encoding);

  TriangleMesh mesh;
  bool have_vertices = false;
  bool have_faces = false;
  for (const Element& element : header.elements) {
    if (element.count > 0 && element.properties.empty()) {
      throw PlyError(file, "element '" + element.name + "' has no properties");
    }
    const std::size_t min_bytes = MinBytesPerInstance(element, header.encoding);
    // +1: the last ASCII value needs no separator after it.
    if (element.count > (reader.Remaining() + 1) / std::max<std::size_t>(min_bytes, 1)) {
      throw PlyError(file,
                     "element '" + element.name + "' claims " + std::to_string(element.count) +
                         " entries, more than the " + std::to_string(reader.Remaining()) +
                         " remaining bytes can hold (truncated or corrupt)");
    }
    const bool is_vertex = element.name == "vertex" && !have_vertices;
    const bool is_face = element.name == "face" && !have_faces;
    int coordinate_slot[3] = {-1, -1, -1};
    int index_list = -1;
    for (int p = 0; p < static_cast<int>(element.properties.size()); ++p) {
      const Property& property = element.properties[p];
      if (is_vertex && !property.list_count_type) {
        if (property.name == "x") coordinate_slot[0] = p;
        if (property.name == "y") coordinate_slot[1] = p;
        if (property.name == "z") coordinate_slot[2] = p;
      }
      if (is_face && property.list_count_type &&
          (property.name == "vertex_indices" || property.name == "vertex_index")) {
        index_list = p;
      }
    }
    if (is_vertex && std::find(coordinate_slot, coordinate_slot + 3, -1) != coordinate_slot + 3) {
      throw PlyError(file, "element 'vertex' lacks a scalar x, y or z property");
    }
    if (is_face && index_list < 0) {
      throw PlyError(file, "element 'face' has no vertex_indices list");
    }
    if (is_vertex) mesh.vertices_mm.reserve(static_cast<std::size_t>(element.count));
    if (is_face) mesh.triangles.reserve(static_cast<std::size_t>(element.count));
    std::vector<int> polygon;
    for (std::uint64_t i = 0; i < element.count; ++i) {
      Eigen::Vector3d position = Eigen::Vector3d::Zero();
      for (int p = 0; p < static_cast<int>(element.properties.size()); ++p) {
        const Property& property = element.properties[p];
        if (property.list_count_type) {
          const std::int64_t n = reader.ReadInteger(*property.list_count_type);
          if (n < 0 || static_cast<std::uint64_t>(n) > reader.Remaining()) {
            throw PlyError(file,
                           "element '" + element.name + "' entry " + std::to_string(i) +
                               ": bad list length " + std::to_string(n));
          }
          polygon.clear();
          for (std::int64_t k = 0; k < n; ++k) {
            polygon.push_back(ToIndex(reader.ReadInteger(property.type)));
          }
          if (p == index_list) {
            if (n < 3) {
              throw PlyError(file,
                             "face " + std::to_string(i) + " has " + std::to_string(n) +
                                 " vertices (at least 3 needed)");
            }
            for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
              mesh.triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
            }
          }
        } else {
          const double value = reader.ReadReal(property.type);
          for (int axis = 0; axis < 3; ++axis) {
            if (is_vertex && coordinate_slot[axis] == p) position[axis] = value;
          }
        }
      }
      if (is_vertex) mesh.vertices_mm.push_back(position);
    }
    have_vertices = have_vertices || is_vertex;
    have_faces = have_faces || is_face;
  }
  if (!have_vertices) throw PlyError(file, "no 'vertex' element");
  if (!have_faces) throw PlyError(file, "no 'face' element (point clouds are not meshes)");
  return mesh;
}

std::ostream& operator<<(std::ostream& os, PlyFormat format) {
  return os << (format == PlyFormat::kAscii ? "ascii" : "binary_little_endian");
}

}  // namespace palletlab::cad
