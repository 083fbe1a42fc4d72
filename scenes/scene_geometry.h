// A scene's parts, clutter and pallet as world-frame geometry (DESIGN §3.1): catalogue parts and
// mesh files resolved to cad::Part with their stable poses (computed once per part and cached),
// placements turned into world_from_part (thesis §5.7.2: parts rest on the supporting surface),
// clutter and the pallet slab as meshes. Shared by validation, the renderer and the generators.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cad/feature_extraction.h"
#include "cad/mesh_import.h"
#include "cad/part.h"
#include "cad/part_catalogue.h"
#include "cad/stable_poses.h"
#include "cad/symmetry_search.h"
#include "scenes/scene.h"

namespace palletlab::scenes {

struct ResolveOptions {
  // Catalogue parts are built with these (the tessellation of their circles).
  cad::CatalogueOptions catalogue = {};
  // Meshes from files: import options (PlacedPart::mesh_scale_to_mm multiplies `scale`).
  cad::MeshImportOptions mesh_import = {};
  // Features and symmetries of meshes from files, so they can be recognised like catalogue parts.
  cad::FeatureExtractionOptions features = {};
  cad::SymmetrySearchOptions symmetries = {};
  // Stable poses of every part.
  cad::StablePoseOptions stable_poses = {};
  // Folder that relative PlacedPart::mesh_file paths are relative to (the scene file's folder);
  // empty = the current directory.
  std::filesystem::path base_folder = {};
  // Tessellation of cylindrical clutter, mm (as CatalogueOptions::max_sagitta_mm), in (0, 1].
  double clutter_max_sagitta_mm = 0.05;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// A part with its stable poses, as PartResolver caches it.
struct ResolvedModel {
  std::shared_ptr<const cad::Part> part;
  // As ComputeStablePoses returns them (most probable first); empty when they could not be
  // computed (an open imported mesh), with the reason in `stable_pose_error`.
  std::vector<cad::StablePose> stable_poses;
  std::string stable_pose_error;
};

// Builds parts by catalogue name or mesh file and keeps them, so a scene (or a dataset of scenes
// sharing one resolver) builds each part and its stable poses once. obj_id: catalogue parts keep
// their catalogue ids 1..N (N = CatalogueNames().size()); mesh files get N+1, N+2, ... in the
// order this resolver first meets them, so ids are stable only for one resolver and one order of
// scenes. A mesh part is named after its file stem, has MaterialClass::kSteel, its features by
// cad::ExtractWireframe and its symmetries by cad::FindSymmetries. Not thread-safe.
class PartResolver {
 public:
  explicit PartResolver(ResolveOptions options);

  const ResolveOptions& Options() const { return options_; }

  // The catalogue part `name`; throws std::invalid_argument naming the known parts for an
  // unknown name.
  std::shared_ptr<const ResolvedModel> Catalogue(const std::string& name);
  // The mesh in `file` (relative to Options().base_folder unless absolute), scaled by
  // `scale_to_mm`. Throws std::runtime_error naming the file when it cannot be imported.
  std::shared_ptr<const ResolvedModel> MeshFile(const std::filesystem::path& file,
                                                double scale_to_mm);

 private:
  ResolvedModel WithStablePoses(std::shared_ptr<const cad::Part> part) const;

  ResolveOptions options_;
  std::map<std::string, std::shared_ptr<const ResolvedModel>> catalogue_;
  std::map<std::pair<std::string, double>, std::shared_ptr<const ResolvedModel>> meshes_;
  int next_mesh_obj_id_ = 0;
};

struct ResolvedPart {
  std::shared_ptr<const cad::Part> part;
  std::vector<cad::StablePose> stable_poses;  // as ResolvedModel::stable_poses
  Eigen::Isometry3d world_from_part = Eigen::Isometry3d::Identity();
  // Material name: the placement's, or DefaultMaterialName of the part's material class.
  std::string material;
  int placement_index = 0;  // index into Scene::parts
};

struct ResolvedClutter {
  cad::TriangleMesh mesh_in_world;  // mm
  std::string material;
  int clutter_index = 0;  // index into Scene::clutter
};

struct ResolvedScene {
  std::vector<ResolvedPart> parts;  // one per Scene::parts entry, same order
  std::vector<ResolvedClutter> clutter;
  // The pallet slab: x, y within ±size/2, z from −thickness to 0 (its top), world frame, mm.
  cad::TriangleMesh pallet_mesh_in_world;
};

// Resolves every part of `scene` with `resolver` (caching across calls). The pose of a part is
// world_from_part when given, else its stable pose `stable_pose` turned by yaw_deg and moved to
// xy_mm (WorldFromPartOnPallet). Throws std::invalid_argument naming the field (parts[i].part for
// an unknown name, parts[i].stable_pose out of range, saying how many poses the part has) and
// std::runtime_error naming parts[i].mesh_file for an unreadable mesh. Field ranges are assumed
// checked (CheckFields).
ResolvedScene ResolveScene(PartResolver& resolver, const Scene& scene);
// The same with a resolver used for this scene only.
ResolvedScene ResolveScene(const ResolveOptions& options, const Scene& scene);
// The same, with `name` (the scene file, "frame 3": a Scene does not know where it came from)
// before the message of any error, which keeps its type.
ResolvedScene ResolveScene(PartResolver& resolver, const Scene& scene, const std::string& name);

// A box of `size_mm` centred on the origin, axis-aligned, closed and outward-wound (12 triangles).
cad::TriangleMesh BoxMesh(const Eigen::Vector3d& size_mm);
// A cylinder of `diameter_mm` and `height_mm` about z, centred on the origin.
cad::TriangleMesh CylinderMesh(double diameter_mm, double height_mm, double max_sagitta_mm);
// The mesh of a clutter item in the world frame (ClutterItem's size semantics).
cad::TriangleMesh ClutterMeshInWorld(const ClutterItem& item, double max_sagitta_mm);
// The pallet slab in the world frame.
cad::TriangleMesh PalletMesh(const Pallet& pallet);

std::ostream& operator<<(std::ostream& os, const ResolveOptions& options);
std::ostream& operator<<(std::ostream& os, const ResolvedPart& part);
std::ostream& operator<<(std::ostream& os, const ResolvedScene& scene);

}  // namespace palletlab::scenes
