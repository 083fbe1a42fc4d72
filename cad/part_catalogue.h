// The parametric part catalogue (thesis §3.2: prismatic and cylindrical primitives, 1–15 cm,
// mostly metal): thirteen DIAC-like parts and the seven Soma-cube pieces of thesis §7.6, each with
// its mesh, exact features and symmetry group, built from cad/extrusion.h, cad/revolution.h and
// cad/voxel_solid.h. Part frame: origin at the centre of the part's axis-aligned bounding box, z
// along the part's natural "up" (the axis for solids of revolution), all in mm.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "cad/part.h"

namespace palletlab::cad {

struct CatalogueOptions {
  // Largest distance between a true circle and its tessellation, mm. Default 0.05: a tenth of a
  // pixel at the default rig (650 mm away, about 0.5 mm per pixel), so silhouettes are smooth.
  // Must lie in (0, 1].
  double max_sagitta_mm = 0.05;
  // Insert the CAD seams (thesis Fig. 5-10) on the solids of revolution.
  bool seams = true;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// Every catalogue part, obj_id 1..N in the order of CatalogueNames() (stable across versions:
// new parts are appended).
std::vector<Part> BuildCatalogue(const CatalogueOptions& options);

// The part called `name` (with the obj_id it has in BuildCatalogue), or nothing for an unknown
// name.
std::optional<Part> FindCataloguePart(const CatalogueOptions& options, std::string_view name);

// Names of the catalogue parts in obj_id order.
std::vector<std::string> CatalogueNames();

// Whether `name` is a catalogue part, without building it.
bool IsCataloguePart(std::string_view name);

// "unknown catalogue part 'name' (known: small_block, ...)", for every reader that refuses one.
std::string UnknownCataloguePartMessage(std::string_view name);

std::ostream& operator<<(std::ostream& os, const CatalogueOptions& options);

}  // namespace palletlab::cad
