// The world model of one stereo frame (DESIGN §3.1): the pallet, the parts
// placed on it, clutter, lights, the stereo rig, the sensor and the render
// settings. Lengths in mm, angles in degrees where a person writes them
// (yaw_deg, ...), in the world frame of DESIGN §2 (origin at the centre of the
// pallet top, z up). Every field's default is the value a missing JSON key
// takes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "scenes/material.h"
#include "scenes/stereo_rig.h"

namespace palletlab::scenes {

// A marked place on the pallet where a part is expected (the pallet's plan,
// thesis §3.4): a painted rectangle outline, not geometry.
struct PalletSlot {
  Eigen::Vector2d centre_mm = Eigen::Vector2d::Zero();
  Eigen::Vector2d size_mm = Eigen::Vector2d(60, 60);
  double yaw_deg = 0.0;
};

// The supporting surface (thesis §5.7.2): a slab whose top is the plane z = 0,
// centred at the world origin.
struct Pallet {
  Eigen::Vector2d size_mm = Eigen::Vector2d(400, 400);  // extent of the top, x by y
  double thickness_mm = 20.0;
  std::string material = "pallet";
  std::vector<PalletSlot> slots;
};

// One part on the pallet. Exactly one of `part` (a catalogue name) and
// `mesh_file` is set. The pose is `world_from_part` when given, else the stable
// resting pose `stable_pose` (index into the part's stable poses, most probable
// first) turned by `yaw_deg` about +z and put at `xy_mm`.
struct PlacedPart {
  std::string part;               // catalogue name, e.g. "l_bracket"
  std::string mesh_file;          // a mesh file instead (relative to the scene file's folder)
  double mesh_scale_to_mm = 1.0;  // for mesh_file: factor from file units to mm
  std::string material;           // "" = the default for the part's material class
  std::optional<Eigen::Isometry3d> world_from_part;
  int stable_pose = 0;
  double yaw_deg = 0.0;
  Eigen::Vector2d xy_mm = Eigen::Vector2d::Zero();
};

enum class ClutterShape { kBox, kCylinder };

// An object that is not to be recognised (distractor, occluder): a box (size x,
// y, z) or a cylinder (size x = diameter, z = height), centred on its local
// origin.
struct ClutterItem {
  ClutterShape shape = ClutterShape::kBox;
  Eigen::Vector3d size_mm = Eigen::Vector3d(50, 50, 50);
  Eigen::Isometry3d world_from_item = Eigen::Isometry3d::Identity();
  std::string material = "black";
};

// A dark disk printed on a sheet, in the sheet's frame (x, y on its printed face), mm.
struct PrintedCircle {
  Eigen::Vector2d centre_mm = Eigen::Vector2d::Zero();
  double radius_mm = 20.0;
};

// A flat sheet of paper with dark disks printed on it (thesis §4.5.7: "drawings of circles
// obtained using a drawing program and a laser printer", Tables 4-2 and 4-3): a thin box of
// size_mm × thickness_mm whose printed face is the paper material with the ink material inside
// the disks. Sheet frame: origin at the centre of the printed face, x, y along its sides (size
// x by y), z out of the printed face. The pose is world_from_sheet when given, else the sheet
// lies printed face up on the pallet (face at z = thickness_mm), centred at xy_mm, turned by
// yaw_deg about +z. Not a part: it is rendered and occludes, and its circles are feature truth.
struct PrintedSheet {
  Eigen::Vector2d size_mm = Eigen::Vector2d(297, 210);  // A4 landscape
  double thickness_mm = 0.1;
  std::optional<Eigen::Isometry3d> world_from_sheet;
  Eigen::Vector2d xy_mm = Eigen::Vector2d::Zero();
  double yaw_deg = 0.0;
  std::string paper_material = "paper";
  std::string ink_material = "black";
  std::vector<PrintedCircle> circles;
};

// The sheet's pose (see PrintedSheet).
Eigen::Isometry3d WorldFromSheet(const PrintedSheet& sheet);

enum class LightType { kRectangle, kTube, kPoint, kAmbient };

// A light. Rectangle: centre `position_mm`, emitting on the side of `normal`,
// edges along `axis` (length size_mm.x) and normal × axis (size_mm.y). Tube
// (fluorescent tube, thesis §4.2.1): a cylinder of `radius_mm` and `length_mm`
// along `axis` through `position_mm`. Point: a small sphere of `radius_mm` at
// `position_mm` (the calibration LED, thesis §4.6). Ambient: a uniform
// environment. Radiance is emitted radiance (rectangle, tube, sphere, ambient)
// in linear units that the sensor's exposure maps to grey values.
struct Light {
  LightType type = LightType::kRectangle;
  Eigen::Vector3d position_mm = Eigen::Vector3d(0, 0, 1200);
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitZ();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  Eigen::Vector2d size_mm = Eigen::Vector2d(600, 100);
  double radius_mm = 13.0;  // tube: T8 fluorescent tube radius; point: sphere radius
  double length_mm = 1200.0;
  Eigen::Vector3d radiance = Eigen::Vector3d::Constant(1.0);
};

// The camera sensor (DESIGN §4.2): photons to 8-bit grey (or RGB) values.
struct Sensor {
  // Upper limits of the checks (scenes::CheckScene): far beyond any camera (full wells hold up to
  // some 10⁶ electrons; a defocus of 100 px blurs a 512-pixel image to nothing), and low enough
  // that the Poisson draw of the shot noise stays within its 64-bit integer range and the blur's
  // kernel within memory.
  static constexpr double kMaxFullWellElectrons = 1e9;
  static constexpr double kMaxDefocusBlurPx = 100.0;

