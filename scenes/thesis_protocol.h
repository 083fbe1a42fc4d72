// The thesis's image set as a generator (thesis §6.2, Table 6-1): every part in each of its
// realistic stable positions (the most likely ones, at most three, above a probability
// threshold), turned eight times by 45° about a fixed point on the pallet — one part per frame.
// A stable position is a class of stable poses equivalent under the part's symmetry
// (cad/stable_poses.h GroupStablePositions), so a tessellated pin has two, not 26. Frames run
// part by part, position by position, yaw by yaw.
//
// Built-in counts (min_pose_probability 0.08, which lies in the wide gap between the position
// probabilities 0.049 and 0.101 of the catalogue): the 13 DIAC-like parts give 28 positions,
// 224 frames (thesis: 25 series, 200 pairs); the 7 Soma pieces give 21 positions, 168 frames.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "scenes/dataset_spec.h"
#include "scenes/scene_generators.h"

namespace palletlab::scenes {

// The poses of one part that the protocol uses.
struct ThesisProtocolPart {
  std::string part;
  std::vector<int> stable_poses;  // indices into the part's stable poses, most likely first
  std::vector<double> pose_probabilities;  // their quasi-static probabilities
  int frames = 0;                          // stable_poses.size() × yaw_steps
};

// The plan: per part, the poses used. Every part has at least one pose (its most likely one,
// even when below the threshold). Throws std::invalid_argument from options.Check().
std::vector<ThesisProtocolPart> ThesisProtocolPlan(const ThesisProtocolOptions& options);

int ThesisProtocolFrameCount(const ThesisProtocolOptions& options);

// Frame `frame_index` of the protocol: `base` with its parts replaced by the one part.
GeneratedFrame ThesisProtocolFrame(const ThesisProtocolOptions& options,
                                   const Scene& base,
                                   int frame_index);

std::ostream& operator<<(std::ostream& os, const ThesisProtocolPart& part);

}  // namespace palletlab::scenes
