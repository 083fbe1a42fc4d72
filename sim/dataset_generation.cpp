#include "sim/dataset_generation.h"

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenes/material.h"
#include "scenes/scene_generators.h"
#include "scenes/scene_validation.h"
#include "sim/sensor.h"

namespace palletlab::sim {

void DatasetGenerationOptions::Check() const {
  if (out_folder.empty())
    throw std::invalid_argument("DatasetGenerationOptions::out_folder must not be empty");
  if (threads < 0) throw std::invalid_argument("DatasetGenerationOptions::threads must be >= 0");
  if (shard_count < 1)
    throw std::invalid_argument("DatasetGenerationOptions::shard_count must be >= 1");
  if (shard_index < 0 || shard_index >= shard_count)
    throw std::invalid_argument(
        "DatasetGenerationOptions::shard_index must be in [0, shard_count)");
  if (frames && (frames->first < 0 || frames->second < frames->first))
    throw std::invalid_argument(
        "DatasetGenerationOptions::frames must be [first, end), 0 <= first <= end");
  if (samples_per_pixel < 0)
    throw std::invalid_argument("DatasetGenerationOptions::samples_per_pixel must be >= 0");
  if (adaptive_max_samples_per_pixel > 65536)
    throw std::invalid_argument(
        "DatasetGenerationOptions::adaptive_max_samples_per_pixel must be <= 65536");
  ground_truth.Check();
  features.Check();
  renderer.Check();
}

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

scenes::ViewTruth RenderView(const Renderer& renderer,
                             const GroundTruthScenes& truth_scenes,
                             const scenes::ResolvedScene& resolved,
                             const std::vector<int>& obj_ids,
                             const scenes::PinholeCamera& camera,
                             int camera_index,
                             const GroundTruthOptions& ground_truth,
                             const FeatureVisibilityOptions& features) {
  const auto start = std::chrono::steady_clock::now();
  const RenderedImage image = renderer.Render(camera, camera_index);
  const double render_s = SecondsSince(start);
  ViewGroundTruth truth =
      ComputeViewGroundTruth(truth_scenes, obj_ids, camera, image, ground_truth);
  const double truth_s = SecondsSince(start) - render_s;
  scenes::ViewTruth view;
  view.camera = truth.camera;
  view.gt = std::move(truth.gt);
  view.gt_info = std::move(truth.gt_info);
  view.gray = GrayOfSensorPixels(image.width, image.height, image.channels, image.pixels);
  if (image.channels == 3) view.rgb = {image.width, image.height, image.pixels};
  view.depth = std::move(truth.depth);
  view.masks = std::move(truth.masks);
  view.masks_visib = std::move(truth.masks_visib);
  for (size_t p = 0; p < resolved.parts.size(); ++p) {
    view.features.push_back(ProjectInstanceFeatures(truth_scenes.Full(),
                                                    resolved.parts[p].part->wireframe,
                                                    resolved.parts[p].world_from_part,
                                                    camera,
                                                    features));
  }
  spdlog::debug("camera {}: render {:.2f} s, masks and visibility {:.2f} s, features {:.2f} s",
                camera_index,
                render_s,
                truth_s,
                SecondsSince(start) - render_s - truth_s);
  return view;
}

// A folder to resume into: new, empty, or one a DatasetWriter started, which writes dataset.json
// right after taking its lock (scenes/dataset_writer.cpp), so that only an interruption between
// the two leaves the lock file alone. Anything else is not a dataset of ours, and resuming would
// write one in amongst its files.
void RequireResumableFolder(const std::filesystem::path& folder) {
  if (!std::filesystem::is_directory(folder) || std::filesystem::exists(folder / "dataset.json")) {
    return;
  }
  std::vector<std::string> names;
  for (const std::filesystem::directory_entry& entry :
       std::filesystem::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name != ".writer.lock") names.push_back(name);
  }
  if (names.empty()) return;
  std::sort(names.begin(), names.end());
  std::string listed;
  for (size_t i = 0; i < names.size() && i < 5; ++i) listed += (i == 0 ? "" : ", ") + names[i];
  if (names.size() > 5) listed += ", ...";
  throw std::runtime_error(folder.string() + ": holds no dataset.json but other files (" + listed +
                           "), so it is no dataset to resume; choose an empty or new folder");
}

}  // namespace

