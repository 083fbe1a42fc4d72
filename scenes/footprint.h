// Footprints of parts resting on the pallet, for placing several parts without collisions (thesis
// §3.4: parts on a pallet; §6.2: stable positions): the convex hull of a part's vertices projected
// onto the pallet plane. Two parts whose footprints are disjoint cannot intersect, so footprint
// separation is a conservative stand-in for a triangle-level collision test. Also a per-part
// cache of the stable poses (cad/stable_poses.h), which are deterministic.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <string>
#include <vector>

#include "cad/part.h"
#include "cad/stable_poses.h"
#include "cad/wireframe_model.h"

namespace palletlab::scenes {

// A convex polygon in the pallet plane (world x, y), corners counter-clockwise, mm.
struct Footprint {
  std::vector<Eigen::Vector2d> corners_mm;
};

// A catalogue part at rest: its material class, all its stable poses (min_probability 0, most
// likely first — the indexing of PlacedPart::stable_pose), the footprint of each pose in the
// rest frame (yaw 0, centre of mass above the origin), and the poses grouped into stable
// positions.
struct PartRestShapes {
  std::string name;
  cad::MaterialClass material = cad::MaterialClass::kSteel;
  std::vector<cad::StablePose> poses;
  std::vector<Footprint> footprints_in_rest;
  std::vector<double> heights_mm;  // top of the part above the pallet per pose, mm
  // Most likely first (ties: lowest first pose); a position's first pose is its representative.
  std::vector<cad::StablePosition> positions;
};

// The rest shapes of catalogue part `name`, built once per process (thread-safe) from
// cad::FindCataloguePart with default CatalogueOptions. Throws std::invalid_argument naming the
// part and the catalogue names when `name` is not a catalogue part.
const PartRestShapes& CataloguePartRestShapes(const std::string& name);

// Convex hull of `points_mm` (cv::convexHull), counter-clockwise.
Footprint ConvexFootprint(const std::vector<Eigen::Vector2d>& points_mm);

// `footprint_in_rest` turned by `yaw_rad` about the origin and moved to `xy_mm` (the
// transformation of scenes/placement.h WorldFromPartOnPallet, restricted to the plane).
Footprint PlaceFootprint(const Footprint& footprint_in_rest,
                         double yaw_rad,
                         const Eigen::Vector2d& xy_mm);

// Euclidean distance between two convex footprints when they are disjoint (> 0), 0 when they
// touch, and minus the penetration depth along the best separating axis when they overlap, mm.
double FootprintSeparation(const Footprint& a, const Footprint& b);

// True when every corner of `footprint` lies inside the axis-aligned rectangle of half-size
// `half_size_mm` centred at `centre_mm`, at least `margin_mm` from its border.
bool FootprintInsideRectangle(const Footprint& footprint,
                              const Eigen::Vector2d& centre_mm,
                              const Eigen::Vector2d& half_size_mm,
                              double margin_mm);

std::ostream& operator<<(std::ostream& os, const Footprint& footprint);

}  // namespace palletlab::scenes
