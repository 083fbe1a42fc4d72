#include "scenes/random_pallet.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "scenes/footprint.h"
#include "scenes/frame_random.h"

namespace palletlab::scenes {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// An axis-aligned rectangle parts must lie in: the free region, or one slot.
struct PlacementArea {
  Eigen::Vector2d centre_mm = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_size_mm = Eigen::Vector2d::Zero();
};

struct Placement {
  PlacedPart part;
  Footprint footprint;
};

// Smallest footprint separation from `footprint` to the placed parts, skipping `skip`.
double MinSeparation(const Footprint& footprint,
                     const std::vector<Placement>& placed,
                     std::optional<size_t> skip = std::nullopt) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < placed.size(); ++i) {
    if (skip && *skip == i) continue;
    best = std::min(best, FootprintSeparation(footprint, placed[i].footprint));
  }
  return best;
}

// Weights of the stable positions at least `min_probability` likely (always the most likely).
std::vector<double> PositionWeights(const PartRestShapes& shapes, double min_probability) {
  std::vector<double> weights;
  for (size_t i = 0; i < shapes.positions.size(); ++i) {
    if (i > 0 && shapes.positions[i].probability < min_probability) break;
    weights.push_back(shapes.positions[i].probability);
  }
  return weights;
}

// Slides `candidate` along the line to the nearest placed part until their footprints touch
// (bisection on the separation, which is continuous along the line and negative at the end,
// where the part's rest origin — inside its footprint — meets the neighbour's, inside the
// neighbour's). Returns the touching placement if it stays clear of every other part and inside
// the area, nothing otherwise.
std::optional<Placement> SlideIntoContact(const Placement& candidate,
                                          const Footprint& footprint_in_rest,
                                          const std::vector<Placement>& placed,
                                          const PlacementArea& area,
                                          const RandomPalletOptions& options) {
  size_t nearest = 0;
  double nearest_separation = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < placed.size(); ++i) {
    const double s = FootprintSeparation(candidate.footprint, placed[i].footprint);
    if (s < nearest_separation) {
      nearest_separation = s;
      nearest = i;
    }
  }
  const Eigen::Vector2d start = candidate.part.xy_mm;
  const Eigen::Vector2d travel = placed[nearest].part.xy_mm - start;
  const double yaw_rad = candidate.part.yaw_deg / kDegPerRad;
  auto separation_at = [&](double t) {
    return FootprintSeparation(PlaceFootprint(footprint_in_rest, yaw_rad, start + t * travel),
                               placed[nearest].footprint);
  };
  double clear = 0.0, blocked = 1.0;  // separation_at(clear) > 0 >= separation_at(blocked)
  for (int i = 0; i < 60 && blocked - clear > 1e-12; ++i) {
    const double mid = 0.5 * (clear + blocked);
    (separation_at(mid) > 0.0 ? clear : blocked) = mid;
  }
  Placement touching = candidate;
  touching.part.xy_mm = start + clear * travel;
  touching.footprint = PlaceFootprint(footprint_in_rest, yaw_rad, touching.part.xy_mm);
  if (!FootprintInsideRectangle(
          touching.footprint, area.centre_mm, area.half_size_mm, options.edge_margin_mm)) {
    return std::nullopt;
  }
  if (MinSeparation(touching.footprint, placed, nearest) < options.min_gap_mm) return std::nullopt;
  return touching;
}

}  // namespace

