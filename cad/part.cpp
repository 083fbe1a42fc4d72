#include "cad/part.h"

#include <array>
#include <stdexcept>
#include <string>
#include <utility>

namespace palletlab::cad {
namespace {
constexpr std::array<std::pair<MaterialClass, std::string_view>, 6> kMaterialNames = {{
    {MaterialClass::kSteel, "steel"},
    {MaterialClass::kAluminium, "aluminium"},
    {MaterialClass::kBrass, "brass"},
    {MaterialClass::kPlastic, "plastic"},
    {MaterialClass::kGlass, "glass"},
    {MaterialClass::kWood, "wood"},
}};
}  // namespace

std::string_view ToString(MaterialClass material) {
  for (const auto& [value, name] : kMaterialNames) {
    if (value == material) return name;
  }
  return "unknown";
}

MaterialClass MaterialClassFromString(std::string_view name) {
  std::string accepted;
  for (const auto& [value, known] : kMaterialNames) {
    if (known == name) return value;
    accepted += (accepted.empty() ? "" : ", ") + std::string(known);
  }
  throw std::invalid_argument("unknown material class '" + std::string(name) +
                              "' (expected one of: " + accepted + ")");
}

std::ostream& operator<<(std::ostream& os, MaterialClass material) {
  return os << ToString(material);
}

std::ostream& operator<<(std::ostream& os, const Part& part) {
  return os << "Part{obj_id=" << part.obj_id << ", name=" << part.name << ", " << part.material
            << ", " << part.mesh << ", " << part.wireframe << "}";
}

}  // namespace palletlab::cad
