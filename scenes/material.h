// Surface materials of a scene, as the renderer (sim/materials) evaluates them: diffuse, rough
// conductor (GGX with a complex index of refraction, optionally anisotropic for machined
// surfaces), glossy plastic (diffuse base under a dielectric coat) and glass. Named presets cover
// the part material classes of cad/part.h and the pallet; scenes may define their own by name.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "cad/part.h"

namespace palletlab::scenes {

enum class MaterialModel { kDiffuse, kConductor, kPlastic, kGlass };

// Which way the machining marks of an anisotropic material run.
enum class Grain {
  kAlongX,   // straight, along the part's x axis (milled, ground or drawn stock)
  kAroundZ,  // in circles around the part's z axis through its origin (turned on a lathe: the
             // axis of every solid of revolution and of the flange in cad/part_catalogue)
};

struct Material {
  MaterialModel model = MaterialModel::kDiffuse;
  // Diffuse reflectance (diffuse, and the base of plastic), linear RGB in [0, 1].
  Eigen::Vector3d albedo = Eigen::Vector3d::Constant(0.5);
  // Complex index of refraction η + iκ of a conductor, per RGB channel (R ≈ 650 nm, G ≈ 550 nm,
  // B ≈ 450 nm).
  Eigen::Vector3d eta = Eigen::Vector3d::Constant(1.5);
  Eigen::Vector3d kappa = Eigen::Vector3d::Zero();
  // GGX roughness α (conductor, plastic coat), in [0.001, 1]; 0.001 is a near-perfect mirror.
  double roughness = 0.3;
  // Anisotropy a in [0, 1) of machined surfaces, whose marks (the grain) run as `grain` says: α
  // along the grain is α · (1 − a), across it α / (1 − a) (at most 1), so highlights stretch across
  // the marks. 0 is isotropic.
  double anisotropy = 0.0;
  // The direction of the grain; only matters when anisotropy > 0.
  Grain grain = Grain::kAlongX;
  // Index of refraction of a plastic coat or of glass.
  double ior = 1.5;

  // Throws std::invalid_argument naming the field when a value is out of its range.
  void Check() const;
};

// Names of the built-in presets: "steel", "aluminium", "brass", "plastic", "glass", "wood",
// "pallet" (the grey painted pallet top), "black" (a matte black clutter material).
std::vector<std::string> MaterialPresetNames();
// The preset with that name, if there is one.
std::optional<Material> MaterialPreset(const std::string& name);
// The preset used for a part of this material class.
std::string DefaultMaterialName(cad::MaterialClass material_class);

// Looks `name` up in `custom` first, then in the presets; throws std::invalid_argument naming the
// material and the known names when neither has it.
Material ResolveMaterial(const std::string& name, const std::map<std::string, Material>& custom);

std::string_view ToString(MaterialModel model);
std::ostream& operator<<(std::ostream& os, MaterialModel model);
std::string_view ToString(Grain grain);
std::ostream& operator<<(std::ostream& os, Grain grain);
std::ostream& operator<<(std::ostream& os, const Material& material);
bool operator==(const Material& a, const Material& b);

}  // namespace palletlab::scenes
