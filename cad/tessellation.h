// Pieces shared by the part generators (extrusion, revolution, voxel solid): the result type, a
// generated solid with its exact features (thesis §5.2, §7.2.2), and the rule that turns a circle
// into a polygon finely enough that silhouettes are smooth at the default rig.
#pragma once

#include <ostream>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::cad {

// A solid built by a generator: its closed, outward-wound mesh, its exact features (straight
// crease edges as a graph, circular creases, seams, symmetry group) and its analytic volume (of
// the exact solid, not of the tessellation). Everything in mm in the generator's frame.
struct GeneratedSolid {
  TriangleMesh mesh;
  WireframeModel wireframe;
  double exact_volume_mm3 = 0.0;
};

// Number of polygon segments for a circle of `radius_mm`: the smallest multiple of 12 (so that
// 2-, 3-, 4- and 6-fold symmetries stay exact on the tessellation) that is at least 24 and whose
// sagitta r(1 − cos(π/n)) is at most `max_sagitta_mm`. At the default rig (650 mm away, about
// 0.5 mm per pixel) the default 0.05 mm is a tenth of a pixel. Throws std::invalid_argument for a
// non-positive radius or sagitta.
int CircleSegments(double radius_mm, double max_sagitta_mm);

// Largest distance between a circle of `radius_mm` and its inscribed `segments`-gon, mm.
double CircleSagitta(double radius_mm, int segments);

std::ostream& operator<<(std::ostream& os, const GeneratedSolid& solid);

}  // namespace palletlab::cad