scenes::FrameTruth RenderFrameTruth(int im_id,
                                    const scenes::Scene& scene,
                                    const scenes::ResolvedScene& resolved,
                                    const GroundTruthOptions& ground_truth,
                                    const FeatureVisibilityOptions& features,
                                    const RendererOptions& renderer_options) {
  std::vector<PlacedMesh> placed;
  std::vector<int> obj_ids;
  for (const scenes::ResolvedPart& part : resolved.parts) {
    placed.push_back({&part.part->mesh,
                      part.world_from_part,
                      scenes::ResolveMaterial(part.material, scene.materials)});
    obj_ids.push_back(part.part->obj_id);
  }
  const RenderInput input = BuildRenderInput(scene, placed);
  const Renderer renderer(input, renderer_options);
  const GroundTruthScenes truth_scenes(input, static_cast<int>(placed.size()));

  scenes::FrameTruth frame;
  frame.im_id = im_id;
  frame.scene = scene;
  frame.left = RenderView(
      renderer, truth_scenes, resolved, obj_ids, scene.rig.left, 0, ground_truth, features);
  frame.right = RenderView(
      renderer, truth_scenes, resolved, obj_ids, scene.rig.right, 1, ground_truth, features);
  for (size_t p = 0; p < resolved.parts.size(); ++p) {
    const scenes::PlacedPart& placement = scene.parts.at(resolved.parts[p].placement_index);
    scenes::GtWorld world;
    world.obj_id = obj_ids[p];
    world.world_from_part = resolved.parts[p].world_from_part;
    world.stable_pose = placement.world_from_part ? -1 : placement.stable_pose;
    world.yaw_deg = placement.world_from_part ? 0.0 : placement.yaw_deg;
    frame.world.push_back(world);
  }
  return frame;
}

