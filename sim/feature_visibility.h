// Ground truth of the image features of one instance (DESIGN §3.2 features_*.json): which pieces
// of the model's straight edges and circles a camera sees, as distorted-pixel segments and
// parameter arcs, and the image conic of every circle (thesis §4.2-§4.3: the lines and ellipses
// the recogniser's 2-D stage should find). Visibility is decided by ray casting sample points.
//
// Arc parameterisation (scenes::ProjectedCircle::visible_arcs_rad): the point of parameter θ of a
// circle (centre c, unit normal n, radius r, in the part frame) is c + r (cos θ u + sin θ v) with
// u = n.unitOrthogonal() (Eigen's choice of unit vector orthogonal to n) and v = n × u. Arcs are
// [θ0, θ1] with 0 ≤ θ0 < 2π and θ0 < θ1 ≤ θ0 + 2π (an arc through θ = 0 ends beyond 2π); a fully
// visible circle is [0, 2π].
//
// Visibility of a sample point X: X projects in front of the camera and inside the image, and the
// segment from the camera centre to X, shortened by occlusion_epsilon_mm at X, hits nothing in the
// full scene (EmbreeScene::Occluded). There is no separate test that an adjacent face is
// front-facing: the parts are closed meshes, so a crease whose two faces both face away lies
// behind the part's own front surface and the occlusion ray hits the part itself. (A crease seen
// exactly edge-on may come out either way.)
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>

#include "cad/wireframe_model.h"
#include "scenes/feature_truth.h"
#include "scenes/pinhole_camera.h"
#include "sim/embree_scene.h"

namespace palletlab::sim {

struct FeatureVisibilityOptions {
  // Largest distance between neighbouring samples along a feature in the image, px; > 0.
  double max_step_px = 0.5;
  // The occlusion ray stops this short of the sample point, mm (so the surface the feature lies
  // on does not hide it); > 0.
  double occlusion_epsilon_mm = 0.05;
  // Visible runs of fewer samples than this are dropped (a single sample is no segment); >= 1.
  int min_run_samples = 2;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// The circle's point of parameter θ (the parameterisation above), in the circle's frame.
Eigen::Vector3d CirclePoint(const cad::Circle3d& circle, double theta_rad);

// The image of `circle_in_cam` (camera frame, mm) under the undistorted pinhole K: the conic
// (a, b, c, d, e, f), a x² + b x y + c y² + d x + e y + f = 0 in undistorted pixels, normalised to
// unit norm with a + c ≥ 0. Closed form: with H = K [r u | r v | c] the homography from the
// circle's plane coordinates (cos θ, sin θ, 1) to pixels and the unit circle diag(1, 1, −1), the
// conic H⁻ᵀ diag(1, 1, −1) H⁻¹ is, up to scale, a₁a₁ᵀ + a₂a₂ᵀ − a₃a₃ᵀ with a₁ = h₂ × h₃,
// a₂ = h₃ × h₁, a₃ = h₁ × h₂ (the rows of adj H).
Eigen::Matrix<double, 6, 1> CircleConic(const Eigen::Matrix3d& camera_matrix,
                                        const cad::Circle3d& circle_in_cam);

// The visible features of one part instance: every non-seam edge (ProjectedEdge, model_edge = its
// index, possibly with no segments) and every circle (ProjectedCircle with its conic and arcs).
// `scene` is the full scene the camera sees (the part included).
scenes::InstanceFeatures ProjectInstanceFeatures(const EmbreeScene& scene,
                                                 const cad::WireframeModel& model,
                                                 const Eigen::Isometry3d& world_from_part,
                                                 const scenes::PinholeCamera& camera,
                                                 const FeatureVisibilityOptions& options = {});

std::ostream& operator<<(std::ostream& os, const FeatureVisibilityOptions& options);

}  // namespace palletlab::sim
