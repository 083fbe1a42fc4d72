// Triangulation of a planar polygon with holes, for the flat faces of extruded parts (the caps of
// cad/extrusion.h). Uses only the given vertices, so a cap shares its boundary vertices exactly
// with the side walls and the mesh has no T-junctions.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace palletlab::cad {

// Triangulates the region inside `outer` and outside every ring in `holes`. Rings are lists of
// indices into `points_mm` (2-D, mm), each a simple polygon without repeated or collinear
// consecutive vertices; `outer` counter-clockwise, holes clockwise; holes lie strictly inside
// `outer` and do not touch each other. Returns triangles (indices into `points_mm`) wound
// counter-clockwise, none degenerate.
//
// Hand-written ear clipping with hole bridges (Eberly, "Triangulation by Ear Clipping"): OpenCV's
// only triangulator, cv::Subdiv2D, is an unconstrained Delaunay triangulation that can neither
// respect the hole boundaries nor be restricted to the given vertices, and our rings are small
// (hundreds of vertices), so the O(n²) method is fast enough.
// Throws std::invalid_argument for a bad ring and std::runtime_error when no ear is left (a
// self-intersecting input).
std::vector<Eigen::Vector3i> TriangulatePolygon(const std::vector<Eigen::Vector2d>& points_mm,
                                                const std::vector<int>& outer,
                                                const std::vector<std::vector<int>>& holes);

// Twice the signed area of a ring, mm² (positive when counter-clockwise).
double TwiceSignedArea(const std::vector<Eigen::Vector2d>& points_mm, const std::vector<int>& ring);

}  // namespace palletlab::cad