DatasetGenerationResult GenerateDataset(const DatasetGenerationOptions& options,
                                        const scenes::DatasetSpec& spec_in,
                                        const std::function<void(int, int)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  scenes::DatasetSpec spec = spec_in;
  const auto override_render = [&](scenes::RenderSettings& render) {
    if (options.samples_per_pixel > 0) render.samples_per_pixel = options.samples_per_pixel;
    if (options.adaptive_max_samples_per_pixel >= 0)
      render.adaptive_max_samples_per_pixel = options.adaptive_max_samples_per_pixel;
    if (options.smooth_shading) render.smooth_shading = *options.smooth_shading;
  };
  override_render(spec.base.render);
  const int frame_count = scenes::FrameCount(spec);
  const auto frame_scene = [&](int k) {
    scenes::Scene scene = scenes::GenerateFrame(spec, k).scene;
    override_render(scene.render);
    return scene;
  };

  if (options.frames && options.frames->first >= frame_count) {
    throw std::invalid_argument("frames " + std::to_string(options.frames->first) + ":" +
                                std::to_string(options.frames->second) + " select none of the " +
                                std::to_string(frame_count) +
                                " frames of the spec (0:" + std::to_string(frame_count) + ")");
  }
  const std::filesystem::path folder(options.out_folder);
  if (!options.resume && std::filesystem::exists(folder) &&
      !(std::filesystem::is_directory(folder) && std::filesystem::is_empty(folder))) {
    throw std::runtime_error(folder.string() +
                             ": exists and is not an empty folder; resume to continue the "
                             "dataset there, or choose another folder");
  }
  if (options.resume) RequireResumableFolder(folder);

  // Resolve every frame of the spec in frame order (not only this shard's), so that object ids
  // of mesh-file parts, the models and dataset.json are the same for every shard.
  scenes::PartResolver resolver({});
  std::map<int, std::shared_ptr<const cad::Part>> models;
  std::map<int, std::string> model_names;
  scenes::StereoRig rig = spec.base.rig;
  // Kept for the frames, so that no worker touches the (not thread-safe) resolver.
  std::vector<scenes::Scene> scenes_of_frames(frame_count);
  std::vector<scenes::ResolvedScene> resolved_frames(frame_count);
  for (int k = 0; k < frame_count; ++k) {
    scenes_of_frames[k] = frame_scene(k);
    const scenes::Scene& scene = scenes_of_frames[k];
    if (k == 0) rig = scene.rig;
    resolved_frames[k] = scenes::ResolveScene(resolver, scene, scenes::FrameName(spec, k));
    const scenes::ResolvedScene& resolved = resolved_frames[k];
    for (const scenes::ResolvedPart& part : resolved.parts) {
      const scenes::PlacedPart& placement = scene.parts.at(part.placement_index);
      models.emplace(part.part->obj_id, part.part);
      model_names.emplace(part.part->obj_id,
                          placement.part.empty() ? placement.mesh_file : placement.part);
    }
  }

  const int first = options.frames ? std::min(options.frames->first, frame_count) : 0;
  const int end = options.frames ? std::min(options.frames->second, frame_count) : frame_count;
  std::vector<int> selected;
  for (int k = first; k < end; ++k) {
    if (k % options.shard_count == options.shard_index) selected.push_back(k);
  }
  if (options.validate_scenes) {
    std::vector<scenes::NamedScene> named;
    for (const int k : selected)
      named.push_back({scenes::FrameName(spec, k), &scenes_of_frames[k], &resolved_frames[k]});
    // The command line's name for validate_scenes = false.
    scenes::ValidateScenes({}, named, "nothing was written (--no-validate renders it anyway)");
  }

  scenes::DatasetInfo info;
  info.spec_json = scenes::DatasetSpecToJson(spec);
  info.generator_version = options.generator_version;
  info.seed = spec.seed;
  for (const auto& [obj_id, name] : model_names) info.models.push_back({obj_id, name});

  std::filesystem::create_directories(folder);
  scenes::DatasetWriter writer(folder, info, options.writer);
  std::vector<cad::Part> parts;
  for (const auto& [obj_id, part] : models) parts.push_back(*part);
  writer.WriteModels(parts);
  writer.WriteCalibration(rig);

  DatasetGenerationResult result;
  result.frames_total = frame_count;
  result.resume = writer.ResumeReport();
  std::vector<int> todo;
  for (const int k : selected) {
    ++result.frames_selected;
    if (writer.IsFrameDone(k)) {
      ++result.frames_skipped;
    } else {
      todo.push_back(k);
    }
  }

  std::unique_ptr<tbb::global_control> limit;
  if (options.threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<size_t>(options.threads));
  }
  std::mutex mutex;  // guards the counters and progress
  int done = 0;
  double render_seconds = 0.0;
  if (progress && !todo.empty()) progress(0, static_cast<int>(todo.size()));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, todo.size(), 1),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        const auto frame_start = std::chrono::steady_clock::now();
                        const int k = todo[i];
                        const scenes::FrameTruth frame = RenderFrameTruth(k,
                                                                          scenes_of_frames[k],
                                                                          resolved_frames[k],
                                                                          options.ground_truth,
                                                                          options.features,
                                                                          options.renderer);
                        writer.WriteFrame(frame);
                        const std::lock_guard lock(mutex);
                        ++done;
                        render_seconds += SecondsSince(frame_start);
                        if (progress) progress(done, static_cast<int>(todo.size()));
                      }
                    });
  writer.Finish();
  result.frames_written = done;
  result.render_seconds = render_seconds;
  result.seconds = SecondsSince(start);
  return result;
}

std::ostream& operator<<(std::ostream& os, const DatasetGenerationOptions& options) {
  os << "DatasetGenerationOptions{out_folder=" << options.out_folder
     << ", threads=" << options.threads << ", shard=" << options.shard_index << "/"
     << options.shard_count << ", resume=" << options.resume;
  if (options.frames) os << ", frames=" << options.frames->first << ":" << options.frames->second;
  return os << ", samples_per_pixel=" << options.samples_per_pixel
            << ", adaptive_max_samples_per_pixel=" << options.adaptive_max_samples_per_pixel
            << ", smooth_shading="
            << (options.smooth_shading ? (*options.smooth_shading ? "on" : "off") : "spec")
            << ", generator_version=" << options.generator_version << ", " << options.ground_truth
            << ", " << options.features << "}";
}

std::ostream& operator<<(std::ostream& os, const DatasetGenerationResult& result) {
  return os << "DatasetGenerationResult{" << result.frames_written << " written, "
            << result.frames_skipped << " skipped, " << result.frames_selected << " selected of "
            << result.frames_total << ", " << result.seconds << " s, render "
            << result.render_seconds << " s, " << result.resume << "}";
}

}  // namespace palletlab::sim
