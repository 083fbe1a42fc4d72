// Random pallets (thesis §3.4: parts lying on a pallet, free or in a slotted plan): several
// catalogue parts, drawn by weight, each in a random stable pose (by its quasi-static
// probability) and yaw, with disjoint footprints (scenes/footprint.h) inside the placement region,
// optionally slid into contact with a neighbour. Rejection sampling with a bounded number of
// attempts per part; a part that finds no place is left out (logged).
#pragma once

#include "scenes/dataset_spec.h"
#include "scenes/scene_generators.h"

namespace palletlab::scenes {

// Frame `frame_index` of a random-pallet dataset with seed `seed`: `base` with its parts replaced
// (and, for a slotted layout, its pallet slots). Random streams: "part_count", "part_choice",
// "placement", "slot_choice" (scenes/frame_random.h).
GeneratedFrame RandomPalletFrame(const RandomPalletOptions& options,
                                 const Scene& base,
                                 std::uint64_t seed,
                                 int frame_index);

}  // namespace palletlab::scenes
