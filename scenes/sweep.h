// Stress sweeps (DESIGN "users (3)": stress-test a recogniser under occlusion, lighting, material
// and noise variations): frames that change the base scene along one axis only (the axes of
// SweepAxisNames() in scenes/dataset_spec.h), one frame per value, so a score can be plotted
// against that axis.
#pragma once

#include "scenes/dataset_spec.h"
#include "scenes/scene_generators.h"

namespace palletlab::scenes {

// Frame `frame_index` of the sweep: `base` changed along options.axis to the frame's value.
// Throws std::invalid_argument when the base scene lacks what the axis varies (a catalogue part
// in a stable pose for occlusion, a tube for tube_count, a conductor for metalness).
GeneratedFrame SweepFrame(const SweepOptions& options, const Scene& base, int frame_index);

}  // namespace palletlab::scenes
