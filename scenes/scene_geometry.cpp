#include "scenes/scene_geometry.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "cad/extrusion.h"
#include "cad/revolution.h"
#include "scenes/material.h"
#include "scenes/placement.h"

namespace palletlab::scenes {

void ResolveOptions::Check() const {
  catalogue.Check();
  mesh_import.Check();
  features.Check();
  symmetries.Check();
  stable_poses.Check();
  if (!(clutter_max_sagitta_mm > 0.0 && clutter_max_sagitta_mm <= 1.0)) {
    throw std::invalid_argument("ResolveOptions.clutter_max_sagitta_mm must lie in (0, 1]");
  }
}

PartResolver::PartResolver(ResolveOptions options) : options_(std::move(options)) {
  options_.Check();
  next_mesh_obj_id_ = static_cast<int>(cad::CatalogueNames().size()) + 1;
}

ResolvedModel PartResolver::WithStablePoses(std::shared_ptr<const cad::Part> part) const {
  ResolvedModel model;
  try {
    model.stable_poses = cad::ComputeStablePoses(options_.stable_poses, part->mesh);
  } catch (const std::exception& e) {
    // An open or inward-wound imported mesh has no stable poses; it can still be placed by
    // world_from_part, so this is an error only when a placement asks for a stable pose.
    model.stable_pose_error = e.what();
  }
  model.part = std::move(part);
  return model;
}

std::shared_ptr<const ResolvedModel> PartResolver::Catalogue(const std::string& name) {
  if (const auto found = catalogue_.find(name); found != catalogue_.end()) return found->second;
  std::optional<cad::Part> part = cad::FindCataloguePart(options_.catalogue, name);
  if (!part) throw std::invalid_argument(cad::UnknownCataloguePartMessage(name));
  auto model = std::make_shared<const ResolvedModel>(
      WithStablePoses(std::make_shared<const cad::Part>(std::move(*part))));
  catalogue_.emplace(name, model);
  return model;
}

std::shared_ptr<const ResolvedModel> PartResolver::MeshFile(const std::filesystem::path& file,
                                                            double scale_to_mm) {
  const std::filesystem::path path =
      file.is_absolute() || options_.base_folder.empty() ? file : options_.base_folder / file;
  const std::filesystem::path key_path = std::filesystem::weakly_canonical(path);
  const std::pair<std::string, double> key(key_path.string(), scale_to_mm);
  if (const auto found = meshes_.find(key); found != meshes_.end()) return found->second;

  cad::MeshImportOptions import = options_.mesh_import;
  import.scale *= scale_to_mm;
  cad::MeshImportResult imported = cad::ImportMesh(import, path);
  cad::Part part;
  part.obj_id = next_mesh_obj_id_;
  part.name = path.stem().string();
  part.material = cad::MaterialClass::kSteel;
  part.mesh = std::move(imported.mesh);
  part.wireframe = cad::ExtractWireframe(options_.features, part.mesh).model;
  part.wireframe.symmetries = cad::FindSymmetries(options_.symmetries, part.wireframe);
  auto model = std::make_shared<const ResolvedModel>(
      WithStablePoses(std::make_shared<const cad::Part>(std::move(part))));
  ++next_mesh_obj_id_;
  meshes_.emplace(key, model);
  return model;
}

ResolvedScene ResolveScene(PartResolver& resolver, const Scene& scene) {
  ResolvedScene resolved;
  for (size_t i = 0; i < scene.parts.size(); ++i) {
    const PlacedPart& placed = scene.parts[i];
    const std::string at = "parts[" + std::to_string(i) + "]";
    std::shared_ptr<const ResolvedModel> model;
    if (!placed.part.empty()) {
      try {
        model = resolver.Catalogue(placed.part);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(at + ".part: " + e.what());
      }
    } else {
      try {
        model = resolver.MeshFile(placed.mesh_file, placed.mesh_scale_to_mm);
      } catch (const std::exception& e) {
        throw std::runtime_error(at + ".mesh_file: " + e.what());
      }
    }
    ResolvedPart part;
    part.part = model->part;
    part.stable_poses = model->stable_poses;
    part.placement_index = static_cast<int>(i);
    part.material =
        placed.material.empty() ? DefaultMaterialName(model->part->material) : placed.material;
    if (placed.world_from_part) {
      part.world_from_part = *placed.world_from_part;
    } else {
      const int count = static_cast<int>(model->stable_poses.size());
      if (placed.stable_pose < 0 || placed.stable_pose >= count) {
        std::string message = at + ".stable_pose: index " + std::to_string(placed.stable_pose) +
                              " is out of range: part '" + model->part->name + "' has " +
                              std::to_string(count) + " stable pose" + (count == 1 ? "" : "s");
        if (count == 0) message += " (" + model->stable_pose_error + ")";
        throw std::invalid_argument(message);
      }
      part.world_from_part = WorldFromPartOnPallet(
          model->stable_poses[static_cast<size_t>(placed.stable_pose)].rest_from_part,
          placed.yaw_deg * std::numbers::pi / 180.0,
          placed.xy_mm);
    }
    resolved.parts.push_back(std::move(part));
  }
  for (size_t i = 0; i < scene.clutter.size(); ++i) {
    resolved.clutter.push_back(ResolvedClutter{
        .mesh_in_world =
            ClutterMeshInWorld(scene.clutter[i], resolver.Options().clutter_max_sagitta_mm),
        .material = scene.clutter[i].material,
        .clutter_index = static_cast<int>(i)});
  }
  resolved.pallet_mesh_in_world = PalletMesh(scene.pallet);
  return resolved;
}

ResolvedScene ResolveScene(const ResolveOptions& options, const Scene& scene) {
  PartResolver resolver(options);
  return ResolveScene(resolver, scene);
}

ResolvedScene ResolveScene(PartResolver& resolver, const Scene& scene, const std::string& name) {
  try {
    return ResolveScene(resolver, scene);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(name + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(name + ": " + e.what());
  }
}

cad::TriangleMesh BoxMesh(const Eigen::Vector3d& size_mm) {
  const Eigen::Vector3d h = size_mm / 2;
  const cad::GeneratedSolid box = cad::Extrude(
      cad::ExtrusionOptions{.outer = cad::SectionLoop{.polygon_mm = {{-h.x(), -h.y()},
                                                                     {h.x(), -h.y()},
                                                                     {h.x(), h.y()},
                                                                     {-h.x(), h.y()}}},
                            .height_mm = size_mm.z()});
  Eigen::Isometry3d centred = Eigen::Isometry3d::Identity();
  centred.translation() = Eigen::Vector3d(0, 0, -h.z());
  return cad::Transformed(box.mesh, centred);
}

cad::TriangleMesh CylinderMesh(double diameter_mm, double height_mm, double max_sagitta_mm) {
  const double r = diameter_mm / 2;
  const double h = height_mm / 2;
  return cad::Revolve(cad::RevolutionOptions{.profile_rz_mm = {{0, -h}, {r, -h}, {r, h}, {0, h}},
                                             .max_sagitta_mm = max_sagitta_mm,
                                             .seams = false})
      .mesh;
}

cad::TriangleMesh ClutterMeshInWorld(const ClutterItem& item, double max_sagitta_mm) {
  const cad::TriangleMesh local =
      item.shape == ClutterShape::kBox
          ? BoxMesh(item.size_mm)
          : CylinderMesh(item.size_mm.x(), item.size_mm.z(), max_sagitta_mm);
  return cad::Transformed(local, item.world_from_item);
}

cad::TriangleMesh PalletMesh(const Pallet& pallet) {
  Eigen::Isometry3d world_from_box = Eigen::Isometry3d::Identity();
  world_from_box.translation() = Eigen::Vector3d(0, 0, -pallet.thickness_mm / 2);
  return cad::Transformed(
      BoxMesh(Eigen::Vector3d(pallet.size_mm.x(), pallet.size_mm.y(), pallet.thickness_mm)),
      world_from_box);
}

std::ostream& operator<<(std::ostream& os, const ResolveOptions& options) {
  return os << "ResolveOptions{" << options.catalogue << ", base_folder '"
            << options.base_folder.string() << "', clutter_max_sagitta_mm "
            << options.clutter_max_sagitta_mm << "}";
}

std::ostream& operator<<(std::ostream& os, const ResolvedPart& part) {
  const Eigen::Vector3d t = part.world_from_part.translation();
  return os << "ResolvedPart{parts[" << part.placement_index << "] '"
            << (part.part ? part.part->name : std::string("null")) << "', "
            << part.stable_poses.size() << " stable poses, at " << t.transpose() << " mm, "
            << part.material << "}";
}

std::ostream& operator<<(std::ostream& os, const ResolvedScene& scene) {
  return os << "ResolvedScene{" << scene.parts.size() << " parts, " << scene.clutter.size()
            << " clutter, pallet " << scene.pallet_mesh_in_world.triangles.size() << " triangles}";
}

}  // namespace palletlab::scenes
