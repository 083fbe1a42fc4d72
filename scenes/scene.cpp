#include "scenes/scene.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "scenes/default_rig.h"

namespace palletlab::scenes {
namespace {

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
}

bool IsUnit(const Eigen::Vector3d& v) { return v.allFinite() && std::abs(v.norm() - 1.0) < 1e-6; }

// Lengths and coordinates of lights, clutter and the pallet, mm: 100 m is beyond any work cell,
// and there Embree's single-precision geometry still resolves 0.01 mm. Beyond it a typo is
// rendered, not refused: a 1e300 mm rectangle light gave a black frame.
constexpr double kMaxExtentMm = 1e5;

template <typename Derived>
bool InExtent(const Eigen::MatrixBase<Derived>& v) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxExtentMm;
}

bool InExtent(double length_mm) {
  return std::isfinite(length_mm) && std::abs(length_mm) <= kMaxExtentMm;
}

const std::string kExtentText = " (at most 1e5 mm)";

void CheckMaterialName(const Scene& scene, const std::string& name, const std::string& field) {
  try {
    ResolveMaterial(name, scene.materials);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(field + ": " + e.what());
  }
}

void CheckLight(const Light& light, const std::string& at) {
  Require(InExtent(light.position_mm), at + ".position_mm must be finite" + kExtentText);
  Require(light.radiance.allFinite() && light.radiance.minCoeff() >= 0.0,
          at + ".radiance must be finite and non-negative");
  switch (light.type) {
    case LightType::kRectangle:
      Require(IsUnit(light.normal) && IsUnit(light.axis),
              at + ".normal and .axis must be unit vectors");
      Require(std::abs(light.normal.dot(light.axis)) < 1e-6,
              at + ".axis must be perpendicular to .normal");
      Require(light.size_mm.minCoeff() > 0.0 && InExtent(light.size_mm),
              at + ".size_mm must be positive" + kExtentText);
      break;
    case LightType::kTube:
      Require(IsUnit(light.axis), at + ".axis must be a unit vector");
      Require(light.radius_mm > 0.0 && light.length_mm > 0.0 && InExtent(light.radius_mm) &&
                  InExtent(light.length_mm),
              at + ".radius_mm and .length_mm must be positive" + kExtentText);
      break;
    case LightType::kPoint:
      Require(light.radius_mm > 0.0 && InExtent(light.radius_mm),
              at + ".radius_mm must be positive (a point light is a small sphere)" + kExtentText);
      break;
    case LightType::kAmbient:
      break;
  }
}

}  // namespace

