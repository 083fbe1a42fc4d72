// `palletlab circle-sheets`: the printed-circle experiment of thesis §4.5.7 (Tables 4-2 and
// 4-3) on rendered sheets (scenes/circle_sheets.h): every sheet placement is rendered, its
// ellipses detected by the 2-D stage and reconstructed by ellipse stereo — the thesis's method
// and the closed-form alternative on the same primitives — and the 3-D circles compared with the
// printed disks: distances between adjacent centres (Table 4-2), radii and the normal's angles
// with the vertical in the x-z and y-z planes (Table 4-3), and the errors against the truth
// (centre error in % of the radius, radius error, normal angle), beside the thesis's figures.
#include "scenes/circle_sheets.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cad/file_io.h"
#include "recog/primitives.h"
#include "recog/stereo.h"
#include "scenes/scene_json.h"
#include "sim/noise_renders.h"
#include "sim/printed_sheet.h"
#include "tools/command.h"
#include "tools/frame_range.h"
#include "tools/stereo_precision.h"

namespace palletlab::tools {
namespace {

struct CircleSheetsCommandOptions {
  std::string out_dir;  // empty: nothing written
  std::string frames;   // "a:b" of the placements, empty: all
  int samples_per_pixel = scenes::CircleSheetOptions{}.samples_per_pixel;
};

// The thesis's figures, transcribed from Tables 4-2 and 4-3 (for printing beside ours).
struct ThesisDistanceRow {
  double true_cm;
  int count;
  double mean_cm, sd_cm, cv_pct;
};
constexpr std::array<ThesisDistanceRow, 5> kThesisTable42 = {{{3.96, 72, 3.969, 0.079, 1.99},
                                                              {4.95, 62, 4.952, 0.086, 1.74},
                                                              {5.94, 68, 5.929, 0.129, 2.17},
                                                              {6.93, 42, 6.939, 0.131, 1.88},
                                                              {7.92, 42, 7.905, 0.197, 2.49}}};
struct ThesisRadiusRow {
  double true_mm;
  int count;
  double mean_mm, sd_mm, xz_deg, xz_sd_deg, yz_deg, yz_sd_deg;
};
constexpr std::array<ThesisRadiusRow, 5> kThesisTable43 = {
    {{14.85, 46, 14.948, 0.242, 0.062, 0.967, -1.325, 1.589},
     {19.80, 43, 19.921, 0.279, 0.468, 1.133, -0.402, 1.446},
     {24.75, 48, 24.887, 0.497, 0.452, 1.368, -0.202, 1.564},
     {29.70, 36, 29.986, 0.335, 0.177, 0.499, -0.479, 0.965},
     {34.65, 36, 34.850, 0.530, 0.249, 0.508, 0.032, 1.249}}};

struct MeanSd {
  int count = 0;
  double mean = 0.0, sd = 0.0;
};

MeanSd Stats(const std::vector<double>& values) {
  MeanSd s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  for (const double v : values) s.mean += v / static_cast<double>(values.size());
  if (values.size() < 2) return s;
  double sum = 0.0;
  for (const double v : values) sum += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(sum / static_cast<double>(values.size() - 1));
  return s;
}

nlohmann::json Json(const MeanSd& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"sd", s.sd}};
}

// Everything measured for one radius with one method.
struct RadiusAccumulator {
  int printed = 0;  // disks on the sheets of this radius
  std::vector<double> distances_mm, radii_mm, xz_deg, yz_deg;
  std::vector<double> centre_error_pct, radius_error_pct, normal_error_deg;
};

constexpr std::array<const char*, 2> kMethods = {"thesis", "closed-form"};

