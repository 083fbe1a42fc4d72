#include "recog/observed_wireframe.h"

namespace palletlab::recog {

std::ostream& operator<<(std::ostream& os, const ObservedEdge& edge) {
  return os << "ObservedEdge{" << edge.start << "→" << edge.end << ", E=" << edge.confidence
            << (edge.near_epipolar ? ", near-epipolar" : "") << ", polarity " << edge.polarity
            << ", segments " << edge.left_segment << "/" << edge.right_segment << "}";
}

std::ostream& operator<<(std::ostream& os, const ObservedCircle& circle) {
  return os << "ObservedCircle{" << circle.circle << ", ε=" << circle.fit_residual << ", ellipses "
            << circle.left_ellipse << "/" << circle.right_ellipse << "}";
}

std::ostream& operator<<(std::ostream& os, const ObservedWireframe& wireframe) {
  return os << "ObservedWireframe{" << wireframe.vertices_mm.size() << " vertices, "
            << wireframe.edges.size() << " edges, " << wireframe.circles.size() << " circles}";
}

}  // namespace palletlab::recog
