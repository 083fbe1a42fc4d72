#include "scenes/thesis_protocol.h"

#include <stdexcept>

#include "scenes/footprint.h"

namespace palletlab::scenes {

std::vector<ThesisProtocolPart> ThesisProtocolPlan(const ThesisProtocolOptions& options) {
  options.Check();
  std::vector<ThesisProtocolPart> plan;
  for (const std::string& name : options.parts) {
    const PartRestShapes& shapes = CataloguePartRestShapes(name);
    ThesisProtocolPart entry;
    entry.part = name;
    // Stable positions (poses up to the part's symmetry), most likely first; each is shown in
    // its representative pose.
    for (size_t i = 0; i < shapes.positions.size(); ++i) {
      if (static_cast<int>(entry.stable_poses.size()) >= options.max_poses) break;
      if (i > 0 && shapes.positions[i].probability < options.min_pose_probability) break;
      entry.stable_poses.push_back(shapes.positions[i].poses.front());
      entry.pose_probabilities.push_back(shapes.positions[i].probability);
    }
    entry.frames = static_cast<int>(entry.stable_poses.size()) * options.yaw_steps;
    plan.push_back(entry);
  }
  return plan;
}

int ThesisProtocolFrameCount(const ThesisProtocolOptions& options) {
  int count = 0;
  for (const ThesisProtocolPart& part : ThesisProtocolPlan(options)) count += part.frames;
  return count;
}

GeneratedFrame ThesisProtocolFrame(const ThesisProtocolOptions& options,
                                   const Scene& base,
                                   int frame_index) {
  const std::vector<ThesisProtocolPart> plan = ThesisProtocolPlan(options);
  int first = 0;
  for (const ThesisProtocolPart& entry : plan) {
    if (frame_index < first + entry.frames) {
      const int local = frame_index - first;
      const int pose_slot = local / options.yaw_steps;
      const int yaw_step = local % options.yaw_steps;
      PlacedPart placed;
      placed.part = entry.part;
      placed.stable_pose = entry.stable_poses[pose_slot];
      placed.yaw_deg = yaw_step * options.yaw_step_deg;
      placed.xy_mm = options.centre_xy_mm;
      GeneratedFrame frame;
      frame.frame_index = frame_index;
      frame.scene = base;
      frame.scene.parts = {placed};
      frame.labels = {{"generator", "thesis_protocol"},
                      {"part", entry.part},
                      {"stable_pose", std::to_string(placed.stable_pose)},
                      {"pose_probability", LabelNumber(entry.pose_probabilities[pose_slot])},
                      {"yaw_deg", LabelNumber(placed.yaw_deg)}};
      return frame;
    }
    first += entry.frames;
  }
  throw std::invalid_argument("thesis_protocol: frame index " + std::to_string(frame_index) +
                              " out of range [0, " + std::to_string(first) + ")");
}

std::ostream& operator<<(std::ostream& os, const ThesisProtocolPart& part) {
  os << "ThesisProtocolPart{" << part.part << ", poses [";
  for (size_t i = 0; i < part.stable_poses.size(); ++i) {
    os << (i ? ", " : "") << part.stable_poses[i] << " (p=" << part.pose_probabilities[i] << ")";
  }
  return os << "], " << part.frames << " frames}";
}

}  // namespace palletlab::scenes
