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
  // Number of hull faces merged into this pose because a symmetry of the part maps one onto the
  // other (ComputeStablePoseClasses); 1 for a pose from ComputeStablePoses.
  int equivalent_faces = 1;
};

// Stable poses of the solid `mesh` bounds (closed, outward-wound, part frame, mm), sorted by
// probability, most likely first; before the min_probability cut the probabilities sum to 1.
// Every pose is checked with VerifyStablePose (std::runtime_error if one fails). Throws
// std::invalid_argument for a mesh without positive volume.
std::vector<StablePose> ComputeStablePoses(const StablePoseOptions& options,
                                           const TriangleMesh& mesh);

// Stable poses up to the part's symmetries: faces that a symmetry maps onto each other (the
// side facets of a tessellated cylinder under its continuous axis, the two ends under a flip, the
// faces of a cube) are one pose, with their probabilities summed; the representative is the most
// probable face. Sorted most likely first; `options.min_probability` is applied after merging.
// This is the list that scenes index with `stable_pose` (thesis §6.2: "stable positions").
std::vector<StablePose> ComputeStablePoseClasses(const StablePoseOptions& options,
                                                 const TriangleMesh& mesh,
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
