// Stable resting poses of a rigid part on a horizontal plane (the pallet top, z = 0) with their
// quasi-static probabilities, so scenes can place parts the way they come to rest (thesis §6.2:
// each part in one to three stable positions; §5.7.2: the supporting surface). Computed from
// the convex hull (convex_hull.h) and the centre of mass at uniform density.
//
// Model (quasi-static, after Wiegley/Goldberg et al. "part pose statistics"): the part is
// released in a uniformly random orientation with no initial velocity and no bouncing; the
// "down" direction d (gravity in the part frame) picks the hull face that the ray from the
// centre of mass c along d leaves through, so face i is hit with probability Ω_i / 4π, Ω_i the
// solid angle of the face seen from c. A face is stable when the projection of c onto its plane
// lies inside it. An unstable face tips quasi-statically (steepest descent of the height of c):
// about the edge nearest to the projected c onto the neighbouring face, or about the nearest
// corner until another edge touches, then about that edge, until a stable face is reached. A
// stable face's probability is the total solid angle of all faces that end on it, / 4π.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>
#include <vector>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::cad {

struct StablePoseOptions {
  // Poses less likely than this are left out of the result (the rest keep their probabilities,
  // so the returned ones then sum to less than 1). In [0, 1].
  double min_probability = 0.0;
  // Hull tolerance: points this close to a face plane are on it, and coplanar triangles are
  // merged into one resting face; also the stability threshold (a face is stable when the
  // projected centre of mass lies more than this inside it), mm. Positive.
  double coplanar_tolerance_mm = 1e-6;
  // Upper bound on the tipping events followed from one unstable face before giving up with
  // std::runtime_error (the height of the centre of mass decreases at every event, so this is
  // only a guard against numerical failure). Positive.
  int max_tipping_steps = 10000;

  // Throws std::invalid_argument naming the field when a value is out of range.
  void Check() const;
};

struct StablePose {
  // Maps the part frame to the rest frame: resting face on z = 0 (outward normal along -z),
  // part above it, lowest point at z = 0, centre of mass above the origin (x = y = 0).
  Eigen::Isometry3d rest_from_part = Eigen::Isometry3d::Identity();
  // Quasi-static probability of coming to rest on this face, in (0, 1].
  double probability = 0.0;
  // Outward unit normal of the resting face, part frame.
  Eigen::Vector3d face_normal_in_part = Eigen::Vector3d::Zero();
  // Corners of the resting face (the support polygon), rest frame (z = 0), counter-clockwise
  // seen from above (+z).
  std::vector<Eigen::Vector3d> contact_polygon_mm;
  // Height of the centre of mass above the plane, mm.
  double com_height_mm = 0.0;
  // Distance from the projected centre of mass to the boundary of the support polygon, mm.
  double stability_margin_mm = 0.0;
  // Index of the resting face in ComputeConvexHull(mesh vertices).
  int hull_face_index = -1;
};

// Stable poses of the solid `mesh` bounds (closed, outward-wound, part frame, mm), sorted by
// probability, most likely first; before the min_probability cut the probabilities sum to 1.
// Every pose is checked with VerifyStablePose (std::runtime_error if one fails). Throws
// std::invalid_argument for a mesh without positive volume.
std::vector<StablePose> ComputeStablePoses(const StablePoseOptions& options,
                                           const TriangleMesh& mesh);

// Stable poses that the part's symmetry group maps onto each other (e.g. the faces of a
// tessellated cylinder's mantle, or the two ends of a pin): one stable position in the sense of
// thesis §6.2, where a pin has two (lying, standing) however finely it is tessellated.
struct StablePosition {
  std::vector<int> poses;    // indices into the poses grouped, ascending
  double probability = 0.0;  // sum over the poses
};

// Groups `poses` (as ComputeStablePoses returns them) into stable positions, most likely first
// (ties: lowest first pose; a position's first pose is its representative). Poses i and j are one
// position when some discrete symmetry g maps the resting-face normal n_i to n_j, or — for a part
// with a continuous symmetry about axis a — when g·n_i and n_j make the same angle with a (a
// rotation about a then maps one onto the other); in both cases the centre of mass must stand
// equally high. Tolerance 1e-6 on unit normals and mm.
std::vector<StablePosition> GroupStablePositions(const std::vector<StablePose>& poses,
                                                 const SymmetryGroup& symmetries);

struct StablePoseVerification {
  // Lowest mesh vertex in the rest frame, mm (0 for a correct pose).
  double min_vertex_z_mm = 0.0;
  // Largest |z| of a contact polygon corner, mm.
  double max_contact_abs_z_mm = 0.0;
  // Distance of the centre of mass from the z axis in the rest frame, mm.
  double com_offset_xy_mm = 0.0;
  // Signed distance of the projected centre of mass inside the contact polygon, mm.
  double com_inside_margin_mm = 0.0;
  // All of: |min_vertex_z_mm| ≤ tolerance, max_contact_abs_z_mm ≤ tolerance,
  // com_offset_xy_mm ≤ tolerance, com_inside_margin_mm > 0.
  bool valid = false;
};

// Checks `pose` of `mesh` (part frame, mm) by transforming every vertex into the rest frame.
StablePoseVerification VerifyStablePose(const TriangleMesh& mesh,
                                        const StablePose& pose,
                                        double tolerance_mm = 1e-6);

// Solid angle (sr) of the planar convex polygon `corners` seen from `apex`, any frame.
double PolygonSolidAngle(const std::vector<Eigen::Vector3d>& corners, const Eigen::Vector3d& apex);

std::ostream& operator<<(std::ostream& os, const StablePose& pose);
std::ostream& operator<<(std::ostream& os, const StablePoseVerification& verification);

}  // namespace palletlab::cad
