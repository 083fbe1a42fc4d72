// `palletlab scene`: validate a scene file or a dataset spec (a file or a built-in name), expand a
// spec into its frames (--list), and print a summary: parts and poses, camera geometry and the
// pixel size each part will have in each camera.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <string>

#include "cad/file_io.h"
#include "cad/part_catalogue.h"
#include "scenes/dataset_spec.h"
#include "scenes/pinhole_camera.h"
#include "scenes/scene_generators.h"
#include "scenes/scene_geometry.h"
#include "scenes/scene_json.h"
#include "scenes/scene_validation.h"
#include "scenes/stereo_rig.h"
#include "scenes/thesis_protocol.h"
#include "tools/command.h"
#include "tools/number_checks.h"
#include "tools/progress_bar.h"

namespace palletlab::tools {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct SceneOptions {
  std::string target = "thesis_protocol";
  bool list = false;
  int frame = -1;
  bool validate = true;
  std::string write_scenes_dir;
};

// A scene or spec file larger than this is not a hand-written file; refuse it rather than parse.
constexpr std::size_t kMaxSceneFileBytes = std::size_t{64} << 20;

void PrintCamera(const char* name, const scenes::PinholeCamera& camera) {
  const Eigen::Vector3d centre = scenes::CentreInWorld(camera);
  const Eigen::Vector3d axis = camera.world_from_cam.linear().col(2);
  const double tilt_deg = std::acos(std::clamp(-axis.z(), -1.0, 1.0)) * kRadToDeg;
  const double distance = centre.norm();
  std::cout << fmt::format(
      "  {:<5} {}x{} px, fx {:.1f} fy {:.1f} cx {:.1f} cy {:.1f}, centre ({:.1f} {:.1f} {:.1f}) "
      "mm, "
      "{:.1f} mm from the pallet centre, {:.1f}° from vertical, {:.3f} mm/px at the centre\n",
      name,
      camera.width_px,
      camera.height_px,
      camera.intrinsics.fx,
      camera.intrinsics.fy,
      camera.intrinsics.cx,
      camera.intrinsics.cy,
      centre.x(),
      centre.y(),
      centre.z(),
      distance,
      tilt_deg,
      distance / camera.intrinsics.fx);
}

// Width × height in pixels of the part's projected vertices, or "out of view".
std::string PixelExtent(const scenes::PinholeCamera& camera,
                        const cad::TriangleMesh& mesh,
                        const Eigen::Isometry3d& world_from_part) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const Eigen::Vector3d& v : mesh.vertices_mm) {
    const std::optional<Eigen::Vector2d> px = scenes::Project(camera, world_from_part * v);
    if (!px) return "behind the camera";
    lo = lo.cwiseMin(*px);
    hi = hi.cwiseMax(*px);
  }
  const bool inside =
      lo.minCoeff() >= -0.5 && hi.x() <= camera.width_px - 0.5 && hi.y() <= camera.height_px - 0.5;
  return fmt::format(
      "{:.0f}x{:.0f} px{}", hi.x() - lo.x(), hi.y() - lo.y(), inside ? "" : " (cut off)");
}

// Validates one scene, named `name` in errors of resolution; returns its problems (empty when
// fine).
std::vector<scenes::SceneProblem> Problems(scenes::PartResolver& resolver,
                                           const scenes::Scene& scene,
                                           const std::string& name,
                                           scenes::ResolvedScene* resolved_out = nullptr) {
  scenes::ResolvedScene resolved = scenes::ResolveScene(resolver, scene, name);
  auto problems = scenes::FindSceneProblems({}, scene, resolved);
  if (resolved_out) *resolved_out = std::move(resolved);
  return problems;
}

