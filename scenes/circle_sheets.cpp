#include "scenes/circle_sheets.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace palletlab::scenes {
namespace {

// Offsets and turns of the successive placements of a sheet (mm, degrees).
// The sheet is turned 15° ± 6° from the baseline: a grid row along the epipolar lines would
// make every disk of the row a stereo candidate for every other (a periodic pattern is
// ambiguous along the epipolar line); at 15° the neighbours in a row are a quarter of a pitch off
// the line, outside the epipolar band.
constexpr std::array<std::array<double, 3>, 6> kPlacements = {
    {{0, 0, 15}, {8, -6, 19}, {-8, 6, 11}, {6, 8, 21}, {-6, -8, 13}, {0, 5, 17}}};

int GridCount(double extent_mm, double margin_mm, double radius_mm, double pitch_mm) {
  const double free = extent_mm - 2.0 * margin_mm - 2.0 * radius_mm;
  return free < 0.0 ? 0 : static_cast<int>(std::floor(free / pitch_mm + 1e-9)) + 1;
}

}  // namespace

void CircleSheetOptions::Check() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("CircleSheetOptions::" + what);
  };
  if (radii_mm.empty()) fail("radii_mm must not be empty");
  if (pitches_mm.size() != radii_mm.size() || placements.size() != radii_mm.size())
    fail("radii_mm, pitches_mm and placements must have the same length");
  for (size_t i = 0; i < radii_mm.size(); ++i) {
    if (!(radii_mm[i] > 0.0)) fail("radii_mm must be positive");
    if (!(pitches_mm[i] > 2.0 * radii_mm[i])) fail("pitches_mm must exceed the diameters");
    if (placements[i] < 1 || placements[i] > static_cast<int>(kPlacements.size()))
      fail("placements must lie in [1, 6]");
    if (GridCount(sheet_size_mm.x(), margin_mm, radii_mm[i], pitches_mm[i]) < 1 ||
        GridCount(sheet_size_mm.y(), margin_mm, radii_mm[i], pitches_mm[i]) < 1)
      fail("radii_mm: a disk does not fit on the sheet inside the margin");
  }
  if (!(margin_mm >= 0.0)) fail("margin_mm must be >= 0");
  if (!(rig_region_mm > 0.0)) fail("rig_region_mm must be positive");
  if (samples_per_pixel < 1) fail("samples_per_pixel must be >= 1");
}

std::vector<CircleSheetFrame> CircleSheetFrames(const CircleSheetOptions& options) {
  options.Check();
  Scene base = DefaultScene();
  DefaultRigOptions rig;
  rig.region_mm = options.rig_region_mm;
  base.rig = DefaultRig(rig);
  base.render.samples_per_pixel = options.samples_per_pixel;
  std::vector<CircleSheetFrame> frames;
  for (size_t i = 0; i < options.radii_mm.size(); ++i) {
    const double r = options.radii_mm[i], pitch = options.pitches_mm[i];
    const int columns = GridCount(options.sheet_size_mm.x(), options.margin_mm, r, pitch);
    const int rows = GridCount(options.sheet_size_mm.y(), options.margin_mm, r, pitch);
    PrintedSheet sheet;
    sheet.size_mm = options.sheet_size_mm;
    for (int row = 0; row < rows; ++row) {
      for (int column = 0; column < columns; ++column) {
        // The grid centred on the sheet.
        const Eigen::Vector2d centre((column - 0.5 * (columns - 1)) * pitch,
                                     (row - 0.5 * (rows - 1)) * pitch);
        sheet.circles.push_back({centre, r});
      }
    }
    for (int k = 0; k < options.placements[i]; ++k) {
      CircleSheetFrame frame;
      frame.scene = base;
      frame.scene.render.seed = options.seed + frames.size();
      PrintedSheet placed = sheet;
      placed.xy_mm = Eigen::Vector2d(kPlacements[k][0], kPlacements[k][1]);
      placed.yaw_deg = kPlacements[k][2];
      frame.scene.printed_sheets = {placed};
      frame.radius_index = static_cast<int>(i);
      frame.columns = columns;
      frame.rows = rows;
      CheckFields(frame.scene);
      frames.push_back(frame);
    }
  }
  return frames;
}

std::ostream& operator<<(std::ostream& os, const CircleSheetOptions& options) {
  os << "CircleSheetOptions{radii_mm=[";
  for (size_t i = 0; i < options.radii_mm.size(); ++i) {
    os << (i ? ", " : "") << options.radii_mm[i];
  }
  return os << "], sheet_size_mm=[" << options.sheet_size_mm.transpose()
            << "], margin_mm=" << options.margin_mm << ", rig_region_mm=" << options.rig_region_mm
            << ", samples_per_pixel=" << options.samples_per_pixel << ", seed=" << options.seed
            << "}";
}

}  // namespace palletlab::scenes