  double exposure = 1.0;  // scales scene radiance to expected electrons / full_well
  double full_well_electrons = 10000.0;
  bool shot_noise = true;             // Poisson photon noise
  double read_noise_electrons = 5.0;  // Gaussian, σ
  double gain = 1.0;                  // multiplies the digital value before clipping
  int bits = 8;                       // quantisation; the files are 8-bit
  bool rgb = false;                   // grey by default (thesis: 8-bit grey)
  double defocus_blur_px = 0.0;       // Gaussian σ of defocus, px; 0 = sharp
  double vignetting = 0.0;            // relative fall-off at the image corner, [0, 1)
};

struct RenderSettings {
  int samples_per_pixel = 16;
  int max_depth = 5;             // path length in bounces
  int roulette_start_depth = 3;  // Russian roulette from this many bounces on
  std::uint64_t seed = 1;        // with the frame index, the only source of randomness
  // Path regularisation against caustic fireflies (white speckles on the floor around metal:
  // diffuse floor → glossy metal → light paths, which few of 16 samples find and then with a
  // huge weight). After a path's first diffuse (or rough: GGX α ≥ this) vertex, every later
  // vertex's GGX α is raised to at least this value, as production renderers' "filter glossy" /
  // path regularisation (Kaplanyan & Dachsbacher 2013) do: the caustic is blurred into a glow
  // that light sampling finds, energy is nearly kept, and what the camera sees directly or in
  // a first reflection is unchanged. 0 = off (unbiased); at most 1.
  double regularise_roughness = 0.5;
  // Clamp of indirect light (light reached after the first scattering vertex): the largest
  // colour component of one such contribution, radiance (1 = full scale of the sensor at
  // exposure 1, so one clamped sample of 16 adds at most 16 grey levels); larger ones are
  // scaled down, which loses energy. 0 = off. Together with the regularisation, on the thesis
  // protocol's metal parts at 16 spp: fireflies (pixels > 32 grey levels above a 256-spp
  // unbiased reference) 191 → 0 and 419 → 54 per 128² crop, RMS noise 8.8 → 5.4 and
  // 13.7 → 9.5 grey levels, mean grey level 1.3–2.0 % darker than the unbiased reference.
  double indirect_clamp = 1.0;
  // Light through smooth glass. A path tracer lights what lies under glass only through paths
  // that refract through every wall and then happen to reach a light (caustic paths): light
  // sampling cannot aim through a refracting surface, so 16 samples leave the pallet under a
  // glass tube, and with it the tube's whole inside, black but for speckles. With this on,
  // shadow rays, and paths after their first diffuse or glossy vertex, pass straight through
  // smooth glass, attenuated by each wall's Fresnel transmittance (as renderers' "transparent
  // shadows" / "caustics off"): what the camera sees through glass is still refracted, and a thin
  // wall displaces light by a fraction of its thickness, but the focusing of light by thick
  // glass (caustics) is lost. Off: unbiased, but dark and speckled at 16 spp.
  bool straight_through_glass = true;
  // Smooth shading (sim/shading_normals.h): opaque surfaces are shaded with normals interpolated
  // over each triangle from its corners (the mean of the faces around a vertex within 30° of the
  // triangle's), so that a tessellated cylinder reflects a light as a curved surface does, not as
  // a row of flat facets with a hard-edged stripe on one of them. The geometry is the facets'
  // (depth, masks, silhouettes and shadows are unchanged), and glass keeps its facets. false
  // shades every facet with its own normal.
  // Default false, for now: the recogniser was tuned on the faceted renders, and on thesis224
  // rendered smooth it finds 205 / 2 / 17 (correct / incorrect / none) instead of 213 / 1 / 10,
  // six of the eight lost frames spools (session 15; the 2-D stage's own figures hardly move:
  // line recall 70.2 % either way, ellipse recall 42.8 → 41.4 %). The example scenes of
  // scenes/examples/ turn it on.
  bool smooth_shading = false;
  // Adaptive sampling: after samples_per_pixel samples everywhere, a pixel whose Monte Carlo
  // noise is high gets further samples, a whole multiple of samples_per_pixel stratified as a set
  // of their own (as the first are: light choice, and pixel area and first BSDF sample when their
  // number is a square), up to adaptive_max_samples_per_pixel in all: as many as bring σ / √n to
  // adaptive_noise_grey, σ the per-sample standard deviation of the grey level (grey levels of
  // the sensor at its exposure and gain) estimated from the first samples and averaged (as a
  // variance) over the pixel's 3 × 3 neighbourhood. That estimate ignores the stratification,
  // which makes the first 16 samples' mean several times better than σ / 4 on the diffuse
  // pallet: hence the high default target, which only the highlights and glossy reflections of
  // metal exceed.
  // Measured with `palletlab bench render` (thesis_protocol frame 0, a metal block, 16 spp):
  // off, RMS noise 10.17 grey levels over the part and 4.44 over the crop around it, 2.05 CPU-s
  // per pair; with these defaults 3.90 and 2.32, 2.31 CPU-s (16.9 samples per pixel on
  // average); a uniform 32 spp gives 5.97 and 2.80 at twice the time. The neighbourhood average
  // also keeps a pixel's count from depending only on its own first samples, which would bias it
  // towards them. The image stays independent of threads and tiles: the counts are decided once
  // the whole first pass is done. Off when adaptive_max_samples_per_pixel <= samples_per_pixel.
  int adaptive_max_samples_per_pixel = 128;
  double adaptive_noise_grey = 10.0;
};

struct Scene {
  Pallet pallet;
  std::vector<PlacedPart> parts;
  std::vector<ClutterItem> clutter;
  std::vector<PrintedSheet> printed_sheets;
  std::vector<Light> lights;
  StereoRig rig;
  Sensor sensor;
  RenderSettings render;
  std::map<std::string, Material> materials;  // scene-defined materials by name
};

// Range checks of single fields (sizes positive, counts in range, unit vectors,
// known materials): throws std::invalid_argument naming the field. Geometric
// checks that need the parts' meshes are in scenes/scene_validation.h.
void CheckFields(const Scene& scene);

// The built-in default scene: the default rig, a grey pallet, two fluorescent
// tubes above it and weak ambient light, no parts.
Scene DefaultScene();

std::ostream& operator<<(std::ostream& os, const Scene& scene);

}  // namespace palletlab::scenes
