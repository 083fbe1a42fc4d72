// A part the simulator renders and the recogniser recognises: its identity, its triangle mesh,
// its material class and its exact recognition features (thesis §3.2, §5.2).
#pragma once

#include <ostream>
#include <string>
#include <string_view>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::cad {

// What a part is made of, as far as rendering cares (thesis §3.2: mostly metal).
enum class MaterialClass { kSteel, kAluminium, kBrass, kPlastic, kGlass, kWood };

std::string_view ToString(MaterialClass material);
// Throws std::invalid_argument naming the accepted values when `name` is not one of them.
MaterialClass MaterialClassFromString(std::string_view name);

struct Part {
  int obj_id = 0;    // BOP object id, 1-based
  std::string name;  // catalogue name, e.g. "l_bracket"
  MaterialClass material = MaterialClass::kSteel;
  TriangleMesh mesh;         // part frame, mm
  WireframeModel wireframe;  // exact features and symmetry group, part frame, mm
};

std::ostream& operator<<(std::ostream& os, MaterialClass material);
std::ostream& operator<<(std::ostream& os, const Part& part);

}  // namespace palletlab::cad
