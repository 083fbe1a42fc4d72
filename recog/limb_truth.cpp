#include "recog/limb_truth.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

namespace palletlab::recog {
namespace {

// The depth (z, mm) where the viewing ray through the undistorted normalised point `normalised`
// first meets the mantle of `cylinder` (camera frame) within its length; nothing when it misses.
std::optional<double> MantleDepth(const ModelCylinder& cylinder,
                                  const Eigen::Vector2d& normalised) {
  const Eigen::Vector3d ray(normalised.x(), normalised.y(), 1.0);  // z = 1: the parameter is z
  const Eigen::Vector3d ray_across = ray - ray.dot(cylinder.axis) * cylinder.axis;
  const Eigen::Vector3d start_across =
      cylinder.start_mm - cylinder.start_mm.dot(cylinder.axis) * cylinder.axis;
  // |s·ray⊥ − start⊥|² = R².
  const double a = ray_across.squaredNorm();
  const double b = -2.0 * ray_across.dot(start_across);
  const double c = start_across.squaredNorm() - cylinder.radius_mm * cylinder.radius_mm;
  const double discriminant = b * b - 4.0 * a * c;
  if (!(a > 0.0) || discriminant < 0.0) return std::nullopt;
  const double root = std::sqrt(discriminant);
  for (const double s : {(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)}) {
    if (s <= 0.0) continue;
    const double axial = (s * ray - cylinder.start_mm).dot(cylinder.axis);
    if (axial < 0.0 || axial > cylinder.length_mm) return std::nullopt;  // the nearer hit decides
    return s;
  }
  return std::nullopt;
}

void CheckSize(const scenes::PinholeCamera& camera,
               int width,
               int height,
               const std::string& what) {
  if (width != camera.width_px || height != camera.height_px) {
    throw std::invalid_argument("ComputeViewLimbs: " + what + " is " + std::to_string(width) +
                                " x " + std::to_string(height) + " px, the camera's image " +
                                std::to_string(camera.width_px) + " x " +
                                std::to_string(camera.height_px));
  }
}

void CheckView(const scenes::PinholeCamera& camera, const scenes::ViewTruth& view) {
  if (view.depth.pixels.empty()) {
    throw std::invalid_argument("ComputeViewLimbs: the view has no depth image");
  }
  CheckSize(camera, view.depth.width_px, view.depth.height_px, "the depth image");
  if (view.masks_visib.size() != view.gt.size()) {
    throw std::invalid_argument("ComputeViewLimbs: the view has " +
                                std::to_string(view.masks_visib.size()) + " visible masks for " +
                                std::to_string(view.gt.size()) + " instances");
  }
  for (size_t i = 0; i < view.masks_visib.size(); ++i) {
    CheckSize(camera,
              view.masks_visib[i].width_px,
              view.masks_visib[i].height_px,
              "visible mask " + std::to_string(i));
  }
}

// Whether the limb point `point` (camera frame, on the cylinder's silhouette) shows in the view
// (see the header): the pixel centre nearest `inset_px` inside its image `pixel` along the unit
// image direction `inwards` shows the instance, at the cylinder's depth.
bool SampleVisible(const LimbTruthOptions& options,
                   const scenes::PinholeCamera& camera,
                   const scenes::ViewTruth& view,
                   int instance,
                   const ModelCylinder& cylinder,
                   const Eigen::Vector2d& pixel,
                   const Eigen::Vector2d& inwards) {
  const Eigen::Vector2d inside = pixel + options.inset_px * inwards;
  const long x = std::lround(inside.x());
  const long y = std::lround(inside.y());
  if (x < 0 || y < 0 || x >= camera.width_px || y >= camera.height_px) return false;
  const int xi = static_cast<int>(x);
  const int yi = static_cast<int>(y);
  if (view.masks_visib[instance].At(xi, yi) == 0) return false;
  const std::uint16_t stored = view.depth.At(xi, yi);
  if (stored == 0) return false;
  const auto normalised =
      scenes::Undistort(camera, Eigen::Vector2d(static_cast<double>(x), static_cast<double>(y)));
  if (!normalised) return false;
  const std::optional<double> depth_mm = MantleDepth(cylinder, *normalised);
  return depth_mm &&
         std::abs(*depth_mm - stored * view.camera.depth_scale) <= options.max_depth_error_mm;
}

// The limb start → end (camera frame, mm) of `cylinder` (camera frame) with its visible pieces.
ProjectedLimb VisiblePieces(const LimbTruthOptions& options,
                            const scenes::PinholeCamera& camera,
                            const scenes::ViewTruth& view,
                            int instance,
                            const ModelCylinder& cylinder,
                            const Eigen::Vector3d& start,
                            const Eigen::Vector3d& end) {
  ProjectedLimb limb;
  std::vector<Eigen::Vector4d>& pieces = limb.segments_px;
  const auto start_px = scenes::ProjectInCam(camera, start);
  const auto end_px = scenes::ProjectInCam(camera, end);
  if (!start_px || !end_px) return limb;  // reaches behind the camera: not in a usable view
  const double length_px = (*end_px - *start_px).norm();
  limb.length_px = length_px;
  if (!(length_px > 0.0)) return limb;
  const int samples =
      1 + std::max(1, static_cast<int>(std::ceil(length_px / options.sample_spacing_px)));
  const Eigen::Vector2d along = (*end_px - *start_px) / length_px;
  std::optional<Eigen::Vector2d> run_start, run_end;
  const auto close_run = [&] {
    if (run_start && (*run_end - *run_start).norm() > 0.0) {
      pieces.emplace_back(run_start->x(), run_start->y(), run_end->x(), run_end->y());
    }
    run_start.reset();
    run_end.reset();
  };
  for (int k = 0; k < samples; ++k) {
    const double f = static_cast<double>(k) / (samples - 1);
    const Eigen::Vector3d point = start + f * (end - start);
    const auto pixel = scenes::ProjectInCam(camera, point);
    // Inwards: towards the image of the axis point level with the sample, across the limb.
    const Eigen::Vector3d foot =
        cylinder.start_mm + (point - cylinder.start_mm).dot(cylinder.axis) * cylinder.axis;
    const auto foot_px = scenes::ProjectInCam(camera, foot);
    bool visible = false;
    if (pixel && foot_px) {
      Eigen::Vector2d inwards = *foot_px - *pixel;
      inwards -= inwards.dot(along) * along;
      if (inwards.norm() > 1e-9) {
        visible =
            SampleVisible(options, camera, view, instance, cylinder, *pixel, inwards.normalized());
      }
    }
    if (visible) {
      if (!run_start) run_start = *pixel;
      run_end = *pixel;
    } else {
      close_run();
    }
  }
  close_run();
  return limb;
}

}  // namespace

void LimbTruthOptions::Check() const {
  if (!(sample_spacing_px > 0.0)) {
    throw std::invalid_argument("LimbTruthOptions: sample_spacing_px must be > 0");
  }
  if (!(inset_px > 0.0)) throw std::invalid_argument("LimbTruthOptions: inset_px must be > 0");
  if (!(max_depth_error_mm > 0.0)) {
    throw std::invalid_argument("LimbTruthOptions: max_depth_error_mm must be > 0");
  }
}

ViewLimbs ComputeViewLimbs(const LimbTruthOptions& options,
                           const std::vector<MatcherModel>& models,
                           const scenes::PinholeCamera& camera,
                           const scenes::ViewTruth& view) {
  options.Check();
  if (view.gt.empty()) return {};  // nothing to see, and a view without truth may lack depth
  CheckView(camera, view);
  std::map<int, const MatcherModel*> model_of;
  for (const MatcherModel& model : models) model_of[model.obj_id] = &model;
  ViewLimbs limbs(view.gt.size());
  for (size_t i = 0; i < view.gt.size(); ++i) {
    const scenes::GtPose& gt = view.gt[i];
    const auto found = model_of.find(gt.obj_id);
    if (found == model_of.end()) {
      throw std::invalid_argument("ComputeViewLimbs: instance " + std::to_string(i) +
                                  " has obj_id " + std::to_string(gt.obj_id) +
                                  ", for which there is no model");
    }
    const MatcherModel& model = *found->second;
    const Eigen::Vector3d camera_in_part = -gt.cam_R_m2c.transpose() * gt.cam_t_m2c_mm;
    for (size_t c = 0; c < model.cylinders.size(); ++c) {
      const ModelCylinder& part_cylinder = model.cylinders[c];
      const auto lines = CylinderLimbs(part_cylinder, camera_in_part);
      if (!lines) continue;
      const ModelCylinder cylinder{gt.cam_R_m2c * part_cylinder.start_mm + gt.cam_t_m2c_mm,
                                   gt.cam_R_m2c * part_cylinder.axis,
                                   part_cylinder.length_mm,
                                   part_cylinder.radius_mm};  // in the camera frame
      for (int side = 0; side < 2; ++side) {
        const ModelLine& line = (*lines)[side];
        ProjectedLimb limb = VisiblePieces(options,
                                           camera,
                                           view,
                                           static_cast<int>(i),
                                           cylinder,
                                           gt.cam_R_m2c * line.start_mm + gt.cam_t_m2c_mm,
                                           gt.cam_R_m2c * line.end_mm + gt.cam_t_m2c_mm);
        limb.cylinder = static_cast<int>(c);
        limb.side = side;
        if (!limb.segments_px.empty()) limbs[i].push_back(std::move(limb));
      }
    }
  }
  return limbs;
}

double ProjectedLimb::VisibleFraction() const {
  if (!(length_px > 0.0)) return 0.0;
  double visible_px = 0.0;
  for (const Eigen::Vector4d& s : segments_px) visible_px += (s.tail<2>() - s.head<2>()).norm();
  return std::min(1.0, visible_px / length_px);
}

std::ostream& operator<<(std::ostream& os, const ProjectedLimb& limb) {
  os << "ProjectedLimb{cylinder " << limb.cylinder << ", side " << limb.side << ", "
     << limb.segments_px.size() << " pieces:";
  for (const Eigen::Vector4d& s : limb.segments_px) {
    os << " (" << s[0] << ", " << s[1] << ") -> (" << s[2] << ", " << s[3] << ")";
  }
  return os << "}";
}

}  // namespace palletlab::recog
