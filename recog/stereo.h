// The stereo stage of the recogniser (thesis §4.4–4.5, DESIGN §4.3 steps 6–7): the 2-D primitives
// of a stereo pair → the observed 3-D wireframe the matcher takes (thesis §5.2): line stereo for
// the straight edges with their connectivity, ellipse stereo for the circles, everything in the
// left camera frame, millimetres. Image coordinates are undistorted first when the cameras have
// lens distortion.
#pragma once

#include <ostream>

#include "recog/circle_stereo.h"
#include "recog/line_stereo.h"
#include "recog/observed_wireframe.h"
#include "recog/primitives.h"
#include "recog/stereo_geometry.h"

namespace palletlab::recog {

struct StereoOptions {
  RegionOfInterest region;  // working volume for lines and circles (§4.4.5, §4.5.6)
  LineStereoOptions lines;
  CircleStereoOptions circles;

  void Check() const;  // throws std::invalid_argument naming the options struct and field
};

struct StereoTimes {
  double undistort_s = 0.0;
  double lines_s = 0.0;
  double circles_s = 0.0;
  double TotalSeconds() const { return undistort_s + lines_s + circles_s; }
};

struct StereoResult {
  ObservedWireframe wireframe;  // left camera frame, mm
  LineStereoResult lines;       // the line stage's details (its vertices and edges are those of
                                // the wireframe)
  StereoTimes times;            // wall-clock seconds of each step (single thread)
};

// The stereo options for parts on a pallet seen by `rig` (whose world frame is the pallet frame,
// as in a dataset's calibration.yml): the thesis's defaults with the region of interest a box of
// 600 × 600 mm around the pallet centre from 10 mm below to 250 mm above its top (the largest
// catalogue part is 150 mm; the box only has to keep out the floor and the far background).
StereoOptions PalletStereoOptions(const scenes::StereoRig& rig);

// PalletStereoOptions for the wireframe matcher, which wants recall more than the accuracy of
// each line: it keeps short segments (min_length_px 0) and near-epipolar lines without corners
// at both ends, and keeps the partners uniqueness rates alike (unique_tie_confidence 0.02: a
// lying shaft's silhouette and highlight edges). The first two rules of the accuracy defaults drop
// lines the matcher needs: a lying cylinder's silhouette lines end at no corner, and short lines
// hold many parts' end faces. On run56b the matcher finds 44 of 56 parts with these settings and 36
// with the accuracy defaults (whose matched end points have p95 1.38 mm against 2.13 mm here).
// Every line is verified against the model within the matcher's scale r, so a less accurate one
// costs little. Uniqueness is by assignment (LineStereoOptions::Uniqueness::kAssignment): on
// run_final it pairs a slot opening beside a face of the same width correctly (46 → 47 of 56
// parts; thesis56 29 → 31, one more wrong).
StereoOptions RecognitionStereoOptions(const scenes::StereoRig& rig);

// Reconstructs the wireframe of a pair from the primitives DetectPrimitives found in the left
// and right images (distorted pixels, as detected).
StereoResult ReconstructStereo(const StereoOptions& options,
                               const StereoCameras& cameras,
                               const ImagePrimitives& left,
                               const ImagePrimitives& right);

// The same, returning the wireframe only.
ObservedWireframe ReconstructWireframe(const StereoOptions& options,
                                       const StereoCameras& cameras,
                                       const ImagePrimitives& left,
                                       const ImagePrimitives& right);

std::ostream& operator<<(std::ostream& os, const StereoOptions& options);

}  // namespace palletlab::recog
