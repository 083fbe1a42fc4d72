// Wireframe recognition models from triangle meshes that carry no exact features (thesis §7.2.3):
// crease edges by dihedral angle, chained between junctions and split at corners; straight runs
// become one line each, runs of short edges that fit a circle become circles (the PDM's circle
// detection and removal of polylines), and features too small to be seen are removed.
// Symmetries are found separately, by matching the model to itself (cad/symmetry_search.h).
#pragma once

#include <ostream>

#include "cad/triangle_mesh.h"
#include "cad/wireframe_model.h"

namespace palletlab::cad {

struct FeatureExtractionOptions {
  // A mesh edge is a crease when the normals of its two triangles differ by more than this, deg.
  // 30°: catalogue circles have at least 24 segments (15° between side facets), so tessellated
  // cylinders stay smooth with a factor-2 margin while 45° chamfers and 60° hexagon edges crease.
  double crease_angle_deg = 30.0;
  // Vertices closer than this are one vertex (meshes from files often repeat vertices per
  // triangle), mm.
  double vertex_merge_tolerance_mm = 1e-6;
  // A crease chain turning by more than this at a vertex is split there (a corner), deg. A chain
  // whose segments turn by less is a candidate tessellated curve; a regular polygon turning by more
  // (a hexagon: 60°) is a polygon of lines. Same reasoning as `crease_angle_deg`.
  double corner_angle_deg = 30.0;
  // Consecutive chain segments are merged into one line while every chain vertex lies within this
  // distance of the line, mm.
  double line_tolerance_mm = 0.01;
  // A run of segments is a circle (arc) when every chain vertex lies within
  // circle_tolerance_mm + circle_relative_tolerance × radius of the fitted circle. Tessellation
  // puts the vertices on the true circle, so a tight tolerance still accepts every tessellation.
  double circle_tolerance_mm = 0.02;
  double circle_relative_tolerance = 0.002;
  // An arc needs at least this many chain segments to be fitted as a circle.
  int min_circle_segments = 6;
  // At least this many straight runs in a row, joined without corners and fitting no circle,
  // tessellate a free-form curve (a fillet, a spline edge) and are removed like the PDM's
  // polylines (thesis §7.2.3); 0 keeps them as lines. Two runs (a shallow kink) stay lines.
  int min_polyline_runs = 3;
  // The model holds full circles only (thesis §7.2.2: the recogniser uses entire circles even
  // where only part of one is present). Arcs of one circle are merged; a circle whose arcs span at
  // least this angle in total is kept as its full circle, smaller arcs (fillets) are dropped, deg.
  double min_arc_span_deg = 180.0;
  // Lines shorter than this and circles of smaller diameter are too small to be detected and are
  // removed (thesis §7.2.3), mm.
  double min_feature_length_mm = 2.0;

  // Throws std::invalid_argument naming the field when an option is out of range.
  void Check() const;
};

struct FeatureExtractionResult {
  // Lines and circles in the mesh's frame, mm; `symmetries` holds the identity only.
  WireframeModel model;
  int crease_edges = 0;            // mesh edges found to be creases (after vertex merging)
  int chains = 0;                  // crease chains between junctions, and closed loops
  int lines = 0;                   // lines in `model`
  int circles = 0;                 // circles in `model`
  int arcs_dropped = 0;            // circles spanning less than min_arc_span_deg, dropped
  int polyline_runs_removed = 0;   // straight runs removed as tessellated free-form curves
  int short_features_removed = 0;  // lines and circles below min_feature_length_mm
};

// Extracts the wireframe model of `mesh` (vertices in mm, any frame; result in the same frame).
// The mesh need not share vertices, be closed or be consistently wound; boundary edges of open
// meshes and non-manifold edges count as creases. Degenerate triangles are ignored.
FeatureExtractionResult ExtractWireframe(const FeatureExtractionOptions& options,
                                         const TriangleMesh& mesh);

std::ostream& operator<<(std::ostream& os, const FeatureExtractionResult& result);

}  // namespace palletlab::cad
