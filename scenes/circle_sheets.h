// The printed-circle experiment of thesis §4.5.7 (Tables 4-2 and 4-3) as scenes: sheets of
// laser-printed dark disks of known radii lying on the pallet, each sheet "replaced a number of
// times". The thesis gives the radii (14.85 … 34.65 mm, corrected for its printer's 1 % scale),
// the centre-to-centre distances of adjacent circles (39.6 … 79.2 mm, i.e. 0.99 · (2 r + 10 mm)),
// and one sheet: 15 circles of radius 2 cm at 5 cm. It does not give the sheet size, the grid or
// the placements; we choose (and write down here): A4 landscape (297 × 210 mm), a rectangular grid
// with a 15 mm margin (which gives the thesis's 15 circles of radius 19.8 mm), and as many
// placements per radius as make about the thesis's count of circles (2, 3, 4, 6, 6 sheets →
// 48, 45, 48, 36, 36 circles; thesis 46, 43, 48, 36, 36), each placement shifted by up to 8 mm
// and turned by 15° ± 6° about the vertical away from the baseline (see circle_sheets.cpp: a
// grid row along the epipolar lines is ambiguous for stereo).
#pragma once

#include <ostream>
#include <vector>

#include "scenes/default_rig.h"
#include "scenes/scene.h"

namespace palletlab::scenes {

struct CircleSheetOptions {
  // True (printer-corrected) radii, mm, thesis Table 4-3.
  std::vector<double> radii_mm = {14.85, 19.80, 24.75, 29.70, 34.65};
  // Centre-to-centre distance of adjacent circles for each radius, mm, thesis Table 4-2.
  std::vector<double> pitches_mm = {39.6, 49.5, 59.4, 69.3, 79.2};
  // Placements (sheets) per radius.
  std::vector<int> placements = {2, 3, 4, 6, 6};
  Eigen::Vector2d sheet_size_mm = Eigen::Vector2d(297, 210);  // A4 landscape
  double margin_mm = 15.0;  // from the sheet's edge to the nearest disk
  // The rig: the default rig with a region wide enough for the A4 sheet (its 297 mm plus the
  // placement offsets) to stay inside both images.
  double rig_region_mm = 380.0;
  int samples_per_pixel = 16;
  std::uint64_t seed = 4507;  // frame k renders with seed + k

  // Throws std::invalid_argument naming the field: lists of different lengths, non-positive
  // radii, pitches below the diameter, placements < 1, or a grid of no disk.
  void Check() const;
};

// One sheet placement of the experiment.
struct CircleSheetFrame {
  Scene scene;                // the default scene with the rig above and one printed sheet
  int radius_index = 0;       // into CircleSheetOptions::radii_mm
  int columns = 0, rows = 0;  // the grid; disk (c, r) is circles[r * columns + c]
};

// Every placement, radius by radius.
std::vector<CircleSheetFrame> CircleSheetFrames(const CircleSheetOptions& options = {});

std::ostream& operator<<(std::ostream& os, const CircleSheetOptions& options);

}  // namespace palletlab::scenes