void PrintScene(scenes::PartResolver& resolver,
                const scenes::Scene& scene,
                const std::string& name,
                bool validate) {
  scenes::ResolvedScene resolved;
  const auto problems = Problems(resolver, scene, name, &resolved);
  std::cout << fmt::format(
      "pallet {:.0f} x {:.0f} mm ({}), {} parts, {} clutter items, {} lights, {} spp, seed {}\n",
      scene.pallet.size_mm.x(),
      scene.pallet.size_mm.y(),
      scene.pallet.material,
      scene.parts.size(),
      scene.clutter.size(),
      scene.lights.size(),
      scene.render.samples_per_pixel,
      scene.render.seed);
  std::cout << fmt::format("rig: baseline {:.1f} mm, optical axes converge at {:.1f}°\n",
                           scenes::BaselineMm(scene.rig),
                           std::acos(std::clamp(scene.rig.left.world_from_cam.linear().col(2).dot(
                                                    scene.rig.right.world_from_cam.linear().col(2)),
                                                -1.0,
                                                1.0)) *
                               kRadToDeg);
  PrintCamera("left", scene.rig.left);
  PrintCamera("right", scene.rig.right);
  std::cout << "parts:\n";
  for (size_t i = 0; i < resolved.parts.size(); ++i) {
    const scenes::ResolvedPart& rp = resolved.parts[i];
    const scenes::PlacedPart& placed = scene.parts[i];
    const std::string pose =
        placed.world_from_part
            ? std::string("explicit world_from_part")
            : fmt::format("stable pose {} (of {}), yaw {:.1f}°, at ({:.1f} {:.1f}) mm",
                          placed.stable_pose,
                          rp.stable_poses.size(),
                          placed.yaw_deg,
                          placed.xy_mm.x(),
                          placed.xy_mm.y());
    std::cout << fmt::format("  [{}] {} (obj_id {}), {}, {}; left {}, right {}\n",
                             i,
                             rp.part->name,
                             rp.part->obj_id,
                             rp.material,
                             pose,
                             PixelExtent(scene.rig.left, rp.part->mesh, rp.world_from_part),
                             PixelExtent(scene.rig.right, rp.part->mesh, rp.world_from_part));
  }
  if (!validate) return;
  if (problems.empty()) {
    std::cout << "valid: no problems\n";
    return;
  }
  std::string message =
      fmt::format("{} problem{}:", problems.size(), problems.size() == 1 ? "" : "s");
  for (const scenes::SceneProblem& p : problems) message += "\n  " + p.field + ": " + p.message;
  throw std::runtime_error(message);
}

void PrintSpec(const SceneOptions& options,
               const scenes::DatasetSpec& spec,
               const std::string& source) {
  const int frames = scenes::FrameCount(spec);
  std::cout << fmt::format(
      "{}: generator {}, seed {}, {} frames\n", source, spec.generator, spec.seed, frames);
  const std::vector<scenes::GeneratedFrame> expanded = scenes::ExpandDatasetSpec(spec);

  if (spec.generator == "thesis_protocol") {
    std::cout << fmt::format(
        "{:<16} {:>9} {:>6}  {}\n", "part", "positions", "frames", "probabilities");
    for (const scenes::ThesisProtocolPart& part :
         scenes::ThesisProtocolPlan(spec.thesis_protocol)) {
      std::string probabilities;
      for (const double p : part.pose_probabilities) probabilities += fmt::format(" {:.3f}", p);
      std::cout << fmt::format("{:<16} {:>9} {:>6} {}\n",
                               part.part,
                               part.stable_poses.size(),
                               part.frames,
                               probabilities);
    }
  } else {
    std::map<std::string, int> per_part;
    for (const scenes::GeneratedFrame& f : expanded) {
      for (const scenes::PlacedPart& p : f.scene.parts)
        ++per_part[p.part.empty() ? p.mesh_file : p.part];
    }
    std::cout << "part instances over all frames:\n";
    for (const auto& [name, count] : per_part)
      std::cout << fmt::format("  {:<16} {:>6}\n", name, count);
  }

  if (options.list) {
    for (const scenes::GeneratedFrame& f : expanded) {
      std::string labels;
      for (const auto& [key, value] : f.labels) labels += " " + key + "=" + value;
      std::cout << fmt::format("{:6}{}\n", f.frame_index, labels);
    }
  }
  if (!options.write_scenes_dir.empty()) {
    std::filesystem::create_directories(options.write_scenes_dir);
    for (const scenes::GeneratedFrame& f : expanded) {
      cad::WriteFileAtomically(std::filesystem::path(options.write_scenes_dir) /
                                   fmt::format("{:06}.json", f.frame_index),
                               scenes::SceneToJson(f.scene));
    }
    std::cout << "wrote " << expanded.size() << " scene files to " << options.write_scenes_dir
              << "\n";
  }

  scenes::PartResolver resolver({});
  if (options.frame >= 0) {
    if (options.frame >= frames) {
      throw std::invalid_argument(fmt::format(
          "--frame {} is out of range (the spec has {} frames)", options.frame, frames));
    }
    std::cout << fmt::format("frame {}:\n", options.frame);
    PrintScene(resolver,
               expanded[options.frame].scene,
               scenes::FrameName(spec, options.frame),
               options.validate);
    return;
  }
  if (!options.validate) return;
  ProgressBar bar("validating", frames, "frames");
  std::string failures;
  int failed = 0;
  for (const scenes::GeneratedFrame& f : expanded) {
    const std::string name = scenes::FrameName(spec, f.frame_index);
    for (const scenes::SceneProblem& p : Problems(resolver, f.scene, name)) {
      failures += fmt::format("\n  {}: {}: {}", name, p.field, p.message);
      ++failed;
    }
    bar.Update(f.frame_index + 1);
  }
  bar.Finish();
  if (failed > 0) {
    throw std::runtime_error(
        fmt::format("{} problem{}:{}", failed, failed == 1 ? "" : "s", failures));
  }
  std::cout << fmt::format("valid: all {} frames\n", frames);
}