void CheckFields(const Scene& scene) {
  const Pallet& pallet = scene.pallet;
  Require(InExtent(pallet.size_mm) && pallet.size_mm.minCoeff() > 0.0,
          "pallet.size_mm must be positive" + kExtentText);
  Require(pallet.thickness_mm > 0.0 && InExtent(pallet.thickness_mm),
          "pallet.thickness_mm must be positive" + kExtentText);
  CheckMaterialName(scene, pallet.material, "pallet.material");
  for (size_t i = 0; i < pallet.slots.size(); ++i) {
    const PalletSlot& slot = pallet.slots[i];
    const std::string at = "pallet.slots[" + std::to_string(i) + "]";
    Require(slot.size_mm.allFinite() && slot.size_mm.minCoeff() > 0.0,
            at + ".size_mm must be positive");
    Require(slot.centre_mm.allFinite() && std::isfinite(slot.yaw_deg),
            at + ": centre_mm and yaw_deg must be finite");
    // The whole painted outline, not only its centre: every corner of the turned rectangle.
    const Eigen::Rotation2Dd turn(slot.yaw_deg * std::numbers::pi / 180.0);
    for (const double sx : {-0.5, 0.5}) {
      for (const double sy : {-0.5, 0.5}) {
        const Eigen::Vector2d corner =
            slot.centre_mm + turn * Eigen::Vector2d(sx * slot.size_mm.x(), sy * slot.size_mm.y());
        Require((corner.cwiseAbs() - pallet.size_mm / 2).maxCoeff() <= 1e-9,
                at + " reaches off the pallet (a corner at " + std::to_string(corner.x()) + ", " +
                    std::to_string(corner.y()) + " mm)");
      }
    }
  }
  for (size_t i = 0; i < scene.parts.size(); ++i) {
    const PlacedPart& p = scene.parts[i];
    const std::string at = "parts[" + std::to_string(i) + "]";
    Require(p.part.empty() != p.mesh_file.empty(), at + ": give exactly one of part and mesh_file");
    Require(p.mesh_scale_to_mm > 0.0, at + ".mesh_scale_to_mm must be positive");
    Require(p.stable_pose >= 0, at + ".stable_pose must be >= 0");
    Require(std::isfinite(p.yaw_deg) && p.xy_mm.allFinite(),
            at + ": yaw_deg and xy_mm must be finite");
    if (!p.material.empty()) CheckMaterialName(scene, p.material, at + ".material");
  }
  for (size_t i = 0; i < scene.clutter.size(); ++i) {
    const std::string at = "clutter[" + std::to_string(i) + "]";
    Require(scene.clutter[i].size_mm.minCoeff() > 0.0 && InExtent(scene.clutter[i].size_mm),
            at + ".size_mm must be positive" + kExtentText);
    Require(InExtent(scene.clutter[i].world_from_item.translation()),
            at + ".world_from_item must lie within 1e5 mm of the origin");
    CheckMaterialName(scene, scene.clutter[i].material, at + ".material");
  }
  for (size_t i = 0; i < scene.printed_sheets.size(); ++i) {
    const PrintedSheet& sheet = scene.printed_sheets[i];
    const std::string at = "printed_sheets[" + std::to_string(i) + "]";
    Require(sheet.size_mm.allFinite() && sheet.size_mm.minCoeff() > 0.0,
            at + ".size_mm must be positive");
    Require(std::isfinite(sheet.thickness_mm) && sheet.thickness_mm > 0.0,
            at + ".thickness_mm must be positive");
    Require(std::isfinite(sheet.yaw_deg) && sheet.xy_mm.allFinite(),
            at + ": yaw_deg and xy_mm must be finite");
    CheckMaterialName(scene, sheet.paper_material, at + ".paper_material");
    CheckMaterialName(scene, sheet.ink_material, at + ".ink_material");
    for (size_t c = 0; c < sheet.circles.size(); ++c) {
      const PrintedCircle& circle = sheet.circles[c];
      const std::string circle_at = at + ".circles[" + std::to_string(c) + "]";
      Require(std::isfinite(circle.radius_mm) && circle.radius_mm > 0.0,
              circle_at + ".radius_mm must be positive");
      Require(circle.centre_mm.allFinite() && ((circle.centre_mm.cwiseAbs().array() +
                                                circle.radius_mm) <= 0.5 * sheet.size_mm.array())
                                                  .all(),
              circle_at + " must lie on the sheet");
    }
  }
  Require(!scene.lights.empty(), "lights: a scene needs at least one light");
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    CheckLight(scene.lights[i], "lights[" + std::to_string(i) + "]");
  }
  scene.rig.left.Check();
  scene.rig.right.Check();
  const Sensor& s = scene.sensor;
  Require(s.exposure > 0.0 && std::isfinite(s.exposure), "sensor.exposure must be positive");
  Require(s.full_well_electrons >= 1.0 && s.full_well_electrons <= Sensor::kMaxFullWellElectrons,
          "sensor.full_well_electrons must lie in [1, 1e9]");
  Require(s.read_noise_electrons >= 0.0, "sensor.read_noise_electrons must be >= 0");
  Require(s.gain > 0.0, "sensor.gain must be positive");
  Require(s.bits >= 1 && s.bits <= 16, "sensor.bits must lie in [1, 16]");
  Require(s.defocus_blur_px >= 0.0 && s.defocus_blur_px <= Sensor::kMaxDefocusBlurPx,
          "sensor.defocus_blur_px must lie in [0, 100]");
  Require(s.vignetting >= 0.0 && s.vignetting < 1.0, "sensor.vignetting must lie in [0, 1)");
  const RenderSettings& r = scene.render;
  Require(r.samples_per_pixel >= 1 && r.samples_per_pixel <= 65536,
          "render.samples_per_pixel must lie in [1, 65536]");
  Require(r.max_depth >= 1 && r.max_depth <= 64, "render.max_depth must lie in [1, 64]");
  Require(r.roulette_start_depth >= 0, "render.roulette_start_depth must be >= 0");
  Require(r.regularise_roughness >= 0.0 && r.regularise_roughness <= 1.0,
          "render.regularise_roughness must lie in [0, 1]");
  Require(r.indirect_clamp >= 0.0 && std::isfinite(r.indirect_clamp),
          "render.indirect_clamp must be finite and >= 0");
  Require(r.adaptive_max_samples_per_pixel >= 0 && r.adaptive_max_samples_per_pixel <= 65536,
          "render.adaptive_max_samples_per_pixel must lie in [0, 65536]");
  Require(r.adaptive_noise_grey > 0.0 && std::isfinite(r.adaptive_noise_grey),
          "render.adaptive_noise_grey must be finite and positive");
  for (const auto& [name, material] : scene.materials) {
    try {
      material.Check();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("materials." + name + ": " + e.what());
    }
  }
}

Eigen::Isometry3d WorldFromSheet(const PrintedSheet& sheet) {
  if (sheet.world_from_sheet) return *sheet.world_from_sheet;
  Eigen::Isometry3d world_from_sheet = Eigen::Isometry3d::Identity();
  world_from_sheet.linear() =
      Eigen::AngleAxisd(sheet.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  world_from_sheet.translation() =
      Eigen::Vector3d(sheet.xy_mm.x(), sheet.xy_mm.y(), sheet.thickness_mm);
  return world_from_sheet;
}

Scene DefaultScene() {
  Scene scene;
  scene.rig = DefaultRig();
  // Two fluorescent tubes (T8, 1200 mm) 900 mm above the pallet, 300 mm either
  // side of the cameras' plane, as in the thesis's cell (§4.2.1), plus weak
  // ambient light from the room.
  for (const double y : {-300.0, 300.0}) {
    Light tube;
    tube.type = LightType::kTube;
    tube.position_mm = Eigen::Vector3d(0, y, 900);
    tube.axis = Eigen::Vector3d::UnitX();
    tube.radius_mm = 13.0;
    tube.length_mm = 1200.0;
    tube.radiance = Eigen::Vector3d::Constant(60.0);
    scene.lights.push_back(tube);
  }
  Light ambient;
  ambient.type = LightType::kAmbient;
  ambient.radiance = Eigen::Vector3d::Constant(0.15);
  scene.lights.push_back(ambient);
  return scene;
}

std::ostream& operator<<(std::ostream& os, const Scene& scene) {
  return os << "Scene{pallet " << scene.pallet.size_mm.transpose() << " mm, " << scene.parts.size()
            << " parts, " << scene.clutter.size() << " clutter, " << scene.printed_sheets.size()
            << " printed sheets, " << scene.lights.size() << " lights, "
            << scene.render.samples_per_pixel << " spp, seed " << scene.render.seed << "}";
}

}  // namespace palletlab::scenes
