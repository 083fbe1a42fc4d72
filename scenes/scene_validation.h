// Physical plausibility of a scene (the scenes issue: impossible values are errors): parts must
// not intersect each other, clutter or the pallet, must rest on the pallet top or on another part
// (thesis §5.7.2: parts lie on the supporting surface), must stay on the pallet and in both
// cameras' views; the cameras must see the pallet and no light may sit inside a solid. Field range
// checks are scenes/scene.h CheckFields; this is the geometric part, on a ResolvedScene.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "scenes/scene.h"
#include "scenes/scene_geometry.h"

namespace palletlab::scenes {

struct SceneValidationOptions {
  // Solids may touch (rest on the pallet or against each other) within this distance without
  // intersecting; a part whose lowest point is within it of z = 0 rests on the pallet, mm.
  // Positive.
  double contact_tolerance_mm = 0.01;
  // Side of the square on the pallet top, centred on the origin (clipped to the pallet), that a
  // camera should see, mm. 200 mm: inside the 250 mm region the default rig is designed to frame.
  // A scene with parts asks instead for the parts' footprint (their x–y box), at most this size
  // and centred on them, so that a close-up rig framed for its parts passes.
  double view_region_mm = 200.0;
  // That square is sampled by view_grid_points × view_grid_points points (corners included), ≥ 2.
  int view_grid_points = 11;
  // Each camera must see (in front of it and inside its image, occlusion ignored) at least this
  // fraction of those points, in (0, 1].
  double min_visible_pallet_fraction = 0.75;
  // Besides the vertices, points on every triangle about this far apart (at most 16 per edge, at
  // least the centroid) are tested for lying inside another solid deeper than the tolerance, mm.
  // Positive. Catches overlaps whose boundary lies in the faces' planes (aligned boxes), where no
  // triangle pair crosses transversally.
  double surface_sample_spacing_mm = 2.0;
  // Every part's centre of mass must project inside both images.
  bool require_parts_in_view = true;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// One thing wrong with a scene: the field at fault ("parts[2]", "rig.left", "lights[0]") and what
// is wrong with it.
struct SceneProblem {
  std::string field;
  std::string message;
};

// Every geometric problem of `scene`, resolved as `resolved` (ResolveScene of the same scene):
//  - parts[i] intersects parts[j] (j < i) or clutter[k]: a pair of their triangles crosses
//    transversally beyond the contact tolerance, or a vertex or a surface sample point of one
//    lies inside the other deeper than the tolerance (containment, and overlaps of aligned faces
//    where no triangles cross);
//  - parts[i] sinks below the pallet top (a vertex below −tolerance);
//  - parts[i] floats: lowest point above the tolerance and touching (within the tolerance) no
//    part or clutter item that reaches lower;
//  - parts[i] hangs off the pallet: a vertex outside the pallet rectangle by more than the
//    tolerance;
//  - clutter[k] intersects the pallet, another clutter item or a part;
//  - rig.left / rig.right: the centre of the region to see (view_region_mm: the pallet centre, or
//    the parts' footprint) behind the camera or outside its image, or too little of the region in
//    the image;
//  - parts[i] is outside the left / right camera's view (its centre of mass is not in the image);
//  - lights[i] lies inside a part, a clutter item or the pallet (point: its centre; tube: points
//    along its axis; rectangle: its centre and corners).
// In the order of this list, by index within each kind.
std::vector<SceneProblem> FindSceneProblems(const SceneValidationOptions& options,
                                            const Scene& scene,
                                            const ResolvedScene& resolved);

// A scene with the name a user knows it by (its file, "frame 3") and its resolution.
struct NamedScene {
  std::string name;
  const Scene* scene = nullptr;
  const ResolvedScene* resolved = nullptr;
};

// Throws std::runtime_error when any of `scenes` has a problem: the counts, then `consequence`
// ("nothing was written"), then the problems, one per line as "name: field: message", at most 20
// (and how many more).
void ValidateScenes(const SceneValidationOptions& options,
                    const std::vector<NamedScene>& scenes,
                    const std::string& consequence);

bool operator==(const SceneProblem& a, const SceneProblem& b);
std::ostream& operator<<(std::ostream& os, const SceneProblem& problem);
std::ostream& operator<<(std::ostream& os, const SceneValidationOptions& options);

}  // namespace palletlab::scenes