void Run(const CircleSheetsCommandOptions& options) {
  scenes::CircleSheetOptions sheet_options;
  sheet_options.samples_per_pixel = options.samples_per_pixel;
  const std::vector<scenes::CircleSheetFrame> frames = scenes::CircleSheetFrames(sheet_options);
  std::vector<int> ids;
  for (size_t k = 0; k < frames.size(); ++k) ids.push_back(static_cast<int>(k));
  ids = SelectFrames(ids, options.frames, "the circle-sheet placements");
  const std::filesystem::path out(options.out_dir);
  if (!options.out_dir.empty()) std::filesystem::create_directories(out);

  const recog::PrimitiveOptions primitive_options =
      recog::RenderedImagePrimitiveOptions(recog::EdgeMethod::kThesis);
  const size_t radii = sheet_options.radii_mm.size();
  std::array<std::vector<RadiusAccumulator>, kMethods.size()> total;
  for (auto& per_method : total) per_method.resize(radii);
  double render_s = 0.0, recognise_s = 0.0;
  for (const int k : ids) {
    const scenes::CircleSheetFrame& frame = frames[k];
    const scenes::Scene& scene = frame.scene;
    if (!options.out_dir.empty()) {
      cad::WriteFileAtomically(out / fmt::format("scene_{:03}.json", k),
                               scenes::SceneToJson(scene));
    }
    auto start = std::chrono::steady_clock::now();
    const sim::StereoRadiance radiance = sim::RenderStereoRadiance(scene, scenes::ResolvedScene{});
    const scenes::GrayImage left_gray = sim::NoisyGrayImage(radiance, radiance.left, 0, 0);
    const scenes::GrayImage right_gray = sim::NoisyGrayImage(radiance, radiance.right, 1, 0);
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    start = std::chrono::steady_clock::now();
    const auto as_mat = [](const scenes::GrayImage& image) {
      return cv::Mat(
          image.height_px, image.width_px, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
    };
    const recog::ImagePrimitives left =
        recog::DetectPrimitives(primitive_options, as_mat(left_gray));
    const recog::ImagePrimitives right =
        recog::DetectPrimitives(primitive_options, as_mat(right_gray));
    spdlog::debug("placement {}: {} + {} ellipses", k, left.ellipses.size(), right.ellipses.size());
    const recog::StereoCameras cameras = recog::StereoCamerasFromRig(scene.rig);
    const Eigen::Isometry3d world_from_left = scene.rig.left.world_from_cam;
    const std::vector<cad::Circle3d> truth = sim::PrintedCirclesInWorld(scene.printed_sheets[0]);
    for (size_t m = 0; m < kMethods.size(); ++m) {
      recog::StereoOptions stereo = recog::PalletStereoOptions(scene.rig);
      stereo.circles.method =
          m == 0 ? recog::CircleStereoMethod::kThesis : recog::CircleStereoMethod::kClosedForm;
      const recog::ObservedWireframe wireframe =
          recog::ReconstructWireframe(stereo, cameras, left, right);
      std::vector<cad::Circle3d> measured;
      for (const recog::ObservedCircle& c : wireframe.circles) {
        cad::Circle3d world = c.circle;
        world.centre_mm = world_from_left * c.circle.centre_mm;
        world.normal = (world_from_left.linear() * c.circle.normal).normalized();
        if (world.normal.z() < 0.0) world.normal = -world.normal;  // the sign has no meaning
        measured.push_back(world);
      }
      RadiusAccumulator& acc = total[m][frame.radius_index];
      acc.printed += static_cast<int>(truth.size());
      std::map<int, cad::Circle3d> found;
      for (const RenderedCircle& c : AssociateCircles(0, truth, measured)) {
        found[c.truth] = c.circle;
        const cad::Circle3d& t = truth[c.truth];
        acc.radii_mm.push_back(c.circle.radius_mm);
        acc.xz_deg.push_back(std::atan2(c.circle.normal.x(), c.circle.normal.z()) * 180 / M_PI);
        acc.yz_deg.push_back(std::atan2(c.circle.normal.y(), c.circle.normal.z()) * 180 / M_PI);
        acc.centre_error_pct.push_back(100.0 * (c.circle.centre_mm - t.centre_mm).norm() /
                                       t.radius_mm);
        acc.radius_error_pct.push_back(100.0 * std::abs(c.circle.radius_mm - t.radius_mm) /
                                       t.radius_mm);
        acc.normal_error_deg.push_back(
            std::acos(std::min(1.0, std::abs(c.circle.normal.dot(t.normal)))) * 180 / M_PI);
        spdlog::debug(
            "placement {} ({}): disk {} (r {} mm): centre {:.2f} % r, radius {:.2f} %, "
            "normal {:.2f} deg",
            k,
            kMethods[m],
            c.truth,
            t.radius_mm,
            acc.centre_error_pct.back(),
            acc.radius_error_pct.back(),
            acc.normal_error_deg.back());
      }
      // Distances between grid neighbours that were both found (Table 4-2).
      for (int row = 0; row < frame.rows; ++row) {
        for (int column = 0; column < frame.columns; ++column) {
          const int here = row * frame.columns + column;
          for (const int next : {column + 1 < frame.columns ? here + 1 : -1,
                                 row + 1 < frame.rows ? here + frame.columns : -1}) {
            if (next < 0 || !found.count(here) || !found.count(next)) continue;
            acc.distances_mm.push_back((found[here].centre_mm - found[next].centre_mm).norm());
          }
        }
      }
      spdlog::debug(
          "placement {} ({}): {} of {} disks found", k, kMethods[m], found.size(), truth.size());
    }
    recognise_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  std::cout << fmt::format(
      "palletlab circle-sheets: {} sheet placements (thesis §4.5.7), {} spp, {:.1f} s rendering "
      "and {:.2f} s 2-D + stereo per placement\n",
      ids.size(),
      options.samples_per_pixel,
      render_s / static_cast<double>(std::max<size_t>(1, ids.size())),
      recognise_s / static_cast<double>(std::max<size_t>(1, ids.size())));
  nlohmann::json methods_json = nlohmann::json::object();
  for (size_t m = 0; m < kMethods.size(); ++m) {
    std::cout << fmt::format("\n  circles by the {} method\n", kMethods[m]);
    std::cout << "  Table 4-2, distances between adjacent circles, mm (ours | thesis):\n";
    std::cout << fmt::format("    {:>7} {:>5} {:>8} {:>6} {:>6} | {:>5} {:>8} {:>6} {:>6}\n",
                             "true",
                             "n",
                             "mean",
                             "s.d.",
                             "cv %",
                             "n",
                             "mean",
                             "s.d.",
                             "cv %");
    nlohmann::json rows = nlohmann::json::array();
    for (size_t i = 0; i < radii; ++i) {
      const RadiusAccumulator& acc = total[m][i];
      if (acc.printed == 0) continue;
      const MeanSd d = Stats(acc.distances_mm);
      const double pitch = sheet_options.pitches_mm[i];
      const ThesisDistanceRow& th = kThesisTable42[std::min(i, kThesisTable42.size() - 1)];
      std::cout << fmt::format(
          "    {:>7.1f} {:>5} {:>8.2f} {:>6.2f} {:>6.2f} | {:>5} {:>8.2f} {:>6.2f} {:>6.2f}\n",
          pitch,
          d.count,
          d.mean,
          d.sd,
          d.mean > 0 ? 100 * d.sd / d.mean : 0.0,
          th.count,
          10 * th.mean_cm,
          10 * th.sd_cm,
          th.cv_pct);
      rows.push_back({{"true_mm", pitch}, {"measured_mm", Json(d)}});
    }
    std::cout << "  Table 4-3, radii (mm) and the normal's angles with z in the x-z and y-z "
                 "planes (deg), mean and s.d. (ours | thesis):\n";
    std::cout << fmt::format(
        "    {:>6} {:>9} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} | {:>3} {:>7} {:>6} {:>6} {:>6} "
        "{:>6} {:>6}\n",
        "true",
        "n/printed",
        "radius",
        "s.d.",
        "x-z",
        "s.d.",
        "y-z",
        "s.d.",
        "n",
        "radius",
        "s.d.",
        "x-z",
        "s.d.",
        "y-z",
        "s.d.");
    nlohmann::json radius_rows = nlohmann::json::array();
    std::vector<double> all_centre, all_radius, all_normal;
    for (size_t i = 0; i < radii; ++i) {
      const RadiusAccumulator& acc = total[m][i];
      if (acc.printed == 0) continue;
      const MeanSd r = Stats(acc.radii_mm), xz = Stats(acc.xz_deg), yz = Stats(acc.yz_deg);
      const ThesisRadiusRow& th = kThesisTable43[std::min(i, kThesisTable43.size() - 1)];
      std::cout << fmt::format(
          "    {:>6.2f} {:>9} {:>7.3f} {:>6.3f} {:>6.2f} {:>6.2f} {:>6.2f} {:>6.2f} | {:>3} "
          "{:>7.3f} {:>6.3f} {:>6.2f} {:>6.2f} {:>6.2f} {:>6.2f}\n",
          sheet_options.radii_mm[i],
          fmt::format("{}/{}", r.count, acc.printed),
          r.mean,
          r.sd,
          xz.mean,
          xz.sd,
          yz.mean,
          yz.sd,
          th.count,
          th.mean_mm,
          th.sd_mm,
          th.xz_deg,
          th.xz_sd_deg,
          th.yz_deg,
          th.yz_sd_deg);
      radius_rows.push_back({{"true_mm", sheet_options.radii_mm[i]},
                             {"printed", acc.printed},
                             {"radius_mm", Json(r)},
                             {"xz_angle_deg", Json(xz)},
                             {"yz_angle_deg", Json(yz)},
                             {"centre_error_pct", Json(Stats(acc.centre_error_pct))},
                             {"radius_error_pct", Json(Stats(acc.radius_error_pct))},
                             {"normal_error_deg", Json(Stats(acc.normal_error_deg))}});
      all_centre.insert(all_centre.end(), acc.centre_error_pct.begin(), acc.centre_error_pct.end());
      all_radius.insert(all_radius.end(), acc.radius_error_pct.begin(), acc.radius_error_pct.end());
      all_normal.insert(all_normal.end(), acc.normal_error_deg.begin(), acc.normal_error_deg.end());
    }
    std::cout << "  errors against the printed disks, mean and s.d. over the circles:\n";
    std::cout << fmt::format(
        "    {:>6} {:>14} {:>14} {:>14}\n", "true", "centre % r", "radius %", "normal deg");
    for (size_t i = 0; i < radii; ++i) {
      const RadiusAccumulator& acc = total[m][i];
      if (acc.printed == 0) continue;
      const MeanSd c = Stats(acc.centre_error_pct), r = Stats(acc.radius_error_pct),
                   n = Stats(acc.normal_error_deg);
      std::cout << fmt::format(
          "    {:>6.2f} {:>7.2f} ± {:<4.2f} {:>7.2f} ± {:<4.2f} {:>7.2f} ± "
          "{:<4.2f}\n",
          sheet_options.radii_mm[i],
          c.mean,
          c.sd,
          r.mean,
          r.sd,
          n.mean,
          n.sd);
    }
    const MeanSd c = Stats(all_centre), r = Stats(all_radius), n = Stats(all_normal);
    std::cout << fmt::format(
        "    {:>6} {:>7.2f} ± {:<4.2f} {:>7.2f} ± {:<4.2f} {:>7.2f} ± {:<4.2f}   (thesis: centre "
        "s.d. ≈ 1 % of r, radius s.d. ≈ 1.7 %, angles s.d. ≈ 1°)\n",
        "all",
        c.mean,
        c.sd,
        r.mean,
        r.sd,
        n.mean,
        n.sd);
    methods_json[kMethods[m]] = {{"table_4_2", rows},
                                 {"table_4_3", radius_rows},
                                 {"centre_error_pct", Json(c)},
                                 {"radius_error_pct", Json(r)},
                                 {"normal_error_deg", Json(n)}};
  }
  if (!options.out_dir.empty()) {
    const nlohmann::json summary = {{"placements", ids.size()},
                                    {"samples_per_pixel", options.samples_per_pixel},
                                    {"methods", methods_json}};
    cad::WriteFileAtomically(out / "circle_sheets_summary.json", summary.dump(2) + "\n");
    std::cout << "  wrote the scenes and circle_sheets_summary.json to "
              << std::filesystem::absolute(out).string() << "\n";
  }
}

}  // namespace

Command AddCircleSheetsCommand(CLI::App& parent) {
  auto options = std::make_shared<CircleSheetsCommandOptions>();
  CLI::App* app = parent.add_subcommand(
      "circle-sheets",
      "The printed-circle experiment (thesis §4.5.7, Tables 4-2, 4-3): sheets of printed disks on "
      "the pallet, rendered and reconstructed by ellipse stereo (thesis and closed-form), scored "
      "against the printed truth beside the thesis's figures");
  app->add_option("--out", options->out_dir, "Folder for the scenes and the summary JSON");
  app->add_option("--frames", options->frames, "Only placements a to b − 1, as a:b");
  app->add_option("--spp", options->samples_per_pixel, "Samples per pixel")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  return {app, [options] { Run(*options); }};
}

}  // namespace palletlab::tools
