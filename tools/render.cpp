// `palletlab render SCENE.json --out DIR`: renders one scene file as a one-frame dataset (the
// layout of scenes/dataset_layout.h) plus preview.png: the stereo pair side by side with the
// ground-truth visible edges (green) and visible circle arcs (red) drawn over it.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "cad/file_io.h"
#include "scenes/dataset_reader.h"
#include "scenes/dataset_spec.h"
#include "scenes/scene_geometry.h"
#include "scenes/scene_json.h"
#include "sim/dataset_generation.h"
#include "sim/feature_visibility.h"
#include "tools/command.h"

namespace palletlab::tools {
namespace {

struct RenderCommandOptions {
  std::string scene_file;
  std::string out_dir;
  int samples_per_pixel = 0;
  int adaptive_max_samples_per_pixel = -1;  // < 0: as the spec or scene says
  bool no_validate = false;
};

// The grey image of one view with its visible features drawn in colour.
cv::Mat Overlay(const scenes::ViewTruth& view,
                const scenes::ResolvedScene& resolved,
                const scenes::PinholeCamera& camera) {
  const cv::Mat grey(view.gray.height_px,
                     view.gray.width_px,
                     CV_8UC1,
                     const_cast<std::uint8_t*>(view.gray.pixels.data()));
  cv::Mat overlay;
  cv::cvtColor(grey, overlay, cv::COLOR_GRAY2BGR);
  for (size_t p = 0; p < view.features.size() && p < resolved.parts.size(); ++p) {
    for (const scenes::ProjectedEdge& edge : view.features[p].lines) {
      for (const Eigen::Vector4d& s : edge.segments_px) {
        cv::line(overlay,
                 cv::Point2d(s[0], s[1]),
                 cv::Point2d(s[2], s[3]),
                 cv::Scalar(0, 220, 0),
                 1,
                 cv::LINE_AA);
      }
    }
    const cad::WireframeModel& model = resolved.parts[p].part->wireframe;
    for (const scenes::ProjectedCircle& circle : view.features[p].circles) {
      for (const Eigen::Vector2d& arc : circle.visible_arcs_rad) {
        // The arc as a polyline of distorted pixels, about 2° a piece.
        const int pieces = std::max(2, static_cast<int>(std::ceil((arc[1] - arc[0]) / 0.035)));
        std::vector<cv::Point2d> points;
        for (int i = 0; i <= pieces; ++i) {
          const double theta = arc[0] + (arc[1] - arc[0]) * i / pieces;
          const auto pixel =
              scenes::Project(camera,
                              resolved.parts[p].world_from_part *
                                  sim::CirclePoint(model.circles.at(circle.model_circle), theta));
          if (pixel) points.emplace_back(pixel->x(), pixel->y());
        }
        for (size_t i = 1; i < points.size(); ++i) {
          cv::line(overlay, points[i - 1], points[i], cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
        }
      }
    }
  }
  return overlay;
}

// Renders the one-frame dataset of `spec` into `out` and the preview beside it.
void RenderInto(const std::filesystem::path& out,
                const scenes::DatasetSpec& spec,
                const std::filesystem::path& scene_file,
                const RenderCommandOptions& options) {
  sim::DatasetGenerationOptions generation;
  generation.out_folder = out.string();
  generation.samples_per_pixel = options.samples_per_pixel;
  generation.adaptive_max_samples_per_pixel = options.adaptive_max_samples_per_pixel;
  generation.validate_scenes = !options.no_validate;
  const sim::DatasetGenerationResult result = sim::GenerateDataset(generation, spec);

  const scenes::FrameTruth frame = scenes::DatasetReader(out).ReadFrame(0);
  scenes::ResolveOptions resolve;
  resolve.base_folder = scene_file.parent_path();
  const scenes::ResolvedScene resolved = scenes::ResolveScene(resolve, frame.scene);
  cv::Mat preview;
  cv::hconcat(Overlay(frame.left, resolved, frame.scene.rig.left),
              Overlay(frame.right, resolved, frame.scene.rig.right),
              preview);
  const std::filesystem::path preview_file = out / "preview.png";
  if (!cv::imwrite(preview_file.string(), preview))
    throw std::runtime_error(preview_file.string() + ": cannot write");
  int segments = 0, arcs = 0;
  for (const scenes::ViewTruth* view : {&frame.left, &frame.right}) {
    for (const scenes::InstanceFeatures& features : view->features) {
      for (const scenes::ProjectedEdge& edge : features.lines)
        segments += static_cast<int>(edge.segments_px.size());
      for (const scenes::ProjectedCircle& circle : features.circles)
        arcs += static_cast<int>(circle.visible_arcs_rad.size());
    }
  }
  std::cout << fmt::format(
      "palletlab render: {} parts, {} visible edge segments and {} circle arcs in both views; "
      "dataset and preview.png in {} ({:.1f} s)\n",
      frame.world.size(),
      segments,
      arcs,
      std::filesystem::absolute(out).string(),
      result.seconds);
}

void Run(const RenderCommandOptions& options) {
  const std::filesystem::path scene_file = std::filesystem::absolute(options.scene_file);
  // A dataset spec is not a scene: say so rather than "unknown key 'base'".
  if (std::filesystem::is_regular_file(scene_file) &&
      scenes::IsDatasetSpecJson(cad::ReadFileCapped(scene_file, std::size_t{1} << 30))) {
    throw std::invalid_argument(scene_file.string() +
                                ": a dataset spec, not a scene file; render it with "
                                "`palletlab dataset SPEC --out DIR`");
  }
  const scenes::Scene scene = scenes::ReadSceneFile(scene_file);
  scenes::DatasetSpec spec;
  spec.generator = "scenes";
  spec.base = scene;
  spec.seed = scene.render.seed;
  spec.scenes.files = {scene_file.string()};
  spec.scenes.base_dir = scene_file.parent_path();

  const std::filesystem::path out(options.out_dir);
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out)) {
    throw std::runtime_error("--out " + out.string() +
                             " is a file, not a folder; choose an empty or new folder");
  }
  if (std::filesystem::exists(out) && !std::filesystem::is_empty(out)) {
    throw std::runtime_error("--out " + out.string() +
                             " is not empty; choose an empty or new folder");
  }
  const bool out_existed = std::filesystem::exists(out);
  try {
    RenderInto(out, spec, scene_file, options);
  } catch (...) {
    // The folder was new or empty, so all in it is this run's: a failed render leaves nothing
    // that would block the rerun as "not empty".
    std::error_code ignored;
    if (out_existed) {
      for (const auto& entry : std::filesystem::directory_iterator(out, ignored))
        std::filesystem::remove_all(entry.path(), ignored);
    } else {
      std::filesystem::remove_all(out, ignored);
    }
    throw;
  }
}

}  // namespace

Command AddRenderCommand(CLI::App& parent) {
  auto options = std::make_shared<RenderCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "render",
      "Render one scene file into a one-frame dataset plus a preview of the pair with the "
      "ground-truth features");
  app->add_option("scene", options->scene_file, "A scene JSON file")->required();
  app->add_option("--out", options->out_dir, "Output folder (created; must be empty)")->required();
  app->add_option("--spp", options->samples_per_pixel, "Samples per pixel; 0 = as the scene says")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  app->add_option(
         "--adaptive-max-spp",
         options->adaptive_max_samples_per_pixel,
         "Adaptive sampling: at most this many samples per pixel where the noise is high "
         "(render.adaptive_max_samples_per_pixel of the scene; < 0 = as the scene says; 0 = off)")
      ->check(CLI::Range(-1, 65536))
      ->capture_default_str();
  app->add_flag("--no-validate",
                options->no_validate,
                "Render a scene that could not be physically real (intersecting or floating "
                "parts, lights inside solids), which is refused otherwise");
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
