// Views of one cylinder drawn in closed form, for the tests of the limb truth: a camera looking
// along +z from (centre_x_mm, 0, 0) of the cylinder's frame, the cylinder's axis along x or y
// through (0, 0, distance_mm). Depth and visible mask come from the ray's first hit of the mantle,
// solved for this axis-parallel case alone (not by the code under test).
#pragma once

#include <cmath>
#include <cstdint>

#include "recog/matcher_model.h"
#include "scenes/dataset_layout.h"
#include "scenes/image_png.h"
#include "scenes/pinhole_camera.h"

namespace palletlab::recog::testing {

struct CylinderScene {
  double focal_px = 500.0;
  double distance_mm = 400.0;  // of the axis from the camera plane
  double radius_mm = 20.0;
  double length_mm = 200.0;
  bool axis_along_y = false;  // else along x
  int size_px = 512;
  int obj_id = 3;

  scenes::PinholeCamera Camera() const {
    scenes::PinholeCamera camera;
    camera.width_px = camera.height_px = size_px;
    const double centre = 0.5 * (size_px - 1);
    camera.intrinsics = {focal_px, focal_px, centre, centre};
    return camera;
  }

  Eigen::Vector3d Axis() const {
    return axis_along_y ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  }

  // A model of the cylinder alone, centred on the part origin.
  MatcherModel Model() const {
    MatcherModel model;
    model.name = "cylinder";
    model.obj_id = obj_id;
    model.cylinders.push_back({-0.5 * length_mm * Axis(), Axis(), length_mm, radius_mm});
    return model;
  }

  // The view from a camera centred at (centre_x_mm, 0, 0), parallel to the cylinder's frame.
  scenes::ViewTruth View(double centre_x_mm = 0.0) const {
    scenes::ViewTruth view;
    view.camera.depth_scale = 0.1;
    view.gt.push_back(
        {obj_id, Eigen::Matrix3d::Identity(), Eigen::Vector3d(-centre_x_mm, 0, distance_mm)});
    view.depth = scenes::MakeImage<std::uint16_t>(size_px, size_px);
    view.masks_visib.push_back(scenes::MakeImage<std::uint8_t>(size_px, size_px));
    const double centre = 0.5 * (size_px - 1);
    for (int v = 0; v < size_px; ++v) {
      for (int u = 0; u < size_px; ++u) {
        // The ray c + s (x, y, 1) in the cylinder's frame, c = (centre_x, 0, 0); across the axis
        // the mantle is (p − D)² + q² = R² with p = z and q the coordinate across it.
        const double x = (u - centre) / focal_px, y = (v - centre) / focal_px;
        const double q0 = axis_along_y ? centre_x_mm : 0.0;  // q at s = 0
        const double dq = axis_along_y ? x : y;              // dq/ds
        const double a = dq * dq + 1.0;
        const double b = 2.0 * (q0 * dq - distance_mm);
        const double c = q0 * q0 + distance_mm * distance_mm - radius_mm * radius_mm;
        const double discriminant = b * b - 4.0 * a * c;
        if (discriminant < 0) continue;
        const double s = (-b - std::sqrt(discriminant)) / (2.0 * a);
        const double along = axis_along_y ? s * y : centre_x_mm + s * x;
        if (std::abs(along) > 0.5 * length_mm) continue;
        view.depth.At(u, v) = static_cast<std::uint16_t>(std::lround(s / view.camera.depth_scale));
        view.masks_visib[0].At(u, v) = 255;
      }
    }
    return view;
  }
};

}  // namespace palletlab::recog::testing
