// Ellipse-based stereo (thesis §4.5): 3-D circles from pairs of left and right image ellipses.
// The thesis method (§4.5.4, Table 4-1): the cone of the left ellipse (eq. 34) is crossed with
// the viewing rays of N points of the right ellipse; planes are sought in that point set with a
// sliding window of n points and thickness d; a circle is fitted in each plane and the best one
// under the error ε (eq. 35) kept. A closed-form alternative: each ellipse's cone gives two
// candidate circle planes (and centre directions) of its own; the candidates of the two views
// that agree fix the circle, the centre triangulated from the two centre rays. Constraints
// (§4.5.6): epipolar distance of the ellipse centres, similar major axes, region of interest.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <ostream>
#include <vector>

#include "recog/ellipse_fit.h"
#include "recog/observed_wireframe.h"
#include "recog/stereo_geometry.h"

namespace palletlab::recog {

enum class CircleStereoMethod { kThesis, kClosedForm };

struct CircleStereoOptions {
  CircleStereoMethod method = CircleStereoMethod::kThesis;
  int section_points = 100;         // N, points of the right ellipse (thesis §4.5.5: 100)
  int window_points = 5;            // n, sliding window for the plane search (N/20 = 5)
  double plane_thickness_mm = 4.0;  // d, points farther from a plane are not on it (4 mm)
  // ε, the largest accepted circle-fit error: the RMS of (d_i − r)/r over the points of the
  // circle (eq. 35, whose printed form is partly illegible; 0.15).
  double max_fit_error = 0.15;
  // A plane's circle must explain at least this fraction of the N section rays (after its
  // outlier trimming). Each ray of the right ellipse crosses the true circle once, so the true
  // plane keeps most of them; a slab of the other interpretation holds only a short, locally
  // planar arc, whose circle fit can have a smaller ε than the true one (6 of 213 printed disks
  // of the circle-sheet experiment, 17–28° off). The thesis ranks by ε alone; we rank by ε among
  // the planes with this coverage.
  double min_section_coverage = 0.5;
  // Epipolar constraint: the right ellipse's centre at most this far from the epipolar line of
  // the left ellipse's centre, pixels (the thesis gives no value; an ellipse's centre is not the
  // image of the circle's centre, which moves it off the line by up to a few pixels).
  double max_centre_epipolar_px = 8.0;
  // Similarity constraint: |a_l − a_r| / max(a_l, a_r) of the semi-major axes at most this
  // (the thesis gives no value).
  double max_major_axis_difference = 0.3;
  // Closed form: the two views' chosen plane normals may differ at most this, radians (0.1: 6°).
  double max_normal_disagreement_rad = 0.1;
  // Keep a circle only when each of its ellipses has no better circle (lower ε) with another
  // ellipse (the thesis keeps every pair).
  bool unique = true;

  void Check() const;  // throws std::invalid_argument naming the field
};

// One of the two circles a single view's cone admits (closed form), in that camera's frame: the
// circle's unit normal (pointing towards the camera), the unit direction of its centre, and the
// centre's distance per millimetre of radius (the scale a single view cannot know).
struct ConeCircle {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centre_direction = Eigen::Vector3d::UnitZ();
  double distance_per_radius = 0.0;
};

// The two circles of the cone of an ellipse seen by a camera with intrinsics K (undistorted
// pixels), from the eigen-decomposition of the cone matrix Kᵀ Q K. Nothing when the conic is no
// real ellipse.
std::optional<std::array<ConeCircle, 2>> CirclesOfCone(const scenes::Intrinsics& intrinsics,
                                                       const Ellipse2d& ellipse);

// The circle of one ellipse pair (undistorted pixels) by the chosen method, with the
// constraints of §4.5.6. Nothing when they do not match.
std::optional<ObservedCircle> ReconstructCirclePair(const CircleStereoOptions& options,
                                                    const RegionOfInterest& region,
                                                    const StereoCameras& cameras,
                                                    const Ellipse2d& left,
                                                    const Ellipse2d& right);

// Every left × right pair (Table 4-1), then uniqueness when asked; circles carry the indices of
// their ellipses.
std::vector<ObservedCircle> ReconstructCircles(const CircleStereoOptions& options,
                                               const RegionOfInterest& region,
                                               const StereoCameras& cameras,
                                               const std::vector<Ellipse2d>& left,
                                               const std::vector<Ellipse2d>& right);

std::ostream& operator<<(std::ostream& os, CircleStereoMethod method);
std::ostream& operator<<(std::ostream& os, const CircleStereoOptions& options);
std::ostream& operator<<(std::ostream& os, const ConeCircle& circle);

}  // namespace palletlab::recog