GeneratedFrame RandomPalletFrame(const RandomPalletOptions& options,
                                 const Scene& base,
                                 std::uint64_t seed,
                                 int frame_index) {
  options.Check();
  std::mt19937_64 count_random = FrameRandom(seed, frame_index, "part_count");
  std::mt19937_64 choice_random = FrameRandom(seed, frame_index, "part_choice");
  std::mt19937_64 placement_random = FrameRandom(seed, frame_index, "placement");
  std::mt19937_64 slot_random = FrameRandom(seed, frame_index, "slot_choice");

  GeneratedFrame frame;
  frame.frame_index = frame_index;
  frame.scene = base;
  frame.scene.parts.clear();

  // The free region: the requested rectangle, clipped to the pallet.
  PlacementArea region;
  region.half_size_mm = options.region_mm.cwiseMin(base.pallet.size_mm) / 2.0;
  const bool slotted = options.slot_rows > 0;
  std::vector<PlacementArea> areas;  // one per part to place
  int requested = UniformInt(count_random, options.min_parts, options.max_parts);
  if (slotted) {
    frame.scene.pallet.slots.clear();
    const Eigen::Vector2d slot_size(2 * region.half_size_mm.x() / options.slot_cols,
                                    2 * region.half_size_mm.y() / options.slot_rows);
    std::vector<PlacementArea> slots;
    for (int row = 0; row < options.slot_rows; ++row) {
      for (int col = 0; col < options.slot_cols; ++col) {
        PlacementArea slot;
        slot.centre_mm = -region.half_size_mm + slot_size.cwiseProduct(Eigen::Vector2d(col, row)) +
                         slot_size / 2.0;
        slot.half_size_mm = slot_size / 2.0;
        slots.push_back(slot);
        frame.scene.pallet.slots.push_back({slot.centre_mm, slot_size, 0.0});
      }
    }
    requested = std::min(requested, static_cast<int>(slots.size()));
    // Fisher–Yates on the slots; the first `requested` get a part.
    for (int i = static_cast<int>(slots.size()) - 1; i > 0; --i) {
      std::swap(slots[i], slots[UniformIndex(slot_random, i + 1)]);
    }
    areas.assign(slots.begin(), slots.begin() + requested);
  } else {
    areas.assign(requested, region);
  }

  std::vector<double> part_weights;
  for (const WeightedPart& p : options.parts) part_weights.push_back(p.weight);
  // Within a slot, keep half the gap from the slot's border so neighbouring slots stay apart.
  const double margin_mm =
      slotted ? std::max(options.edge_margin_mm, options.min_gap_mm / 2.0) : options.edge_margin_mm;

  std::vector<Placement> placed;
  std::string part_list;
  int touching_pairs = 0;
  for (int i = 0; i < requested; ++i) {
    const std::string& name = options.parts[WeightedIndex(choice_random, part_weights)].part;
    const PartRestShapes& shapes = CataloguePartRestShapes(name);
    const std::vector<double> position_weights =
        PositionWeights(shapes, options.min_pose_probability);
    const PlacementArea& area = areas[i];
    std::optional<Placement> accepted;
    bool touches = false;
    for (int attempt = 0; attempt < options.max_attempts_per_part && !accepted; ++attempt) {
      Placement candidate;
      candidate.part.part = name;
      const cad::StablePosition& position =
          shapes.positions[WeightedIndex(placement_random, position_weights)];
      candidate.part.stable_pose =
          position.poses[UniformIndex(placement_random, static_cast<int>(position.poses.size()))];
      candidate.part.yaw_deg = UniformReal(placement_random, 0.0, 360.0);
      candidate.part.xy_mm =
          area.centre_mm + Eigen::Vector2d(UniformReal(placement_random, -1.0, 1.0),
                                           UniformReal(placement_random, -1.0, 1.0))
                               .cwiseProduct(area.half_size_mm);
      const Footprint& in_rest = shapes.footprints_in_rest[candidate.part.stable_pose];
      candidate.footprint =
          PlaceFootprint(in_rest, candidate.part.yaw_deg / kDegPerRad, candidate.part.xy_mm);
      if (!FootprintInsideRectangle(
              candidate.footprint, area.centre_mm, area.half_size_mm, margin_mm)) {
        continue;
      }
      if (MinSeparation(candidate.footprint, placed) < options.min_gap_mm) continue;
      // The touching draw is made for every accepted candidate, so the stream does not depend
      // on whether touching is allowed.
      const bool slide = UniformReal(placement_random, 0.0, 1.0) < options.touching_probability;
      accepted = candidate;
      if (options.allow_touching && slide && !placed.empty() && !slotted) {
        if (std::optional<Placement> touching =
                SlideIntoContact(candidate, in_rest, placed, area, options)) {
          accepted = touching;
          touches = true;
        }
      }
    }
    if (!accepted) {
      spdlog::warn(
          "random_pallet frame {}: no place for part {} ({}) after {} attempts; the frame "
          "gets fewer parts",
          frame_index,
          i,
          name,
          options.max_attempts_per_part);
      continue;
    }
    touching_pairs += touches ? 1 : 0;
    placed.push_back(*accepted);
    frame.scene.parts.push_back(accepted->part);
    part_list += (part_list.empty() ? "" : ",") + name;
  }

  frame.labels = {{"generator", "random_pallet"},
                  {"layout", slotted ? "slotted" : "free"},
                  {"part_count", std::to_string(frame.scene.parts.size())},
                  {"requested_part_count", std::to_string(requested)},
                  {"parts", part_list},
                  {"touching_pairs", std::to_string(touching_pairs)}};
  return frame;
}

}  // namespace palletlab::scenes
