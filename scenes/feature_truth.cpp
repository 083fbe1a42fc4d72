#include "scenes/feature_truth.h"

namespace palletlab::scenes {

std::ostream& operator<<(std::ostream& os, const ProjectedEdge& edge) {
  os << "ProjectedEdge(model_edge=" << edge.model_edge << ", segments_px=[";
  for (size_t i = 0; i < edge.segments_px.size(); ++i) {
    os << (i ? ", " : "") << edge.segments_px[i].transpose();
  }
  return os << "])";
}

std::ostream& operator<<(std::ostream& os, const ProjectedCircle& circle) {
  os << "ProjectedCircle(model_circle=" << circle.model_circle
     << ", conic=" << circle.conic.transpose() << ", visible_arcs_rad=[";
  for (size_t i = 0; i < circle.visible_arcs_rad.size(); ++i) {
    os << (i ? ", " : "") << circle.visible_arcs_rad[i].transpose();
  }
  return os << "])";
}

std::ostream& operator<<(std::ostream& os, const InstanceFeatures& features) {
  os << "InstanceFeatures(lines=[";
  for (size_t i = 0; i < features.lines.size(); ++i) os << (i ? ", " : "") << features.lines[i];
  os << "], circles=[";
  for (size_t i = 0; i < features.circles.size(); ++i) {
    os << (i ? ", " : "") << features.circles[i];
  }
  return os << "])";
}

}  // namespace palletlab::scenes
