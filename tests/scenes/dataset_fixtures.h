// Small synthetic frames and folder helpers shared by the dataset layout tests (64×48 images, so
// the tests stay fast).
#pragma once

#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "scenes/dataset_layout.h"
#include "scenes/default_rig.h"
#include "tests/testing/temp_folder.h"

namespace palletlab::scenes::testing {

inline constexpr int kWidth = 64;
inline constexpr int kHeight = 48;

using palletlab::testing::TempFolder;

template <typename Pixel>
Image<Pixel> Pattern(int seed, int scale) {
  Image<Pixel> image = MakeImage<Pixel>(kWidth, kHeight);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      image.At(x, y) = static_cast<Pixel>((x * 7 + y * 13 + seed * 31) * scale);
    }
  }
  return image;
}

inline GrayImage Mask(int x0, int y0, int x1, int y1) {
  GrayImage mask = MakeImage<std::uint8_t>(kWidth, kHeight);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) mask.At(x, y) = 255;
  }
  return mask;
}

inline Eigen::Isometry3d Pose(double angle_rad,
                              const Eigen::Vector3d& axis,
                              const Eigen::Vector3d& t_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.rotate(Eigen::AngleAxisd(angle_rad, axis.normalized()));
  pose.translation() = t_mm;
  return pose;
}

inline ViewTruth MakeView(int im_id, int side, int instances) {
  ViewTruth view;
  view.camera.cam_K << 80.0 + side, 0, 31.5, 0, 80.5, 23.5, 0, 0, 1;
  view.camera.cam_R_w2c =
      Pose(0.1 * im_id + side, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero()).linear();
  view.camera.cam_t_w2c_mm << 1.0 / 3.0, -2.5 * side, 1000.0 + im_id;
  view.gray = Pattern<std::uint8_t>(im_id * 2 + side, 1);
  view.depth = Pattern<std::uint16_t>(im_id * 2 + side, 97);
  for (int i = 0; i < instances; ++i) {
    const Eigen::Isometry3d pose =
        Pose(0.3 + i + side, Eigen::Vector3d(0.2, -0.4, 1), {10.0 * i, 2.0 / 7.0, 900.0});
    view.gt.push_back({i + 1, pose.linear(), pose.translation()});
    GtInfo info;
    info.bbox_obj << 2 * i, 3, 20, 10 + im_id;
    info.bbox_visib << 2 * i, 4, 18, 9;
    info.px_count_all = 200 + i;
    info.px_count_valid = 190 + i;
    info.px_count_visib = 150 + side;
    info.visib_fract = info.px_count_visib / static_cast<double>(info.px_count_all);
    info.visib_fract_exact = 0.7312345678901234 - 0.01 * i;
    view.gt_info.push_back(info);
    view.masks.push_back(Mask(2 * i, 3, 2 * i + 20, 13 + im_id % 30));
    view.masks_visib.push_back(Mask(2 * i, 4, 2 * i + 18, 13));
    InstanceFeatures features;
    features.lines.push_back({3, {Eigen::Vector4d(1.25, 2.5, 30.125, 7.0 / 3.0)}});
    features.lines.push_back({5, {}});
    ProjectedCircle circle;
    circle.model_circle = 1;
    circle.conic << 1.0, 0.1, 2.0, -3.0, 4.0 + side, -1e-3;
    circle.visible_arcs_rad = {Eigen::Vector2d(0.0, 1.5), Eigen::Vector2d(2.0, 3.0)};
    features.circles.push_back(circle);
    view.features.push_back(features);
  }
  return view;
}

// A complete frame with `instances` instances whose every value depends on im_id.
inline FrameTruth MakeFrame(int im_id, int instances = 2) {
  FrameTruth frame;
  frame.im_id = im_id;
  frame.left = MakeView(im_id, 0, instances);
  frame.right = MakeView(im_id, 1, instances);
  for (int i = 0; i < instances; ++i) {
    frame.world.push_back(
        {i + 1,
         Pose(0.5 * i + 0.01 * im_id, Eigen::Vector3d::UnitZ(), {1.5 * i, -2.0, 12.5}),
         i == 0 ? 2 : -1,
         17.25 + im_id});
  }
  frame.scene = DefaultScene();
  frame.scene.render.seed = 1000 + im_id;
  return frame;
}

inline DatasetInfo MakeInfo() {
  DatasetInfo info;
  info.spec_json = R"({"count":3,"generator":"random_pallet","parts":["l_bracket","flange"]})";
  info.generator_version = "palletlab-test 1";
  info.seed = 42;
  info.models = {{1, "l_bracket"}, {2, "flange"}};
  info.frames_per_scene = 4;  // small, so the tests cover several scene folders
  return info;
}

// Every regular file under `folder`, relative path → bytes.
inline std::map<std::string, std::string> ReadTree(const std::filesystem::path& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream stream(entry.path(), std::ios::binary);
    files[std::filesystem::relative(entry.path(), folder).generic_string()] =
        std::string(std::istreambuf_iterator<char>(stream), {});
  }
  return files;
}

inline void WriteText(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

inline std::string ReadText(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(stream), {});
}

}  // namespace palletlab::scenes::testing
