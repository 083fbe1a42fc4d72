#include "cad/part_catalogue.h"

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "cad/extrusion.h"
#include "cad/revolution.h"
#include "cad/voxel_solid.h"

// The catalogue, part by part (sizes in mm; "order" = number of discrete symmetries, identity
// included; "cont." = continuous axes). The symmetry group is the physical one: seams are ignored
// when it is determined. Seams (WireframeEdge::seam) are inserted on the solids of revolution
// only, one per cylindrical or conical face at azimuth 0, because only there do they make the
// model's own group finite (thesis §5.6.2, Fig. 5-10); the flange and the hex prism keep a
// finite group through their bolt holes and hexagon, so their bores get no seam.
//
//  id name            generator   size (x × y × z)      order cont. seams material
//   1 small_block     extrusion   30 × 20 × 15           4     0     0    steel
//   2 stepped_block   extrusion   60 × 40 × 30           1     0     0    steel
//   3 l_bracket       extrusion   50 × 40 × 50           2     0     0    aluminium
//   4 dovetail_block  extrusion   60 × 40 × 30           2     0     0    steel
//   5 slotted_block   extrusion   70 × 40 × 25           2     0     0    aluminium
//   6 hex_prism_bore  extrusion   40 × 34.6 × 25         12    0     0    brass
//   7 pin             revolution  Ø10 × 40, chamfered    2     1     3    steel
//   8 sleeve          revolution  Ø40 × 50, bore Ø24     1     1     2    aluminium
//   9 stepped_pin     revolution  Ø20/Ø12 × 55           1     1     2    steel
//  10 long_shaft      revolution  Ø12 × 140              2     1     1    steel
//  11 flange          extrusion   Ø80 × 12, 6 holes Ø8   12    0     0    steel
//  12 spool           revolution  Ø40 × 50, axle Ø23.6   1     1     4    aluminium
//  13 glass_tube      revolution  Ø36 × 100 (tube Ø30)   2     1     6    glass
//  14 soma_v ... 20 soma_p: voxel solids of 28.5 mm cubes (wood); orders found by the generator:
//     V 2, L 1, T 2, Z 2, A 2, B 2, P 3. soma_l is 85.5 × 57 × 28.5 (thesis Fig. 7-2: 85 × 57 ×
//     29).
//
// The spool (12) and the sleeve (8) are the thesis's confusable pair (parts 29 and 17, §6.3.2):
// same outer diameter and length, and the spool's axle (Ø23.6) fits the sleeve's bore (Ø24).

