#include "scenes/random_pallet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "cad/part_catalogue.h"
#include "cad/stable_poses.h"
#include "scenes/footprint.h"
#include "scenes/placement.h"
#include "scenes/scene_json.h"

namespace palletlab::scenes {
namespace {

// World-frame vertices of a placed catalogue part, computed independently of the generator's
// footprint cache: the catalogue mesh, its stable poses and scenes/placement.h.
struct PlacedMesh {
  cad::TriangleMesh mesh_in_world;
};

PlacedMesh PlaceMesh(const PlacedPart& placed) {
  static std::map<std::string, std::pair<cad::TriangleMesh, std::vector<cad::StablePose>>> cache;
  auto it = cache.find(placed.part);
  if (it == cache.end()) {
    const cad::Part part = *cad::FindCataloguePart(cad::CatalogueOptions{}, placed.part);
    it = cache
             .emplace(placed.part,
                      std::make_pair(part.mesh,
                                     cad::ComputeStablePoses(cad::StablePoseOptions{}, part.mesh)))
             .first;
  }
  const auto& [mesh, poses] = it->second;
  const Eigen::Isometry3d world_from_part =
      WorldFromPartOnPallet(poses.at(placed.stable_pose).rest_from_part,
                            placed.yaw_deg * std::numbers::pi / 180.0,
                            placed.xy_mm);
  return {cad::Transformed(mesh, world_from_part)};
}

// Rasterises the shadows (projected triangles) of all parts on a 0.5 mm grid over the pallet and
// counts cells whose centre lies strictly inside the shadows of two different parts.
int OverlappingCells(const Scene& scene) {
  constexpr double kCellMm = 0.5;
  const Eigen::Vector2d half = scene.pallet.size_mm / 2.0;
  const int nx = static_cast<int>(std::ceil(2 * half.x() / kCellMm));
  const int ny = static_cast<int>(std::ceil(2 * half.y() / kCellMm));
  std::vector<int> owner(static_cast<size_t>(nx) * ny, -1);
  int overlaps = 0;
  for (size_t p = 0; p < scene.parts.size(); ++p) {
    const cad::TriangleMesh mesh = PlaceMesh(scene.parts[p]).mesh_in_world;
    std::vector<char> mine(owner.size(), 0);
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector2d a = mesh.vertices_mm[t[0]].head<2>();
      const Eigen::Vector2d b = mesh.vertices_mm[t[1]].head<2>();
      const Eigen::Vector2d c = mesh.vertices_mm[t[2]].head<2>();
      const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      if (std::abs(area) < 1e-12) continue;
      const Eigen::Vector2d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
      const int x0 = std::max(0, static_cast<int>(std::floor((lo.x() + half.x()) / kCellMm)));
      const int x1 = std::min(nx - 1, static_cast<int>(std::floor((hi.x() + half.x()) / kCellMm)));
      const int y0 = std::max(0, static_cast<int>(std::floor((lo.y() + half.y()) / kCellMm)));
      const int y1 = std::min(ny - 1, static_cast<int>(std::floor((hi.y() + half.y()) / kCellMm)));
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const Eigen::Vector2d q(-half.x() + (x + 0.5) * kCellMm, -half.y() + (y + 0.5) * kCellMm);
          auto edge = [&](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
            return ((v - u).x() * (q - u).y() - (v - u).y() * (q - u).x()) * (area > 0 ? 1 : -1);
          };
          if (edge(a, b) > 0 && edge(b, c) > 0 && edge(c, a) > 0) mine[y * nx + x] = 1;
        }
      }
    }
    for (size_t i = 0; i < owner.size(); ++i) {
      if (!mine[i]) continue;
      if (owner[i] >= 0) ++overlaps;
      owner[i] = static_cast<int>(p);
    }
  }
  return overlaps;
}

void ExpectPartsInsideRegion(const Scene& scene, const RandomPalletOptions& options) {
  const Eigen::Vector2d half = options.region_mm.cwiseMin(scene.pallet.size_mm) / 2.0;
  for (const PlacedPart& part : scene.parts) {
    for (const Eigen::Vector3d& v : PlaceMesh(part).mesh_in_world.vertices_mm) {
      EXPECT_LE(std::abs(v.x()), half.x() - options.edge_margin_mm + 1e-6) << part.part;
      EXPECT_LE(std::abs(v.y()), half.y() - options.edge_margin_mm + 1e-6) << part.part;
      EXPECT_GE(v.z(), -1e-6) << part.part;
    }
  }
}

