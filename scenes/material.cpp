#include "scenes/material.h"

#include <stdexcept>

namespace palletlab::scenes {
namespace {

// Conductor constants at 650/550/450 nm from the usual tabulations (e.g. the values pbrt and
// Mitsuba ship for Al, Fe and Cu–Zn brass), rounded to three digits.
Material Conductor(const Eigen::Vector3d& eta,
                   const Eigen::Vector3d& kappa,
                   double roughness,
                   double anisotropy) {
  Material m;
  m.model = MaterialModel::kConductor;
  m.eta = eta;
  m.kappa = kappa;
  m.roughness = roughness;
  m.anisotropy = anisotropy;
  return m;
}

Material Diffuse(const Eigen::Vector3d& albedo) {
  Material m;
  m.albedo = albedo;
  return m;
}

const std::map<std::string, Material>& Presets() {
  static const std::map<std::string, Material> presets = [] {
    std::map<std::string, Material> p;
    // Machined steel: grain along x, fairly rough (thesis §3.2: mostly metal parts).
    p["steel"] = Conductor({2.87, 2.92, 2.47}, {3.18, 2.93, 2.77}, 0.25, 0.3);
    p["aluminium"] = Conductor({1.50, 0.96, 0.62}, {7.62, 6.42, 5.29}, 0.2, 0.3);
    p["brass"] = Conductor({0.44, 0.52, 1.10}, {3.70, 2.80, 1.90}, 0.2, 0.0);
    Material plastic = Diffuse({0.15, 0.15, 0.17});
    plastic.model = MaterialModel::kPlastic;
    plastic.roughness = 0.15;
    plastic.ior = 1.5;
    p["plastic"] = plastic;
    Material glass;
    glass.model = MaterialModel::kGlass;
    glass.ior = 1.5;
    glass.roughness = 0.001;
    p["glass"] = glass;
    p["wood"] = Diffuse({0.45, 0.32, 0.20});
    p["pallet"] = Diffuse({0.35, 0.35, 0.35});
    p["black"] = Diffuse({0.04, 0.04, 0.04});
    // Office paper, matte (the printed sheets of thesis §4.5.7).
    p["paper"] = Diffuse({0.80, 0.80, 0.80});
    return p;
  }();
  return presets;
}

void CheckUnitRange(const Eigen::Vector3d& v, const char* field) {
  if (!(v.minCoeff() >= 0.0 && v.maxCoeff() <= 1.0)) {
    throw std::invalid_argument(std::string("material ") + field + " must lie in [0, 1]");
  }
}

}  // namespace

void Material::Check() const {
  CheckUnitRange(albedo, "albedo");
  if (!(eta.minCoeff() > 0.0 && eta.allFinite()))
    throw std::invalid_argument("material eta must be > 0");
  if (!(kappa.minCoeff() >= 0.0 && kappa.allFinite()))
    throw std::invalid_argument("material kappa must be >= 0");
  if (!(roughness >= 0.001 && roughness <= 1.0)) {
    throw std::invalid_argument("material roughness must lie in [0.001, 1]");
  }
  if (!(anisotropy >= 0.0 && anisotropy < 1.0)) {
    throw std::invalid_argument("material anisotropy must lie in [0, 1)");
  }
  if (!(ior >= 1.0 && ior <= 4.0)) throw std::invalid_argument("material ior must lie in [1, 4]");
}

std::vector<std::string> MaterialPresetNames() {
  std::vector<std::string> names;
  for (const auto& [name, material] : Presets()) names.push_back(name);
  return names;
}

std::optional<Material> MaterialPreset(const std::string& name) {
  const auto it = Presets().find(name);
  if (it == Presets().end()) return std::nullopt;
  return it->second;
}

std::string DefaultMaterialName(cad::MaterialClass material_class) {
  return std::string(cad::ToString(material_class));
}

Material ResolveMaterial(const std::string& name, const std::map<std::string, Material>& custom) {
  if (const auto it = custom.find(name); it != custom.end()) return it->second;
  if (auto preset = MaterialPreset(name)) return *preset;
  std::string known;
  for (const auto& [n, m] : custom) known += (known.empty() ? "" : ", ") + n;
  for (const std::string& n : MaterialPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown material '" + name + "' (known: " + known + ")");
}

std::string_view ToString(MaterialModel model) {
  switch (model) {
    case MaterialModel::kDiffuse:
      return "diffuse";
    case MaterialModel::kConductor:
      return "conductor";
    case MaterialModel::kPlastic:
      return "plastic";
    case MaterialModel::kGlass:
      return "glass";
  }
  return "unknown";
}

std::ostream& operator<<(std::ostream& os, MaterialModel model) { return os << ToString(model); }

std::string_view ToString(Grain grain) {
  switch (grain) {
    case Grain::kAlongX:
      return "along_x";
    case Grain::kAroundZ:
      return "around_z";
  }
  return "unknown";
}

std::ostream& operator<<(std::ostream& os, Grain grain) { return os << ToString(grain); }

std::ostream& operator<<(std::ostream& os, const Material& m) {
  return os << "Material{" << m.model << ", albedo=(" << m.albedo.transpose() << "), eta=("
            << m.eta.transpose() << "), kappa=(" << m.kappa.transpose()
            << "), roughness=" << m.roughness << ", anisotropy=" << m.anisotropy
            << ", grain=" << m.grain << ", ior=" << m.ior << "}";
}

bool operator==(const Material& a, const Material& b) {
  return a.model == b.model && a.albedo == b.albedo && a.eta == b.eta && a.kappa == b.kappa &&
         a.roughness == b.roughness && a.anisotropy == b.anisotropy && a.grain == b.grain &&
         a.ior == b.ior;
}

}  // namespace palletlab::scenes