namespace palletlab::cad {
namespace {

using Builder = std::function<Part(const CatalogueOptions&)>;

Eigen::Isometry3d Rotation(const Eigen::Vector3d& axis, double angle_rad) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  return r;
}

// Moves the solid so that its bounding-box centre is the origin (symmetries are conjugated by
// the shift, cad/wireframe_model.h).
Part MakePart(std::string name, MaterialClass material, const GeneratedSolid& solid) {
  const AxisAlignedBox box = BoundingBox(solid.mesh);
  Eigen::Isometry3d centred_from_solid = Eigen::Isometry3d::Identity();
  centred_from_solid.translation() = -0.5 * (box.min_mm + box.max_mm);
  Part part;
  part.name = std::move(name);
  part.material = material;
  part.mesh = Transformed(solid.mesh, centred_from_solid);
  part.wireframe = Transformed(solid.wireframe, centred_from_solid);
  return part;
}

// Rz(k · 2π/fold) for k < fold, then the same each followed by a flip about x: the dihedral group
// of a prism whose section has `fold`-fold symmetry and a mirror line along x.
std::vector<Eigen::Isometry3d> DihedralGroup(int fold) {
  std::vector<Eigen::Isometry3d> group;
  for (const bool flipped : {false, true}) {
    for (int k = 0; k < fold; ++k) {
      const Eigen::Isometry3d turn =
          Rotation(Eigen::Vector3d::UnitZ(), 2.0 * std::numbers::pi * k / fold);
      group.push_back(
          flipped ? Eigen::Isometry3d(Rotation(Eigen::Vector3d::UnitX(), std::numbers::pi) * turn)
                  : turn);
    }
  }
  return group;
}

SectionLoop Polygon(std::vector<Eigen::Vector2d> corners) {
  return SectionLoop{.polygon_mm = std::move(corners)};
}

SectionLoop Circle(const Eigen::Vector2d& centre_mm, double radius_mm) {
  return SectionLoop{.centre_mm = centre_mm, .radius_mm = radius_mm};
}

// A side profile in the xz-plane extruded along y over `width_mm`: the section is built in the
// xy-plane and turned by +90° about x, which takes the section's y to z.
GeneratedSolid SideProfile(const CatalogueOptions& options,
                           std::vector<Eigen::Vector2d> profile_xz_mm,
                           double width_mm) {
  GeneratedSolid solid = Extrude(ExtrusionOptions{.outer = Polygon(std::move(profile_xz_mm)),
                                                  .height_mm = width_mm,
                                                  .max_sagitta_mm = options.max_sagitta_mm});
  const Eigen::Isometry3d turned = Rotation(Eigen::Vector3d::UnitX(), 0.5 * std::numbers::pi);
  solid.mesh = Transformed(solid.mesh, turned);
  solid.wireframe = Transformed(solid.wireframe, turned);
  return solid;
}

GeneratedSolid Revolved(const CatalogueOptions& options,
                        std::vector<Eigen::Vector2d> profile_rz_mm) {
  return Revolve(RevolutionOptions{.profile_rz_mm = std::move(profile_rz_mm),
                                   .max_sagitta_mm = options.max_sagitta_mm,
                                   .seams = options.seams});
}

Part Soma(std::string name, std::vector<Eigen::Vector3i> cells) {
  return MakePart(
      std::move(name),
      MaterialClass::kWood,
      BuildVoxelSolid(VoxelSolidOptions{.cells = std::move(cells), .cell_size_mm = 28.5}));
}

// The catalogue in obj_id order. Append only: obj_ids are stable.
const std::vector<std::pair<std::string, Builder>>& Builders() {
  static const std::vector<std::pair<std::string, Builder>> builders = {
      {"small_block",
       [](const CatalogueOptions& o) {
         Part p = MakePart(
             "small_block",
             MaterialClass::kSteel,
             Extrude(ExtrusionOptions{.outer = Polygon({{0, 0}, {30, 0}, {30, 20}, {0, 20}}),
                                      .height_mm = 15,
                                      .max_sagitta_mm = o.max_sagitta_mm}));
         p.wireframe.symmetries.discrete = {Eigen::Isometry3d::Identity(),
                                            Rotation(Eigen::Vector3d::UnitX(), std::numbers::pi),
                                            Rotation(Eigen::Vector3d::UnitY(), std::numbers::pi),
                                            Rotation(Eigen::Vector3d::UnitZ(), std::numbers::pi)};
         return p;
       }},
      {"stepped_block",
       [](const CatalogueOptions& o) {
         // Asymmetric step: the only symmetry of the section would be a mirror (not a rotation).
         return MakePart(
             "stepped_block",
             MaterialClass::kSteel,
             SideProfile(o, {{0, 0}, {60, 0}, {60, 15}, {30, 15}, {30, 30}, {0, 30}}, 40));
       }},
      {"l_bracket",
       [](const CatalogueOptions& o) {
         Part p =
             MakePart("l_bracket",
                      MaterialClass::kAluminium,
                      SideProfile(o, {{0, 0}, {50, 0}, {50, 8}, {8, 8}, {8, 50}, {0, 50}}, 40));
         // Equal legs: π about the bisector (1, 0, 1) swaps them (x ↔ z, y → −y).
         p.wireframe.symmetries.discrete = {Eigen::Isometry3d::Identity(),
                                            Rotation(Eigen::Vector3d(1, 0, 1), std::numbers::pi)};
         return p;
       }},
      {"dovetail_block",
       [](const CatalogueOptions& o) {
         // Swallow's-tail groove along y: 20 wide at the top, 30 at its floor, 12 deep.
         Part p = MakePart(
             "dovetail_block",
             MaterialClass::kSteel,
             SideProfile(
                 o,
                 {{0, 0}, {60, 0}, {60, 30}, {40, 30}, {45, 18}, {15, 18}, {20, 30}, {0, 30}},
                 40));
         p.wireframe.symmetries.discrete = {Eigen::Isometry3d::Identity(),
                                            Rotation(Eigen::Vector3d::UnitZ(), std::numbers::pi)};
         return p;
       }},
      {"slotted_block",
       [](const CatalogueOptions& o) {
         // Rectangular slot along y: 16 wide, 10 deep.
         Part p = MakePart(
             "slotted_block",
             MaterialClass::kAluminium,
             SideProfile(
                 o,
                 {{0, 0}, {70, 0}, {70, 25}, {43, 25}, {43, 15}, {27, 15}, {27, 25}, {0, 25}},
                 40));
         p.wireframe.symmetries.discrete = {Eigen::Isometry3d::Identity(),
                                            Rotation(Eigen::Vector3d::UnitZ(), std::numbers::pi)};
         return p;
       }},
      {"hex_prism_bore",
       [](const CatalogueOptions& o) {
         std::vector<Eigen::Vector2d> hexagon;
         for (int k = 0; k < 6; ++k) {
           const double angle = std::numbers::pi * k / 3.0;
           hexagon.emplace_back(20.0 * std::cos(angle), 20.0 * std::sin(angle));
         }
         Part p = MakePart("hex_prism_bore",
                           MaterialClass::kBrass,
                           Extrude(ExtrusionOptions{.outer = Polygon(hexagon),
                                                    .holes = {Circle({0, 0}, 8)},
                                                    .height_mm = 25,
                                                    .max_sagitta_mm = o.max_sagitta_mm}));
         p.wireframe.symmetries.discrete = DihedralGroup(6);
         return p;
       }},
      {"pin",
       [](const CatalogueOptions& o) {
         return MakePart("pin",
                         MaterialClass::kSteel,
                         Revolved(o, {{0, 0}, {4, 0}, {5, 1}, {5, 39}, {4, 40}, {0, 40}}));
       }},
      {"sleeve",
       [](const CatalogueOptions& o) {
         // Hollow cylinder with a 6 mm bottom; bore Ø24, 44 deep.
         return MakePart("sleeve",
                         MaterialClass::kAluminium,
                         Revolved(o, {{0, 0}, {20, 0}, {20, 50}, {12, 50}, {12, 6}, {0, 6}}));
       }},
      {"stepped_pin",
       [](const CatalogueOptions& o) {
         return MakePart("stepped_pin",
                         MaterialClass::kSteel,
                         Revolved(o, {{0, 0}, {10, 0}, {10, 25}, {6, 25}, {6, 55}, {0, 55}}));
       }},
      {"long_shaft",
       [](const CatalogueOptions& o) {
         return MakePart("long_shaft",
                         MaterialClass::kSteel,
                         Revolved(o, {{0, 0}, {6, 0}, {6, 140}, {0, 140}}));
       }},
      {"flange",
       [](const CatalogueOptions& o) {
         // Ø80 × 12 plate, bore Ø30, six Ø8 bolt holes on a Ø58 pitch circle at 0°, 60°, ...
         ExtrusionOptions flange{.outer = Circle({0, 0}, 40),
                                 .holes = {Circle({0, 0}, 15)},
                                 .height_mm = 12,
                                 .max_sagitta_mm = o.max_sagitta_mm};
         for (int k = 0; k < 6; ++k) {
           const double angle = std::numbers::pi * k / 3.0;
           flange.holes.push_back(Circle({29.0 * std::cos(angle), 29.0 * std::sin(angle)}, 4));
         }
         Part p = MakePart("flange", MaterialClass::kSteel, Extrude(flange));
         p.wireframe.symmetries.discrete = DihedralGroup(6);
         return p;
       }},
      {"spool",
       [](const CatalogueOptions& o) {
         // Two Ø40 × 6 discs (z 0–6 and 20–26) on a Ø23.6 axle that runs on to z = 50: the
         // sleeve's outer size, with an axle 0.4 mm under its bore.
         return MakePart("spool",
                         MaterialClass::kAluminium,
                         Revolved(o,
                                  {{0, 0},
                                   {20, 0},
                                   {20, 6},
                                   {11.8, 6},
                                   {11.8, 20},
                                   {20, 20},
                                   {20, 26},
                                   {11.8, 26},
                                   {11.8, 50},
                                   {0, 50}}));
       }},
      {"glass_tube",
       [](const CatalogueOptions& o) {
         // Open tube Ø30/Ø26 × 100 with two Ø36 × 5 rings, 15 mm from each end.
         return MakePart("glass_tube",
                         MaterialClass::kGlass,
                         Revolved(o,
                                  {{13, 0},
                                   {15, 0},
                                   {15, 15},
                                   {18, 15},
                                   {18, 20},
                                   {15, 20},
                                   {15, 80},
                                   {18, 80},
                                   {18, 85},
                                   {15, 85},
                                   {15, 100},
                                   {13, 100}}));
       }},
      // Soma pieces (thesis §7.6), cells of 28.5 mm. A and B are the mirror-image screws (a V with
      // a cube on top of one arm), P the branch (a V with a cube on top of its corner).
      {"soma_v",
       [](const CatalogueOptions&) {
         return Soma("soma_v", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
       }},
      {"soma_l",
       [](const CatalogueOptions&) {
         return Soma("soma_l", {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}});
       }},
      {"soma_t",
       [](const CatalogueOptions&) {
         return Soma("soma_t", {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}});
       }},
      {"soma_z",
       [](const CatalogueOptions&) {
         return Soma("soma_z", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 1, 0}});
       }},
      {"soma_a",
       [](const CatalogueOptions&) {
         return Soma("soma_a", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 1}});
       }},
      {"soma_b",
       [](const CatalogueOptions&) {
         return Soma("soma_b", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 1, 1}});
       }},
      {"soma_p",
       [](const CatalogueOptions&) {
         return Soma("soma_p", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
       }},
  };
  return builders;
}

}  // namespace