TEST(RandomPallet, FramesHaveDisjointFootprintsOnThePalletWithinTheCountBounds) {
  const DatasetSpec spec = BuiltInDatasetSpec("random_pallet");
  const std::vector<GeneratedFrame> frames = ExpandDatasetSpec(spec);
  ASSERT_EQ(frames.size(), 20u);
  int total_parts = 0, total_requested = 0;
  for (const GeneratedFrame& frame : frames) {
    const int count = static_cast<int>(frame.scene.parts.size());
    const int requested = std::stoi(frame.labels.at("requested_part_count"));
    EXPECT_GE(requested, spec.random_pallet.min_parts);
    EXPECT_LE(requested, spec.random_pallet.max_parts);
    EXPECT_LE(count, requested);
    EXPECT_GE(count, 1);
    EXPECT_EQ(frame.labels.at("part_count"), std::to_string(count));
    EXPECT_EQ(OverlappingCells(frame.scene), 0) << frame;
    ExpectPartsInsideRegion(frame.scene, spec.random_pallet);
    for (size_t i = 0; i < frame.scene.parts.size(); ++i) {
      const PartRestShapes& si = CataloguePartRestShapes(frame.scene.parts[i].part);
      const Footprint fi = PlaceFootprint(si.footprints_in_rest[frame.scene.parts[i].stable_pose],
                                          frame.scene.parts[i].yaw_deg * std::numbers::pi / 180,
                                          frame.scene.parts[i].xy_mm);
      for (size_t j = 0; j < i; ++j) {
        const PartRestShapes& sj = CataloguePartRestShapes(frame.scene.parts[j].part);
        const Footprint fj = PlaceFootprint(sj.footprints_in_rest[frame.scene.parts[j].stable_pose],
                                            frame.scene.parts[j].yaw_deg * std::numbers::pi / 180,
                                            frame.scene.parts[j].xy_mm);
        EXPECT_GE(FootprintSeparation(fi, fj), spec.random_pallet.min_gap_mm - 1e-9);
      }
    }
    total_parts += count;
    total_requested += requested;
  }
  std::cout << "random_pallet: " << total_parts << " parts placed of " << total_requested
            << " requested in " << frames.size() << " frames\n";
  // Most requested parts find a place (the rest are logged).
  EXPECT_GE(total_parts, 0.8 * total_requested);
}

TEST(RandomPallet, TouchingPartsTouchWithoutOverlapping) {
  const DatasetSpec spec = BuiltInDatasetSpec("random_pallet_touching");
  int touching = 0, contacts = 0;
  for (int k = 0; k < 10; ++k) {
    const GeneratedFrame frame = GenerateFrame(spec, k);
    EXPECT_EQ(OverlappingCells(frame.scene), 0) << frame;
    ExpectPartsInsideRegion(frame.scene, spec.random_pallet);
    touching += std::stoi(frame.labels.at("touching_pairs"));
    std::vector<Footprint> footprints;
    for (const PlacedPart& p : frame.scene.parts) {
      footprints.push_back(
          PlaceFootprint(CataloguePartRestShapes(p.part).footprints_in_rest[p.stable_pose],
                         p.yaw_deg * std::numbers::pi / 180,
                         p.xy_mm));
    }
    for (size_t i = 0; i < footprints.size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        const double s = FootprintSeparation(footprints[i], footprints[j]);
        EXPECT_GE(s, 0.0);
        if (s < 1e-6) ++contacts;
      }
    }
  }
  EXPECT_GT(touching, 5);
  EXPECT_GE(contacts, touching);
}

TEST(RandomPallet, SlottedLayoutPutsEachPartInsideItsOwnSlot) {
  const DatasetSpec spec = BuiltInDatasetSpec("random_pallet_slotted");
  for (int k = 0; k < 5; ++k) {
    const GeneratedFrame frame = GenerateFrame(spec, k);
    ASSERT_EQ(frame.scene.pallet.slots.size(), 9u);
    EXPECT_EQ(frame.labels.at("layout"), "slotted");
    EXPECT_EQ(OverlappingCells(frame.scene), 0) << frame;
    std::vector<int> used(9, 0);
    for (const PlacedPart& part : frame.scene.parts) {
      int inside = 0;
      const cad::TriangleMesh mesh = PlaceMesh(part).mesh_in_world;
      for (size_t s = 0; s < 9; ++s) {
        const PalletSlot& slot = frame.scene.pallet.slots[s];
        bool all = true;
        for (const Eigen::Vector3d& v : mesh.vertices_mm) {
          all = all &&
                ((v.head<2>() - slot.centre_mm).cwiseAbs() - slot.size_mm / 2).maxCoeff() <= 1e-6;
        }
        if (all) {
          ++inside;
          ++used[s];
        }
      }
      EXPECT_EQ(inside, 1) << part.part;
    }
    for (const int u : used) EXPECT_LE(u, 1);
  }
}

TEST(RandomPallet, FrameAloneEqualsFrameInFullExpansionAndSeedsDiffer) {
  DatasetSpec spec = BuiltInDatasetSpec("random_pallet");
  spec.random_pallet.frames = 6;
  const std::vector<GeneratedFrame> frames = ExpandDatasetSpec(spec);
  for (int k = 5; k >= 0; --k) {
    const GeneratedFrame alone = GenerateFrame(spec, k);
    EXPECT_EQ(SceneToJson(alone.scene), SceneToJson(frames[k].scene)) << k;
    EXPECT_EQ(alone.labels, frames[k].labels);
  }
  for (int k = 1; k < 6; ++k) {
    EXPECT_NE(SceneToJson(frames[k].scene), SceneToJson(frames[0].scene)) << k;
  }
  DatasetSpec other = spec;
  other.seed = 2;
  for (int k = 0; k < 6; ++k) {
    EXPECT_NE(SceneToJson(GenerateFrame(other, k).scene), SceneToJson(frames[k].scene)) << k;
  }
}

TEST(RandomPallet, UsesOnlyTheListedPartsByWeight) {
  DatasetSpec spec = BuiltInDatasetSpec("random_pallet");
  spec.random_pallet.parts = {{"pin", 3.0}, {"small_block", 1.0}};
  spec.random_pallet.frames = 10;
  std::map<std::string, int> counts;
  for (const GeneratedFrame& frame : ExpandDatasetSpec(spec)) {
    for (const PlacedPart& p : frame.scene.parts) ++counts[p.part];
  }
  ASSERT_EQ(counts.size(), 2u);
  // Weights 3 : 1 over about 85 parts: the pin is the more frequent.
  EXPECT_GT(counts["pin"], 2 * counts["small_block"]);
}

}  // namespace
}  // namespace palletlab::scenes
