// Pose errors of an estimated 6-DoF pose against the ground truth (DESIGN §4.4), as the BOP
// toolkit defines them (Hodaň et al., BOP 2019): translation and rotation error minimised over
// the part's symmetries, ADD, ADD-S, MSSD and MSPD. The thesis never measured pose accuracy
// (thesis §6.1); these are the measures it lacked. VSD, which needs rendering, is sim/vsd.h.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>
#include <vector>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::sim {

struct PoseErrorOptions {
  // Continuous symmetries are sampled at this angular step for MSSD and MSPD (BOP samples them
  // too, at about 0.57°); rotation and translation errors minimise over them exactly. Degrees,
  // in (0, 45].
  double continuous_step_deg = 1.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

// What the errors of one part need: its points (the mesh vertices, as BOP uses), its diameter
// and its symmetries, plus the symmetry transforms MSSD / MSPD minimise over.
struct PoseErrorModel {
  std::vector<Eigen::Vector3d> points_mm;  // part frame
  double diameter_mm = 0.0;
  cad::SymmetryGroup symmetries;
  // Every discrete symmetry composed with the sampled continuous ones (part_from_part); the
  // identity first.
  std::vector<Eigen::Isometry3d> sampled_symmetries;
};

// Throws std::invalid_argument for a mesh without vertices or a non-positive diameter.
PoseErrorModel MakePoseErrorModel(const PoseErrorOptions& options,
                                  const cad::TriangleMesh& mesh,
                                  double diameter_mm,
                                  const cad::SymmetryGroup& symmetries);

struct RotationTranslationError {
  double rotation_deg = 0.0;
  double translation_mm = 0.0;
  // The symmetry S that minimises the rotation error: the estimate is compared with
  // cam_from_gt · S (part_from_part).
  Eigen::Isometry3d symmetry = Eigen::Isometry3d::Identity();
};

// The rotation error (angle of R_estᵀ R_gt S) minimised over the symmetries S of the part
// (discrete ones enumerated, a continuous axis solved in closed form), and the translation error
// |t_est − t_(gt·S)| for that S; the discrete S of smaller translation error wins ties. Poses
// are cam_from_part, mm.
RotationTranslationError SymmetricPoseError(const PoseErrorModel& model,
                                            const Eigen::Isometry3d& cam_from_est,
                                            const Eigen::Isometry3d& cam_from_gt);

// ADD: mean distance between the points under the two poses, mm.
double AddError(const PoseErrorModel& model,
                const Eigen::Isometry3d& cam_from_est,
                const Eigen::Isometry3d& cam_from_gt);
// ADD-S (ADI): mean over the estimated points of the distance to the closest ground-truth
// point, mm.
double AddSError(const PoseErrorModel& model,
                 const Eigen::Isometry3d& cam_from_est,
                 const Eigen::Isometry3d& cam_from_gt);
// MSSD: min over sampled symmetries S of the max point distance |est·x − gt·S·x|, mm.
double MssdError(const PoseErrorModel& model,
                 const Eigen::Isometry3d& cam_from_est,
                 const Eigen::Isometry3d& cam_from_gt);
// MSPD: the same with the points projected by the pinhole K (no distortion, as BOP), pixels.
// Points behind the camera count as infinitely far.
double MspdError(const PoseErrorModel& model,
                 const Eigen::Matrix3d& cam_K,
                 const Eigen::Isometry3d& cam_from_est,
                 const Eigen::Isometry3d& cam_from_gt);

// The rotation angle of a rotation matrix, radians in [0, π].
double RotationAngle(const Eigen::Matrix3d& rotation);

std::ostream& operator<<(std::ostream& os, const PoseErrorOptions& options);
std::ostream& operator<<(std::ostream& os, const RotationTranslationError& error);

}  // namespace palletlab::sim
