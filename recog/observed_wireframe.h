// The observation the stereo stage hands to the matcher (thesis §5.2, eq. 36): O = (G_o, C_o), a
// graph of reconstructed 3-D straight lines and a set of 3-D circles, in the left camera frame,
// millimetres. The model side of the match is cad::WireframeModel; the observation adds what
// stereo knows about each feature (confidence, polarity, the image features it came from).
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

#include "cad/wireframe_model.h"

namespace palletlab::recog {

// A reconstructed straight edge between two vertices of the observed graph.
struct ObservedEdge {
  int start = 0;  // index into ObservedWireframe::vertices_mm
  int end = 0;    // index into ObservedWireframe::vertices_mm
  // Confidence of the reconstruction, in [0, 1], 1 best: 1 − E / E_max with E of thesis eq. 19
  // (plane crossing) or eq. 20 (near-epipolar end points) and that method's threshold
  // (recog/line_stereo.h); with LineStereoOptions::EndPoints::kOverlap, the overlap fraction.
  double confidence = 1.0;
  bool near_epipolar = false;  // reconstructed by eq. 20 rather than by plane intersection
  int polarity = 0;            // of the left image line (LineSegment2d::polarity), 0 unknown
  int left_segment = -1;       // index of the left image's LineSegment2d, −1 when not from one
  int right_segment = -1;      // index of the right image's LineSegment2d
};

// A reconstructed circle. No end points: arcs' end points are too inaccurate (thesis §5.2).
struct ObservedCircle {
  cad::Circle3d circle;       // centre, unit normal (sign without meaning), radius, mm
  double fit_residual = 0.0;  // ε of the circle fit (thesis §4.5.4), relative to the radius
  int left_ellipse = -1;      // index of the left image's Ellipse2d, −1 when not from one
  int right_ellipse = -1;
};

struct ObservedWireframe {
  std::vector<Eigen::Vector3d> vertices_mm;  // left camera frame
  std::vector<ObservedEdge> edges;
  std::vector<ObservedCircle> circles;
};

std::ostream& operator<<(std::ostream& os, const ObservedEdge& edge);
std::ostream& operator<<(std::ostream& os, const ObservedCircle& circle);
std::ostream& operator<<(std::ostream& os, const ObservedWireframe& wireframe);

}  // namespace palletlab::recog