void Run(const SceneOptions& options) {
  // Into a new or empty folder only: another spec's frames left beside these would read as one
  // set of scenes.
  const std::filesystem::path scenes_dir(options.write_scenes_dir);
  if (!scenes_dir.empty() && std::filesystem::exists(scenes_dir) &&
      !(std::filesystem::is_directory(scenes_dir) && std::filesystem::is_empty(scenes_dir))) {
    throw std::runtime_error("--write-scenes " + scenes_dir.string() +
                             " is not an empty folder; choose an empty or new one");
  }
  const std::filesystem::path file(options.target);
  if (!std::filesystem::exists(file)) {
    const std::vector<std::string> names = scenes::BuiltInDatasetSpecNames();
    if (std::find(names.begin(), names.end(), options.target) == names.end()) {
      std::string known;
      for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
      throw std::runtime_error("'" + options.target +
                               "' is neither a file nor a built-in dataset spec (" + known + ")");
    }
    PrintSpec(options, scenes::BuiltInDatasetSpec(options.target), "built-in " + options.target);
    return;
  }
  const std::string text = cad::ReadFileCapped(file, kMaxSceneFileBytes);
  if (scenes::IsDatasetSpecJson(text)) {
    PrintSpec(options, scenes::ReadDatasetSpecFile(file), file.string());
    return;
  }
  const scenes::Scene scene = scenes::SceneFromJson(text, file.string());
  // These select among a spec's frames; a scene file has one, so they would do nothing.
  if (options.list || options.frame >= 0 || !options.write_scenes_dir.empty()) {
    throw std::invalid_argument(
        file.string() +
        ": a scene file, not a dataset spec; --list, --frame and --write-scenes apply to specs");
  }
  scenes::ResolveOptions resolve;
  resolve.base_folder = file.parent_path();
  scenes::PartResolver resolver(resolve);
  std::cout << file.string() << ": scene\n";
  PrintScene(resolver, scene, file.string(), options.validate);
}

}  // namespace

Command AddSceneCommand(CLI::App& parent) {
  auto options = std::make_shared<SceneOptions>();
  CLI::App* app = parent.add_subcommand(
      "scene", "Validate a scene or dataset spec, expand a spec into its frames, print a summary");
  app->add_option("target",
                  options->target,
                  "A scene file, a dataset spec file, or a built-in spec name (thesis_protocol, "
                  "soma_protocol, random_pallet, sweep_<axis>, ...)")
      ->capture_default_str();
  app->add_flag("--list", options->list, "List every frame of a spec with its labels");
  app->add_option("--frame", options->frame, "Print the summary of this frame of a spec (0-based)")
      ->check(NonNegative());
  app->add_flag("!--no-validate",
                options->validate,
                "Skip the geometric checks (intersections, pallet, cameras)");
  app->add_option("--write-scenes",
                  options->write_scenes_dir,
                  "Write each frame of a spec as a scene JSON file into this folder");
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
