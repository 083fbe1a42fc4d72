// Poses of parts resting on the table (not in the thesis). Stereo lines carry most of their error
// in depth, and on the thesis protocol nearly all of the matcher's rotation error is a tilt out of
// the table plane (median 1.2° rotation, of which yaw about the table normal is a small part). A
// part lying in one of its stable positions (cad/stable_poses.h) has only three free parameters:
// the yaw about the table normal and the position on the table. This file finds the stable pose a
// refined hypothesis is close to and fits those three parameters to its matched point pairs.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <ostream>
#include <vector>

#include "cad/stable_poses.h"
#include "cad/wireframe_model.h"

namespace palletlab::recog {

// The table (pallet top) in the left camera frame, unit normal pointing up; the same alias as in
// recog/hypothesis_testing.h, repeated so that matcher_options.h can include this header.
using TablePlane = Eigen::Hyperplane<double, 3>;

struct TableSnapOptions {
  // A pose is snapped only when the table normal, in the part frame, is within this angle of a
  // stable pose's up direction (its resting face's inward normal), radians. 0 switches the snap
  // off. Default 0.07 (4°): a few times the median tilt error, well below the 10°–45° between
  // neighbouring stable faces of the catalogue parts (a tessellated mantle's facets are closer,
  // but those are one stable position up to the symmetry).
  double max_tilt_rad = 0.07;
  // ... and when the resting face is this close to the table plane, mm. Default 3.
  double max_height_mm = 3.0;
  // The snapped pose is kept only when its weighted RMS point-pair residual exceeds the free
  // pose's by at most this, mm (a part leaning on another fits the table worse). Default 0.5.
  double max_rms_increase_mm = 0.5;
  // ... and when its re-test keeps at least this fraction of the free pose's support: putting a
  // part on the table moves it by a fraction of a millimetre, which loses no matched feature
  // unless the part was not lying there. Default 0.9: it rejects, for instance, the resting pose
  // of a lying pin seen on one limb whose free pose is 2–5 mm off radially (150 of its 286 mm
  // kept).
  double min_resting_support_fraction = 0.9;

  void Check() const;  // throws std::invalid_argument naming the field
};

struct TableSnapResult {
  Eigen::Isometry3d cam_from_part = Eigen::Isometry3d::Identity();  // left camera frame, mm
  int stable_pose = -1;          // index into the stable poses given
  double rms_residual_mm = 0.0;  // weighted RMS of the point pairs at the snapped pose
};

// A stable pose a hypothesis is near.
struct StablePoseMatch {
  int stable_pose = -1;  // index into the stable poses given
  // A rotation of the part about its continuous symmetry axis (identity without one), part
  // frame: cam_from_part * part_from_turned shows the same part, turned so that the table normal
  // is nearest the stable pose's up direction (a tessellated mantle's facets are 360° / n apart
  // about the axis, and a hypothesis of a solid of revolution has any turn about it).
  Eigen::Isometry3d part_from_turned = Eigen::Isometry3d::Identity();
};

// The stable pose whose up direction is nearest to the table normal seen in the part frame of
// `cam_from_part` (left camera frame, mm), when within options.max_tilt_rad and its resting face
// within options.max_height_mm of the table; nothing otherwise. `symmetry`, when given, is the
// part's continuous symmetry (part frame): the tilt is then measured after the best turn about
// its axis.
std::optional<StablePoseMatch> NearestStablePose(
    const TableSnapOptions& options,
    const std::vector<cad::StablePose>& poses,
    const TablePlane& table_in_cam,
    const Eigen::Isometry3d& cam_from_part,
    const std::optional<cad::ContinuousSymmetry>& symmetry = std::nullopt);

// The pose that rests the part on the table in `pose` (its resting face on the plane) and
// minimises Σ w_i |observed_i − T model_i|² over the yaw about the table normal and the
// position on the table (a weighted 2-D Procrustes fit of the pairs' components in the table
// plane), started from nothing: the fit is closed-form. `model_mm` in the part frame,
// `observed_mm` in the left camera frame; `weights` empty (all 1) or one per pair, >= 0.
// Nothing when fewer than two pairs have weight or their model points coincide in the plane.
// Throws std::invalid_argument when the sizes disagree.
std::optional<TableSnapResult> FitOnTable(const cad::StablePose& pose,
                                          const TablePlane& table_in_cam,
                                          const std::vector<Eigen::Vector3d>& model_mm,
                                          const std::vector<Eigen::Vector3d>& observed_mm,
                                          const std::vector<double>& weights);

// Weighted RMS of |observed_i − cam_from_part model_i|, mm (0 for no weight).
double WeightedRmsResidual(const Eigen::Isometry3d& cam_from_part,
                           const std::vector<Eigen::Vector3d>& model_mm,
                           const std::vector<Eigen::Vector3d>& observed_mm,
                           const std::vector<double>& weights);

std::ostream& operator<<(std::ostream& os, const TableSnapOptions& options);
std::ostream& operator<<(std::ostream& os, const TableSnapResult& result);
std::ostream& operator<<(std::ostream& os, const StablePoseMatch& match);

}  // namespace palletlab::recog
