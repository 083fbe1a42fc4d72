// Dataset specs (DESIGN §3.1): a generator name, a seed, a base scene and the generator's
// parameters, expanding to one scene per frame (scenes/scene_generators.h). Generators: the
// thesis's image set (thesis §6.2: every part in one to three stable positions × 8 turns of 45°),
// random pallets, one-axis stress sweeps, and an explicit list of scene files. JSON is read
// strictly (scenes/json_reader.h): unknown keys are errors naming the file and the JSON path.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "scenes/default_rig.h"
#include "scenes/scene.h"

namespace palletlab::scenes {

// The thirteen DIAC-like catalogue parts (cad/part_catalogue.h), the parts of the thesis's data
// set (§6.2 used the DIAC parts).
std::vector<std::string> DiacPartNames();
// The seven Soma-cube pieces (thesis §7.6).
std::vector<std::string> SomaPartNames();

// thesis §6.2: each part in each of its likely stable positions, turned about a fixed point.
struct ThesisProtocolOptions {
  // Catalogue parts, in frame order. Default: DiacPartNames().
  std::vector<std::string> parts = DiacPartNames();
  // Stable positions (stable poses up to the part's symmetry, scenes/footprint.h) less likely
  // than this are not used, except each part's most likely one (the thesis used "only realistic
  // positions"). Default 0.08, in the gap between the catalogue's position probabilities 0.049
  // and 0.101: 28 positions on the 13 DIAC-like parts, 224 frames (the thesis: 25 series, 200
  // pairs). In [0, 1].
  double min_pose_probability = 0.08;
  // At most this many positions per part, the most likely ones (thesis: one to three). >= 1.
  int max_poses = 3;
  // Turns per pose, yaw_step_deg apart, starting at yaw 0 (thesis: 8 × 45°). >= 1.
  int yaw_steps = 8;
  double yaw_step_deg = 45.0;
  // The fixed point the part turns about (its centre of mass above it), pallet plane, mm.
  Eigen::Vector2d centre_xy_mm = Eigen::Vector2d::Zero();

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

struct WeightedPart {
  std::string part;     // catalogue name
  double weight = 1.0;  // relative frequency, > 0
};

// Every catalogue part (cad::CatalogueNames()) with weight 1.
std::vector<WeightedPart> EveryCataloguePart();

// Random pallets: several parts in random stable poses and yaws, footprints disjoint.
struct RandomPalletOptions {
  int frames = 20;  // number of frames, >= 0
  // Parts to draw from, with weights. Default: every catalogue part, weight 1.
  std::vector<WeightedPart> parts = EveryCataloguePart();
  int min_parts = 5;  // parts per frame, uniform in [min_parts, max_parts]; 1 <= min <= max
  int max_parts = 12;
  // A stable position (scenes/footprint.h) is drawn by its probability among those at least
  // this likely (always including the most likely), then one of its poses uniformly. In [0, 1].
  double min_pose_probability = 0.02;
  // Smallest distance between two footprints of parts not in contact, mm. >= 0.
  double min_gap_mm = 2.0;
  // When true, each part after the first is, with probability touching_probability, slid
  // towards its nearest neighbour until the footprints touch (gap 0): parts in contact.
  bool allow_touching = false;
  double touching_probability = 0.5;  // in [0, 1]
  // Parts lie in this rectangle centred on the origin (clipped to the pallet), at least
  // edge_margin_mm inside it, mm. Default 250 × 250: the region the default rig sees whole
  // (scenes/default_rig.h region_mm).
  Eigen::Vector2d region_mm = Eigen::Vector2d(250, 250);
  double edge_margin_mm = 2.0;  // >= 0
  // A slotted pallet (thesis §3.4, the pallet's plan) when both are positive: rows × cols equal
  // slots tile the region, each part lies inside its own slot, and the slots are written into
  // the scene's pallet. 0 × 0: free placement.
  int slot_rows = 0;
  int slot_cols = 0;
  // Random placements tried per part before the frame gets fewer parts (logged). >= 1.
  int max_attempts_per_part = 200;