void CatalogueOptions::Check() const {
  if (!(max_sagitta_mm > 0.0) || !(max_sagitta_mm <= 1.0)) {
    throw std::invalid_argument(
        "cad/part_catalogue.cpp: CatalogueOptions.max_sagitta_mm must be in (0, 1], got " +
        std::to_string(max_sagitta_mm));
  }
}

std::vector<Part> BuildCatalogue(const CatalogueOptions& options) {
  options.Check();
  std::vector<Part> parts;
  int obj_id = 1;
  for (const auto& [name, build] : Builders()) {
    parts.push_back(build(options));
    parts.back().obj_id = obj_id++;
  }
  return parts;
}

std::optional<Part> FindCataloguePart(const CatalogueOptions& options, std::string_view name) {
  options.Check();
  int obj_id = 1;
  for (const auto& [known, build] : Builders()) {
    if (known == name) {
      Part part = build(options);
      part.obj_id = obj_id;
      return part;
    }
    ++obj_id;
  }
  return std::nullopt;
}

std::vector<std::string> CatalogueNames() {
  std::vector<std::string> names;
  for (const auto& [name, build] : Builders()) names.push_back(name);
  return names;
}

bool IsCataloguePart(std::string_view name) {
  for (const auto& [known, build] : Builders()) {
    if (known == name) return true;
  }
  return false;
}

std::string UnknownCataloguePartMessage(std::string_view name) {
  std::string known;
  for (const std::string& n : CatalogueNames()) known += (known.empty() ? "" : ", ") + n;
  return "unknown catalogue part '" + std::string(name) + "' (known: " + known + ")";
}

std::ostream& operator<<(std::ostream& os, const CatalogueOptions& options) {
  return os << "CatalogueOptions{max_sagitta_mm=" << options.max_sagitta_mm
            << ", seams=" << (options.seams ? "true" : "false") << "}";
}

}  // namespace palletlab::cad
