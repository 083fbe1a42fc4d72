#include "scenes/sweep.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "scenes/default_rig.h"
#include "scenes/footprint.h"
#include "scenes/material.h"

namespace palletlab::scenes {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
// The scene material that roughness and metalness sweeps give every part.
constexpr const char* kSweepMaterial = "sweep_material";

const PlacedPart& TargetPart(const SweepOptions& options, const Scene& base) {
  if (options.target_part >= static_cast<int>(base.parts.size())) {
    throw std::invalid_argument("sweep: target_part " + std::to_string(options.target_part) +
                                " but the base scene has " + std::to_string(base.parts.size()) +
                                " parts");
  }
  return base.parts[options.target_part];
}

// An occluding box on the cameras' side (−y) of the target part, just clear of its footprint,
// moved by `offset_mm` along x.
void AddOccluder(const SweepOptions& options, double offset_mm, Scene& scene) {
  const PlacedPart& target = TargetPart(options, scene);
  if (target.part.empty() || target.world_from_part) {
    throw std::invalid_argument(
        "sweep occlusion: the target part must be a catalogue part placed by stable pose");
  }
  const PartRestShapes& shapes = CataloguePartRestShapes(target.part);
  if (target.stable_pose >= static_cast<int>(shapes.poses.size())) {
    throw std::invalid_argument("sweep occlusion: the target's stable_pose is out of range");
  }
  const Footprint footprint = PlaceFootprint(
      shapes.footprints_in_rest[target.stable_pose], target.yaw_deg * kRadPerDeg, target.xy_mm);
  double min_y = footprint.corners_mm.front().y();
  for (const Eigen::Vector2d& p : footprint.corners_mm) min_y = std::min(min_y, p.y());
  ClutterItem occluder;
  occluder.shape = ClutterShape::kBox;
  occluder.size_mm = options.occluder_size_mm;
  occluder.world_from_item = Eigen::Isometry3d::Identity();
  occluder.world_from_item.translation() << target.xy_mm.x() + offset_mm,
      min_y - options.occluder_gap_mm - options.occluder_size_mm.y() / 2.0,
      options.occluder_size_mm.z() / 2.0;
  scene.clutter.push_back(occluder);
}

void SetTubeCount(const SweepOptions& options, int count, Scene& scene) {
  std::optional<Light> first_tube;
  std::vector<Light> others;
  for (const Light& light : scene.lights) {
    if (light.type == LightType::kTube) {
      if (!first_tube) first_tube = light;
    } else {
      others.push_back(light);
    }
  }
  if (!first_tube) throw std::invalid_argument("sweep tube_count: the base scene has no tube");
  // Across the tube, horizontally; the row of tubes is centred on the line through the origin.
  Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(first_tube->axis);
  if (across.norm() < 1e-9) {
    throw std::invalid_argument("sweep tube_count: the base's first tube is vertical");
  }
  across.normalize();
  const Eigen::Vector3d centre =
      first_tube->position_mm - first_tube->position_mm.dot(across) * across;
  std::vector<Light> lights;
  for (int i = 0; i < count; ++i) {
    Light tube = *first_tube;
    tube.position_mm = centre + (i - (count - 1) / 2.0) * options.tube_spacing_mm * across;
    lights.push_back(tube);
  }
  lights.insert(lights.end(), others.begin(), others.end());
  scene.lights = lights;
}

void SetPartMaterial(const SweepOptions& options, double value, Scene& scene) {
  const PlacedPart& target = TargetPart(options, scene);
  std::string name = options.material;
  if (name.empty()) name = target.material;
  if (name.empty()) {
    if (target.part.empty()) {
      throw std::invalid_argument("sweep " + options.axis +
                                  ": give sweep.material for a target part from a mesh file");
    }
    name = DefaultMaterialName(CataloguePartRestShapes(target.part).material);
  }
  Material material = ResolveMaterial(name, scene.materials);
  if (options.axis == "roughness") {
    material.roughness = value;
  } else {
    if (material.model != MaterialModel::kConductor) {
      throw std::invalid_argument("sweep metalness: material '" + name + "' is not a conductor");
    }
    material.eta = (1.0 - value) * Eigen::Vector3d::Constant(1.5) + value * material.eta;
    material.kappa = value * material.kappa;
  }
  scene.materials[kSweepMaterial] = material;
  for (PlacedPart& part : scene.parts) part.material = kSweepMaterial;
}

}  // namespace

GeneratedFrame SweepFrame(const SweepOptions& options, const Scene& base, int frame_index) {
  options.Check();
  const std::vector<double> values = options.Values();
  if (frame_index < 0 || frame_index >= static_cast<int>(values.size())) {
    throw std::invalid_argument("sweep: frame index " + std::to_string(frame_index) +
                                " out of range [0, " + std::to_string(values.size()) + ")");
  }
  const double value = values[frame_index];
  GeneratedFrame frame;
  frame.frame_index = frame_index;
  frame.scene = base;
  Scene& scene = frame.scene;
  const PlacedPart& target = TargetPart(options, base);
  frame.labels = {{"generator", "sweep"},
                  {"sweep_axis", options.axis},
                  {"sweep_value", LabelNumber(value)},
                  {"part", target.part.empty() ? target.mesh_file : target.part}};

  const std::string& axis = options.axis;
  if (axis == "occlusion") {
    AddOccluder(options, value, scene);
    frame.labels["occluder_offset_mm"] = LabelNumber(value);
  } else if (axis == "light_intensity") {
    for (Light& light : scene.lights) {
      if (light.type != LightType::kAmbient) light.radiance *= value;
    }
  } else if (axis == "light_direction") {
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(value * kRadPerDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (Light& light : scene.lights) {
      if (light.type == LightType::kAmbient) continue;
      light.position_mm = turn * light.position_mm;
      light.axis = turn * light.axis;
      light.normal = turn * light.normal;
    }
  } else if (axis == "tube_count") {
    SetTubeCount(options, static_cast<int>(std::lround(value)), scene);
  } else if (axis == "roughness" || axis == "metalness") {
    SetPartMaterial(options, value, scene);
  } else if (axis == "sensor_noise") {
    scene.sensor.read_noise_electrons = value;
  } else if (axis == "baseline" || axis == "distance") {
    DefaultRigOptions rig = options.rig;
    (axis == "baseline" ? rig.baseline_mm : rig.distance_mm) = value;
    scene.rig = DefaultRig(rig);
  } else {
    throw std::invalid_argument("sweep: unknown axis '" + axis + "'");
  }
  CheckFields(scene);
  return frame;
}

}  // namespace palletlab::scenes