  void Check() const;
};

// Sweep axes: what one frame changes relative to the base scene, and what its value means.
//  occlusion        offset of an occluding box from the target part along world x, mm; the box
//                   stands on the cameras' side (−y) of the part, just clear of its footprint
//  light_intensity  factor on the radiance of every non-ambient light
//  light_direction  angle of every non-ambient light about the vertical through the origin, deg
//  tube_count       number of tubes (copies of the base's first tube, spaced tube_spacing_mm
//                   across its axis, centred), replacing the base's tubes
//  roughness        GGX roughness of the parts' material
//  metalness        in [0, 1]: the conductor's complex index of refraction blended linearly from
//                   a dielectric's (1.5 + 0i) to the material's own
//  sensor_noise     read noise σ of the sensor, electrons
//  baseline         rig baseline, mm (rig rebuilt by DefaultRig with `rig`)
//  distance         rig distance to the pallet centre, mm (rig rebuilt by DefaultRig with `rig`)
std::vector<std::string> SweepAxisNames();

// A sweep over one axis from the base scene, whose parts are the swept parts.
struct SweepOptions {
  std::string axis = "occlusion";  // one of SweepAxisNames()
  // The values, one frame each. When empty, `steps` values from `from` to `to` inclusive.
  std::vector<double> values;
  double from = 0.0;
  double to = 0.0;
  int steps = 0;  // >= 0; 1 gives just `from`
  // occlusion: which base part the occluder crosses (index into base.parts), the occluder box
  // size (x across, y thickness, z height) and its clearance from the part's footprint, mm.
  int target_part = 0;
  Eigen::Vector3d occluder_size_mm = Eigen::Vector3d(20, 20, 80);
  double occluder_gap_mm = 5.0;
  // tube_count: distance between neighbouring tubes, mm.
  double tube_spacing_mm = 300.0;
  // roughness, metalness: the material varied, "" = the default material of the target part's
  // class; every part of the frame gets the varied material.
  std::string material;
  // baseline, distance: the rig options the swept value overrides.
  DefaultRigOptions rig;

  // The values the sweep takes, in frame order.
  std::vector<double> Values() const;
  void Check() const;
};

// An explicit list of scene files, one frame each.
struct SceneListOptions {
  std::vector<std::string> files;  // scene files; relative paths resolve against base_dir
  // Folder of the spec file (set by ReadDatasetSpecFile; not part of the JSON). Empty: the
  // current directory.
  std::filesystem::path base_dir;
};

struct DatasetSpec {
  // "thesis_protocol", "random_pallet", "sweep" or "scenes".
  std::string generator = "thesis_protocol";
  // With the frame index, the only source of randomness; also the frames' render seed.
  std::uint64_t seed = 1;
  // Rig, lights, sensor, render settings and pallet of every frame (DefaultScene()); for a
  // sweep also its parts.
  Scene base = DefaultScene();
  ThesisProtocolOptions thesis_protocol;
  RandomPalletOptions random_pallet;
  SweepOptions sweep;
  SceneListOptions scenes;

  // Checks the generator name, the options of the generator in use and the base scene's fields.
  void Check() const;
};

std::vector<std::string> GeneratorNames();

// Frame k of `spec` as a user knows it: its scene file for the "scenes" generator, else
// "frame k".
std::string FrameName(const DatasetSpec& spec, int k);

// Built-in specs by name: "thesis_protocol", "soma_protocol" (the Soma pieces, same design),
// "random_pallet" (20 frames of 5–12 parts), "random_pallet_touching", "random_pallet_slotted",
// and "sweep_<axis>" for every axis of SweepAxisNames(). Throws std::invalid_argument naming
// the known names.
DatasetSpec BuiltInDatasetSpec(const std::string& name);
std::vector<std::string> BuiltInDatasetSpecNames();

// Strict JSON. `source` names the text in error messages; relative scene-list paths resolve
// against `base_dir`. Throws std::runtime_error naming the source and JSON path.
DatasetSpec DatasetSpecFromJson(const std::string& text,
                                const std::string& source,
                                const std::filesystem::path& base_dir = {});
DatasetSpec ReadDatasetSpecFile(const std::filesystem::path& file);

// True when `text` is a JSON object with a top-level "generator" key (a dataset spec rather than
// a scene); false for anything else, including text that is not JSON.
bool IsDatasetSpecJson(const std::string& text);
// Writes the generator, seed, base scene and the options block of the generator in use.
std::string DatasetSpecToJson(const DatasetSpec& spec);

std::ostream& operator<<(std::ostream& os, const ThesisProtocolOptions& options);
std::ostream& operator<<(std::ostream& os, const RandomPalletOptions& options);
std::ostream& operator<<(std::ostream& os, const SweepOptions& options);
std::ostream& operator<<(std::ostream& os, const DatasetSpec& spec);

}  // namespace palletlab::scenes
