// `palletlab models`: the part catalogue and recognition models. Lists the catalogue, shows one
// part or mesh file in detail (features, symmetries, stable poses), builds a model from any mesh
// file, and draws a line drawing to PNG so a person can look at a model.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <string>

#include "cad/feature_extraction.h"
#include "cad/line_drawing.h"
#include "cad/mesh_import.h"
#include "cad/part_catalogue.h"
#include "cad/stable_poses.h"
#include "cad/symmetry_search.h"
#include "scenes/model_files.h"
#include "tools/command.h"
#include "tools/number_checks.h"

namespace palletlab::tools {
namespace {

struct ModelsOptions {
  std::string show;  // catalogue name or mesh file
  std::string draw_png;
  std::string export_dir;
  std::string units = "default";
  std::string up_axis = "default";
  double max_sagitta_mm = 0.05;
  double min_feature_length_mm = 2.0;
  double min_pose_probability = 0.0;
};

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

int CountSeams(const cad::WireframeModel& model) {
  int seams = 0;
  for (const cad::WireframeEdge& e : model.edges) seams += e.seam ? 1 : 0;
  return seams;
}

std::string SymmetryText(const cad::SymmetryGroup& group) {
  std::string text = fmt::format("{}", group.discrete.size());
  if (!group.continuous.empty()) text += " + continuous";
  return text;
}

cad::Part PartFromMeshFile(const ModelsOptions& options, const std::filesystem::path& file) {
  static const std::map<std::string, cad::LengthUnit> kUnits = {
      {"default", cad::LengthUnit::kFileDefault},
      {"mm", cad::LengthUnit::kMillimetre},
      {"cm", cad::LengthUnit::kCentimetre},
      {"m", cad::LengthUnit::kMetre},
      {"inch", cad::LengthUnit::kInch}};
  static const std::map<std::string, cad::UpAxis> kAxes = {
      {"default", cad::UpAxis::kFileDefault}, {"z", cad::UpAxis::kZ}, {"y", cad::UpAxis::kY}};
  cad::MeshImportOptions import_options;
  import_options.units = kUnits.at(options.units);
  import_options.up_axis = kAxes.at(options.up_axis);
  const cad::MeshImportResult imported = cad::ImportMesh(import_options, file);
  std::cout << "imported " << file.string() << " with " << imported.importer << ": "
            << imported.mesh.vertices_mm.size() << " vertices, " << imported.mesh.triangles.size()
            << " triangles, " << imported.mm_per_file_unit << " mm per file unit\n";
  for (const std::string& note : imported.notes) std::cout << "  note: " << note << "\n";
  for (const std::string& repair : imported.repairs) std::cout << "  repair: " << repair << "\n";

  cad::FeatureExtractionOptions extraction;
  extraction.min_feature_length_mm = options.min_feature_length_mm;
  const cad::FeatureExtractionResult features = cad::ExtractWireframe(extraction, imported.mesh);
  std::cout << "extracted " << features.lines << " lines and " << features.circles
            << " circles from " << features.crease_edges << " crease edges ("
            << features.arcs_dropped << " short arcs, " << features.polyline_runs_removed
            << " free-form runs and " << features.short_features_removed << " features under "
            << options.min_feature_length_mm << " mm removed)\n";
  cad::Part part;
  part.name = file.stem().string();
  part.mesh = imported.mesh;
  part.wireframe = features.model;
  part.wireframe.symmetries = cad::FindSymmetries({}, features.model);
  return part;
}

// Stable positions (poses up to the part's symmetries, thesis §6.2) above the probability cut.
std::vector<cad::StablePosition> StablePositions(const ModelsOptions& options,
                                                 const cad::Part& part) {
  std::vector<cad::StablePosition> positions =
      cad::GroupStablePositions(cad::ComputeStablePoses({}, part.mesh), part.wireframe.symmetries);
  std::erase_if(positions, [&](const cad::StablePosition& p) {
    return p.probability < options.min_pose_probability;
  });
  return positions;
}

void ListCatalogue(const ModelsOptions& options) {
  const std::vector<cad::Part> parts =
      cad::BuildCatalogue({.max_sagitta_mm = options.max_sagitta_mm});
  std::cout << fmt::format("{:>3}  {:<16} {:<10} {:>22} {:>6} {:>7} {:>5} {:>14} {:>5}  {}\n",
                           "id",
                           "name",
                           "material",
                           "size (mm)",
                           "lines",
                           "circles",
                           "seams",
                           "symmetry",
                           "positions",
                           "most probable");
  for (const cad::Part& part : parts) {
    const Eigen::Vector3d size = cad::BoundingBox(part.mesh).Size();
    const auto positions = StablePositions(options, part);
    const int seams = CountSeams(part.wireframe);
    std::cout << fmt::format(
        "{:>3}  {:<16} {:<10} {:>22} {:>6} {:>7} {:>5} {:>14} {:>5}  {:.1f} %\n",
        part.obj_id,
        part.name,
        cad::ToString(part.material),
        fmt::format("{:.1f} x {:.1f} x {:.1f}", size.x(), size.y(), size.z()),
        part.wireframe.edges.size() - seams,
        part.wireframe.circles.size(),
        seams,
        SymmetryText(part.wireframe.symmetries),
        positions.size(),
        positions.empty() ? 0.0 : 100.0 * positions.front().probability);
  }
  std::cout << parts.size() << " parts; `palletlab models --show NAME` for one part's details\n";
}

void ShowPart(const ModelsOptions& options, const cad::Part& part) {
  const cad::WireframeModel& model = part.wireframe;
  const Eigen::Vector3d size = cad::BoundingBox(part.mesh).Size();
  std::cout << fmt::format(
      "{} (obj_id {}), {}, {:.2f} x {:.2f} x {:.2f} mm, {} triangles, volume {:.1f} mm³\n",
      part.name,
      part.obj_id,
      cad::ToString(part.material),
      size.x(),
      size.y(),
      size.z(),
      part.mesh.triangles.size(),
      cad::Volume(part.mesh));
  std::cout << fmt::format("lines ({}):\n", model.edges.size());
  for (const cad::WireframeEdge& e : model.edges) {
    const Eigen::Vector3d& a = model.vertices_mm[e.start];
    const Eigen::Vector3d& b = model.vertices_mm[e.end];
    std::cout << fmt::format(
        "  ({:8.3f} {:8.3f} {:8.3f}) -> ({:8.3f} {:8.3f} {:8.3f})  {:7.3f} mm{}\n",
        a.x(),
        a.y(),
        a.z(),
        b.x(),
        b.y(),
        b.z(),
        (b - a).norm(),
        e.seam ? "  seam" : "");
  }
  std::cout << fmt::format("circles ({}):\n", model.circles.size());
  for (const cad::Circle3d& c : model.circles) {
    std::cout << fmt::format(
        "  centre ({:8.3f} {:8.3f} {:8.3f})  normal ({:6.3f} {:6.3f} {:6.3f})  r {:.3f} mm\n",
        c.centre_mm.x(),
        c.centre_mm.y(),
        c.centre_mm.z(),
        c.normal.x(),
        c.normal.y(),
        c.normal.z(),
        c.radius_mm);
  }
  std::cout << fmt::format("symmetries: {} discrete (identity included), {} continuous\n",
                           model.symmetries.discrete.size(),
                           model.symmetries.continuous.size());
  for (const Eigen::Isometry3d& s : model.symmetries.discrete) {
    const Eigen::AngleAxisd rotation(s.linear());
    std::cout << fmt::format("  rotation {:7.2f}° about ({:6.3f} {:6.3f} {:6.3f})\n",
                             rotation.angle() * kRadToDeg,
                             rotation.axis().x(),
                             rotation.axis().y(),
                             rotation.axis().z());
  }
  for (const cad::ContinuousSymmetry& s : model.symmetries.continuous) {
    std::cout << fmt::format(
        "  any rotation about ({:6.3f} {:6.3f} {:6.3f}) through ({:.3f} {:.3f} {:.3f})\n",
        s.axis.x(),
        s.axis.y(),
        s.axis.z(),
        s.offset_mm.x(),
        s.offset_mm.y(),
        s.offset_mm.z());
  }
  const std::vector<cad::StablePose> poses = cad::ComputeStablePoses({}, part.mesh);
  const auto positions = StablePositions(options, part);
  std::cout << fmt::format(
      "stable positions ({}, from {} resting faces; index = pose in scene files):\n",
      positions.size(),
      poses.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    const cad::StablePose& p = poses[positions[i].poses.front()];
    std::cout << fmt::format(
        "  {:2}: {:6.2f} %  pose {:2} (of {} equivalent)  face normal ({:6.3f} {:6.3f} {:6.3f})  "
        "centre of mass {:.2f} mm up, {}-gon contact, margin {:.2f} mm\n",
        i,
        100.0 * positions[i].probability,
        positions[i].poses.front(),
        positions[i].poses.size(),
        p.face_normal_in_part.x(),
        p.face_normal_in_part.y(),
        p.face_normal_in_part.z(),
        p.com_height_mm,
        p.contact_polygon_mm.size(),
        p.stability_margin_mm);
  }
}

// The object ids of an existing models_info.json, or nothing when it cannot be read as one.
std::optional<std::set<int>> ExistingModelIds(const std::filesystem::path& info_file) {
  try {
    std::set<int> ids;
    for (const auto& [obj_id, info] : scenes::ReadModelsInfoFile(info_file)) ids.insert(obj_id);
    return ids;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Writes the BOP models folder: obj_NNNNNN.ply (mm), obj_NNNNNN.wire.json, models_info.json.
// Refuses a folder whose models_info.json lists other objects: rewriting it would drop them.
void ExportModels(const ModelsOptions& options, const std::vector<cad::Part>& parts) {
  const std::filesystem::path info_file =
      std::filesystem::path(options.export_dir) / "models_info.json";
  if (std::filesystem::exists(info_file)) {
    std::set<int> ids;
    for (const cad::Part& part : parts) ids.insert(part.obj_id);
    const std::optional<std::set<int>> existing = ExistingModelIds(info_file);
    if (existing != ids) {
      throw std::runtime_error(fmt::format(
          "--export {}: its models_info.json lists {} other than the {} to write; choose an "
          "empty or new folder",
          options.export_dir,
          existing ? fmt::format("objects {}", fmt::join(*existing, ", ")) : "something",
          fmt::format("objects {}", fmt::join(ids, ", "))));
    }
  }
  scenes::WriteModelFiles(parts, options.export_dir);
  std::cout << "wrote " << parts.size()
            << " models (obj_NNNNNN.ply, obj_NNNNNN.wire.json, models_info.json) to "
            << options.export_dir << "\n";
}

void Run(const ModelsOptions& options) {
  if (!options.draw_png.empty() && std::filesystem::path(options.draw_png).extension() != ".png") {
    throw std::invalid_argument("--draw " + options.draw_png +
                                ": the line drawing is written as PNG; name the file *.png");
  }
  if (!options.export_dir.empty()) {
    if (options.show.empty()) {
      ExportModels(options, cad::BuildCatalogue({.max_sagitta_mm = options.max_sagitta_mm}));
      return;
    }
  }
  if (options.show.empty()) {
    if (!options.draw_png.empty()) throw std::invalid_argument("--draw needs --show NAME|FILE");
    ListCatalogue(options);
    return;
  }
  std::optional<cad::Part> part =
      cad::FindCataloguePart({.max_sagitta_mm = options.max_sagitta_mm}, options.show);
  if (!part) {
    if (!std::filesystem::exists(options.show)) {
      throw std::runtime_error(
          "'" + options.show +
          "' is neither a catalogue part nor a file (catalogue: `palletlab models`)");
    }
    part = PartFromMeshFile(options, options.show);
  }
  ShowPart(options, *part);
  if (!options.export_dir.empty()) {
    if (part->obj_id == 0) part->obj_id = 1;  // a mesh file on its own becomes object 1
    ExportModels(options, {*part});
  }
  if (!options.draw_png.empty()) {
    cad::WritePng(cad::DrawLineDrawing({}, part->mesh, part->wireframe), options.draw_png);
    std::cout << "wrote line drawing " << options.draw_png << "\n";
  }
}

}  // namespace

Command AddModelsCommand(CLI::App& parent) {
  auto options = std::make_shared<ModelsOptions>();
  CLI::App* app = parent.add_subcommand("models",
                                        "The part catalogue: list it, show a part or mesh file "
                                        "(features, symmetries, stable poses), draw it");
  app->add_option(
      "--show",
      options->show,
      "Catalogue name or mesh file (STL, OBJ, PLY, glTF/GLB, 3MF, OFF, ...) to show in detail");
  app->add_option(
      "--draw", options->draw_png, "Write a line drawing of the shown model to this PNG file");
  app->add_option("--export",
                  options->export_dir,
                  "Write the BOP models folder (obj_NNNNNN.ply in mm, obj_NNNNNN.wire.json, "
                  "models_info.json) of the whole catalogue, or of the --show model only");
  app->add_option("--units",
                  options->units,
                  "Length unit of a mesh file (default: metres for glTF, mm otherwise)")
      ->check(CLI::IsMember({"default", "mm", "cm", "m", "inch"}))
      ->capture_default_str();
  app->add_option(
         "--up-axis", options->up_axis, "Up axis of a mesh file (default: y for glTF, z otherwise)")
      ->check(CLI::IsMember({"default", "z", "y"}))
      ->capture_default_str();
  app->add_option("--max-sagitta-mm",
                  options->max_sagitta_mm,
                  "Catalogue tessellation: largest circle-to-chord distance, mm")
      ->check(CLI::Range(1e-4, 1.0))
      ->capture_default_str();
  app->add_option("--min-feature-mm",
                  options->min_feature_length_mm,
                  "Mesh files: drop extracted features shorter than this, mm")
      ->check(NonNegative())
      ->capture_default_str();
  app->add_option("--min-pose-probability",
                  options->min_pose_probability,
                  "Hide stable poses less likely than this (0..1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
