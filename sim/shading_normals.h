// Smooth shading normals of tessellated meshes (DESIGN §4.2): the renderer's interpolated
// normals. The catalogue's curved faces are tessellated (cad/tessellation.h: 0.05 mm sagitta,
// about 6° between neighbouring facets of a Ø80 flange), and shading a polished turned part with
// its facets' normals paints the reflection of a tube light as a stripe with hard edges on one
// facet, and the facets as bands: a rendering artefact no photograph shows, and a source of
// image edges along every shiny cylinder that the 2-D stage then finds. Each corner of a triangle
// gets the average of the normals of the faces around its vertex that lie within a crease angle
// of the triangle's own; a hit is shaded with the normal interpolated over the triangle, while the
// geometry (ray offsets, which side is outside) keeps the facet's.
#pragma once

#include <Eigen/Core>
#include <array>
#include <numbers>
#include <vector>

#include "cad/triangle_mesh.h"

namespace palletlab::sim {

// The smoothing's crease angle: faces meeting at more than this keep a sharp edge between them.
// 30° (as the usual "auto smooth" default) lies well above the catalogue's facet angles and below
// its chamfers (45°) and corners (90°).
inline constexpr double kShadingCreaseAngleRad = 30.0 * std::numbers::pi / 180.0;

// Unit normals of a triangle's three corners, in the mesh's frame.
using CornerNormals = std::array<Eigen::Vector3f, 3>;

// Per triangle of `mesh`: each corner's normal, the angle-weighted mean of the unit normals of
// the triangles that share the corner's vertex (by position, so that a mesh with duplicated
// vertices is smoothed alike) and whose normal lies within `crease_angle_rad` of this
// triangle's; every corner of a degenerate triangle (or one with a bad index) gets NaN.
// Throws std::invalid_argument for a crease angle outside [0, π].
std::vector<CornerNormals> SmoothCornerNormals(const cad::TriangleMesh& mesh,
                                               double crease_angle_rad = kShadingCreaseAngleRad);

// The normal interpolated at barycentric weights (1 − u − v, u, v) of the corners, unit; NaN
// when the corners are NaN or cancel.
Eigen::Vector3f InterpolatedNormal(const CornerNormals& corners, float u, float v);

}  // namespace palletlab::sim
