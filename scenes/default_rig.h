// The default stereo rig, after the thesis's prototype (thesis §4.2.1, §4.5.7, §6.2): two 512 × 512
// grey cameras, each 650 mm from the pallet centre, 120 mm apart, converging on the centre, without
// lens distortion. The focal length is chosen so the region where parts lie fills both images.
#pragma once

#include <ostream>

#include "scenes/stereo_rig.h"

namespace palletlab::scenes {

struct DefaultRigOptions {
  double distance_mm = 650.0;  // each camera centre to the pallet centre (thesis §4.5.7: 65 cm)
  double baseline_mm = 120.0;  // between the camera centres (thesis §4.5.7: 12 cm)
  // Angle of the optical axes from the downward vertical, tilting towards world +y: the cameras
  // stand on the −y side and look down and forward. The thesis gives no angle ("overlooking the
  // scene", §4.2.1; its images in Fig. 6-1 show tops and sides of the parts). 30° shows the top
  // faces and one set of side faces of prismatic parts — the edges of both are what the wireframe
  // matcher uses — while foreshortening the pallet only by cos 30° = 0.87, so the region still
  // fills the image at a long focal length (depth resolution) and light from overhead tubes is
  // not mirrored straight into the lenses as it would be looking straight down.
  double tilt_deg = 30.0;
  int width_px = 512;  // image size, pixels (thesis §4.2.1)
  int height_px = 512;
  double region_mm = 250.0;  // side of the square on z = 0, centred on the origin, where parts lie
  double margin_px = 8.0;    // the region's corners stay this far inside both images

  // Throws std::invalid_argument naming the field: non-positive distances or sizes, a baseline of
  // at least twice the distance, a tilt outside [0°, 80°], or a margin that leaves no image.
  void Check() const;
};

// The rig described by `options`. Both cameras have square pixels (fx = fy), the principal point
// at the image centre ((W − 1)/2, (H − 1)/2), zero distortion, and optical axes through the world
// origin; each camera's image x axis is world +x made perpendicular to its optical axis, so image
// rows run roughly along the baseline. The focal length is the largest for which all four corners
// of the region lie at least margin_px inside both images (the near corners, on the cameras' side,
// are the tightest). With the defaults: fx = fy = 1141.2 px, i.e. 0.570 mm per pixel at the
// pallet centre across the line of sight, 0.658 mm per pixel along the pallet's y axis
// (foreshortened by the 30° tilt); the rig converges by 2 · asin(60/650) = 10.6°.
StereoRig DefaultRig(const DefaultRigOptions& options = {});

std::ostream& operator<<(std::ostream& os, const DefaultRigOptions& options);

}  // namespace palletlab::scenes
