// The triangle mesh every part is made of: vertices in millimetres in the part frame, triangles
// wound counter-clockwise seen from outside (outward normals by the right-hand rule). Free
// functions give the quantities the renderer, the stable-pose solver and the exporters need.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ostream>
#include <vector>

namespace palletlab::cad {

struct TriangleMesh {
  // Vertex positions in the part frame, mm.
  std::vector<Eigen::Vector3d> vertices_mm;
  // Vertex indices of each triangle, counter-clockwise seen from outside.
  std::vector<Eigen::Vector3i> triangles;
};

struct AxisAlignedBox {
  Eigen::Vector3d min_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d Size() const { return max_mm - min_mm; }
};

// Smallest axis-aligned box around the vertices; throws std::invalid_argument on an empty mesh.
AxisAlignedBox BoundingBox(const TriangleMesh& mesh);

// Total area of the triangles, mm².
double SurfaceArea(const TriangleMesh& mesh);

// Signed volume enclosed by a closed, outward-wound mesh, mm³ (negative when wound inward).
double Volume(const TriangleMesh& mesh);

// Centre of mass of the solid a closed mesh bounds, at uniform density, in the part frame, mm.
// Throws std::invalid_argument when the volume is not positive.
Eigen::Vector3d CentreOfMass(const TriangleMesh& mesh);

// Largest distance between two vertices, mm (BOP's model "diameter"). Exact, O(n²) in vertices.
double Diameter(const TriangleMesh& mesh);

// Unit outward normal of triangle `index` (zero vector for a degenerate triangle).
Eigen::Vector3d TriangleNormal(const TriangleMesh& mesh, int index);

// The mesh with every vertex mapped by `target_from_part`.
TriangleMesh Transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& target_from_part);

// Appends `other` to `mesh`, re-indexing its triangles.
void Append(const TriangleMesh& other, TriangleMesh& mesh);

// True when every undirected edge is shared by exactly two triangles with opposite orientation
// (a closed, consistently wound 2-manifold).
bool IsClosedManifold(const TriangleMesh& mesh);

std::ostream& operator<<(std::ostream& os, const TriangleMesh& mesh);
std::ostream& operator<<(std::ostream& os, const AxisAlignedBox& box);

}  // namespace palletlab::cad
