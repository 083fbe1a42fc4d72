#include "recog/stereo.h"

#include <chrono>

namespace palletlab::recog {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void StereoOptions::Check() const {
  region.Check();
  lines.Check();
  circles.Check();
}

StereoOptions PalletStereoOptions(const scenes::StereoRig& rig) {
  StereoOptions options;
  options.region.use_box = true;
  options.region.box_from_left_cam = rig.left.world_from_cam;
  options.region.box_min_mm = Eigen::Vector3d(-300, -300, -10);
  options.region.box_max_mm = Eigen::Vector3d(300, 300, 250);
  return options;
}

StereoOptions RecognitionStereoOptions(const scenes::StereoRig& rig) {
  StereoOptions options = PalletStereoOptions(rig);
  options.lines.min_length_px = 0.0;
  options.lines.near_epipolar_needs_corners = false;
  // Partners within 0.02 in confidence (ΔE = 0.01: 1 % of the segment length at the ends) are
  // rated alike: keep them all (LineStereoOptions::unique_tie_confidence). On run_final the
  // matcher's counts are the same from 0.005 to 0.05 (46 / 3 / 7 against 44 / 3 / 9 with 0).
  options.lines.unique_tie_confidence = 0.02;
  // Pair repeated structure along the epipolar lines as a whole (LineStereoOptions::uniqueness).
  options.lines.uniqueness = LineStereoOptions::Uniqueness::kAssignment;
  return options;
}

StereoResult ReconstructStereo(const StereoOptions& options,
                               const StereoCameras& cameras,
                               const ImagePrimitives& left,
                               const ImagePrimitives& right) {
  options.Check();
  StereoResult result;
  auto start = std::chrono::steady_clock::now();
  const ImagePrimitives left_undistorted = UndistortPrimitives(cameras, StereoSide::kLeft, left);
  const ImagePrimitives right_undistorted = UndistortPrimitives(cameras, StereoSide::kRight, right);
  result.times.undistort_s = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  result.lines = ReconstructLines(
      options.lines, options.region, cameras, left_undistorted.lines, right_undistorted.lines);
  result.wireframe.vertices_mm = result.lines.vertices_mm;
  result.wireframe.edges = result.lines.edges;
  result.times.lines_s = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  result.wireframe.circles = ReconstructCircles(options.circles,
                                                options.region,
                                                cameras,
                                                left_undistorted.ellipses,
                                                right_undistorted.ellipses);
  result.times.circles_s = SecondsSince(start);
  return result;
}

ObservedWireframe ReconstructWireframe(const StereoOptions& options,
                                       const StereoCameras& cameras,
                                       const ImagePrimitives& left,
                                       const ImagePrimitives& right) {
  return ReconstructStereo(options, cameras, left, right).wireframe;
}

std::ostream& operator<<(std::ostream& os, const StereoOptions& options) {
  return os << "StereoOptions{" << options.region << ", " << options.lines << ", "
            << options.circles << "}";
}

}  // namespace palletlab::recog
