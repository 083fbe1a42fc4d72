// Line-based stereo (thesis §4.4): every pair of left and right image segments that meets the
// constraints of §4.4.5 (epipolar bands overlap, polarity sign, region of interest) is
// reconstructed — by crossing the two back-projected planes with end points from averaged
// projections and confidence E (eq. 19), or, for near-epipolar lines, from the end-point rays
// (eq. 20), kept only when both ends lie at corners seen alike in both views; the best partner
// both ways is kept (uniqueness); then the connectivity of the 2-D junction graphs is restored
// in 3-D (continuity), giving a graph of 3-D vertices and edges.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

#include "recog/line_fit.h"
#include "recog/observed_wireframe.h"
#include "recog/stereo_geometry.h"

namespace palletlab::recog {

struct LineStereoOptions {
  // Epipolar constraint: the epipolar bands swept by the two segments (their extents in epipolar
  // row) must overlap, allowing this margin, pixels (the thesis gives no value).
  double epipolar_margin_px = 2.0;
  // Both image segments of a pair must be at least this long, pixels (the thesis gives no value).
  // A short segment's direction is ill-determined — on rendered images the last pixel or two at
  // each end bend into the corner rounding — so the plane through it, and the 3-D line, tilt;
  // on run56b, pairs with a segment under 15 px had a quarter of the matched end points but
  // half of those more than 1.5 mm off.
  double min_length_px = 15.0;
  // Pairs whose image lines make a smaller angle than this with the epipolar lines (the smaller
  // of the two views) use the end-point method of §4.4.4, radians (the thesis gives no value;
  // 8°, where the plane crossing's error from 0.1 px of line noise equals the end-point method's
  // error from about 1 px of end-point noise).
  double near_epipolar_angle_rad = 0.1396;
  // Largest confidence value E (eq. 19) accepted for the plane-crossing method; E = 0.5 is, e.g.,
  // both end points off by half the left segment's length (the thesis gives no value).
  double max_plane_e = 0.5;
  // Largest E_p (eq. 20) accepted for the end-point method: (d1² + d2²) / l², so 0.01 is a ray
  // gap of 7 % of the edge length at each end (the thesis gives no value).
  double max_endpoint_e = 0.01;
  // End-point method: the two image segments' lengths may differ at most this, relative to the
  // longer (its rays always nearly meet, so E_p alone cannot tell partners apart).
  double max_endpoint_length_difference = 0.25;
  // How plane-crossing pairs are accepted and where their end points go. kAverage (thesis,
  // Fig. 4-10): E ≤ max_plane_e, end points midway between corresponding projections, one
  // partner per segment. kOverlap: accept when the projections overlap along the 3-D line by
  // at least min_overlap of the shorter one, end points at the ends of the overlap (where both
  // views see the edge), and a segment may have several partners along disjoint parts of it —
  // for 2-D stages that split one edge into different pieces in the two images.
  enum class EndPoints { kAverage, kOverlap };
  EndPoints end_points = EndPoints::kAverage;
  double min_overlap = 0.5;
  // Sign constraint: a light-to-dark transition does not match a dark-to-light one (segments of
  // polarity 0, e.g. the links of BuildLineGraph, match either).
  bool use_polarity = true;
  // Uniqueness: keep a pair only if each segment is the other's best partner (highest
  // confidence); with EndPoints::kOverlap, pairs in order of E (eq. 19) unless they share more
  // than a fifth of a segment with a pair already kept.
  bool unique = true;
  // With EndPoints::kAverage, a pair whose confidence is within this of the best of both its
  // segments is kept too: uniqueness cannot choose between partners it rates alike — e.g. a
  // lying shaft's silhouette line and the edge of its highlight strip, both as long as the
  // left segment and of the same polarity (both E ≈ 0) — and picking one by chance drops the
  // right pair as often as not; the matcher verifies every line. 0 (thesis): only the best pair.
  double unique_tie_confidence = 0.0;
  // With EndPoints::kAverage, how uniqueness pairs the segments. kMutualBest (thesis): each
  // segment's best partner, kept when the choice is mutual. kAssignment: the one-to-one pairing
  // of largest total confidence (a maximum-weight bipartite matching). Mutual best fails on
  // repeated structure along the epipolar lines — two rectangles side by side, e.g. a slot
  // opening next to a face of the same width: one left rectangle pairs with the wrong right one
  // a hair better (confidence 1.000 vs 0.99), taking its partners from the other rectangle,
  // whose left lines are then left without a partner (run_final frame 20: the slot 160 mm above
  // the pallet). The assignment pairs both rectangles, because every segment counts. With
  // kAssignment, unique_tie_confidence keeps a pair outside the assignment when swapping it in
  // (dropping both its segments' assigned pairs, pairing those two partners with each other if
  // they are a candidate) lowers the total by at most unique_tie_confidence.
  enum class Uniqueness { kMutualBest, kAssignment };
  Uniqueness uniqueness = Uniqueness::kMutualBest;
  // Near-epipolar lines only at corners seen alike (thesis §4.4.4: the end-point method "will
  // only work well if both endpoints can be found accurately in both images, for instance at
  // corners"): in ReconstructLines a near-epipolar pair is kept only when each of its ends lies
  // in a junction of both images whose other segments include a left and a right one that form
  // a plane-crossing pair themselves (all constraints above) — the same corner in both views.
  // A free end, one where the edge ends at different lines in the two views (e.g. an occluding
  // contour seen from two sides), or one at a T-junction (two of its segments within 15° of
  // collinear: the edge occluded there) has a disparity unrelated to the edge's depth.
  bool near_epipolar_needs_corners = true;
  // Continuity: end points whose segments meet in a junction of BOTH images become one vertex
  // when at most max_gap_mm apart; in a junction of one image only, when at most
  // max_gap_one_view_mm apart (the thesis gives no values).
  bool restore_continuity = true;
  double max_gap_mm = 5.0;
  double max_gap_one_view_mm = 2.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

// One reconstructed line before continuity: its end points and where they came from. The start
// corresponds to the left segment's start_px.
struct StereoLine {
  Eigen::Vector3d start_mm = Eigen::Vector3d::Zero();  // left camera frame
  Eigen::Vector3d end_mm = Eigen::Vector3d::Zero();
  double e = 0.0;                   // eq. 19 (plane crossing) or eq. 20 (end points)
  double confidence = 1.0;          // 1 − e / (its method's threshold), in [0, 1]
  bool near_epipolar = false;       // reconstructed by the end-point method
  double epipolar_angle_rad = 0.0;  // of the left segment to the epipolar lines
  int left_segment = -1;
  int right_segment = -1;
  bool right_reversed = false;  // the right segment's end_px corresponds to the left's start_px
  // The parts of the image segments the line came from, as fractions along start_px → end_px.
  Eigen::Vector2d left_interval = Eigen::Vector2d(0, 1);
  Eigen::Vector2d right_interval = Eigen::Vector2d(0, 1);
};

struct LineStereoResult {
  std::vector<StereoLine> lines;             // accepted pairs, in left segment order
  std::vector<Eigen::Vector3d> vertices_mm;  // after continuity, left camera frame
  std::vector<ObservedEdge> edges;           // lines[k] became edges[k]
  int candidate_pairs = 0;                   // pairs inside the epipolar bands
  int uncornered_pairs = 0;     // near-epipolar pairs dropped for an end not at a shared corner
  int reconstructed_pairs = 0;  // of those, reconstructed and inside the thresholds
  int joined_ends = 0;          // line end points merged into a shared vertex
};

// The 3-D lines of two line graphs in UNDISTORTED pixels (see UndistortPrimitives).
LineStereoResult ReconstructLines(const LineStereoOptions& options,
                                  const RegionOfInterest& region,
                                  const StereoCameras& cameras,
                                  const LineGraph2d& left,
                                  const LineGraph2d& right);

// One pair, without the uniqueness and continuity steps: nothing when the pair fails a
// constraint (length, bands, polarity, region, thresholds, behind a camera).
std::optional<StereoLine> ReconstructLinePair(const LineStereoOptions& options,
                                              const RegionOfInterest& region,
                                              const StereoCameras& cameras,
                                              const LineSegment2d& left,
                                              const LineSegment2d& right);

std::ostream& operator<<(std::ostream& os, LineStereoOptions::Uniqueness uniqueness);
std::ostream& operator<<(std::ostream& os, const LineStereoOptions& options);
std::ostream& operator<<(std::ostream& os, const StereoLine& line);

}  // namespace palletlab::recog
