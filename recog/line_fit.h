// Straight lines from chain codes (thesis §4.3.2): a least-squares line through the sub-pixel edge
// locations of a chain, split at the point of largest distance until every point is within
// tolerance (Fig. 4-7); then junctions recovered by crossing the fitted lines, disregarding the
// edge pixels of rounded corners and adding the short link between two close parallel lines
// (Fig. 4-8), which gives the 2-D line graph.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <vector>

#include "recog/chain_codes.h"
#include "recog/edges.h"

namespace palletlab::recog {

struct LineFitOptions {
  // A chain is split while a point lies farther than this from its least-squares line, pixels
  // (the thesis gives no value).
  double max_distance_px = 1.0;
  // Points at the ends of a line farther than this from the line refitted without them are
  // corner rounding (Fig. 4-8, top) and are dropped, pixels.
  double trim_distance_px = 0.35;
  // Lines with fewer points or shorter than this are dropped.
  int min_pixels = 6;
  double min_length_px = 5.0;
  // Fit to the sub-pixel edge locations of the edge map (thesis) rather than to pixel centres.
  bool use_subpixel = true;
  // Collinear pieces of one edge — split by a noise spur's junction, a gap in the chain, or a
  // corner-cut — are merged and refitted when their directions differ by at most
  // merge_angle_rad, each one's ends lie within merge_offset_px of the other's line, the gap
  // between them is at most merge_gap_px, their polarities agree, and every point of the union
  // stays within max_distance_px of the refitted line. Not in the thesis, whose images had
  // little noise; on rendered 16-spp images it recovers most edges broken by noise.
  // Lines fitted to weak (hysteresis) chains, Chain::weak, are kept only when merged so into a
  // line of a strong chain.
  bool merge_collinear = true;
  double merge_angle_rad = 0.05;  // 2.9°
  double merge_offset_px = 1.0;
  double merge_gap_px = 5.0;
  // A line of weak chains alone is kept all the same when it is at least weak_min_length_px long
  // and its RMS is at most weak_max_rms_px: noise seldom traces a long straight chain, while a
  // low-contrast edge (a part over a background of nearly its grey level) does. < 0: off.
  double weak_min_length_px = -1.0;
  double weak_max_rms_px = 0.5;

  void Check() const;  // throws std::invalid_argument naming the field
};

struct LineSegment2d {
  Eigen::Vector2d start_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d end_px = Eigen::Vector2d::Zero();
  double rms_px = 0.0;  // RMS distance of the fitted points to the line
  // +1 when the bright side lies to the right of start → end on screen (see Chain::polarity),
  // −1 on the left, 0 unknown (e.g. a link added by BuildLineGraph).
  int polarity = 0;
  // Chain it was fitted to, −1 for a link added by BuildLineGraph; for pieces merged from
  // several chains, the chain of the longest piece.
  int chain_index = -1;
  int first_pixel = 0;  // range [first_pixel, last_pixel] of that chain's pixels fitted
  int last_pixel = 0;
  // How far beyond start_px / end_px, along the line, the corner-rounding points dropped by the
  // fit reached, pixels (≥ 0); BuildLineGraph places a link (Fig. 4-8 bottom) at that reach.
  double start_reach_px = 0.0;
  double end_reach_px = 0.0;

  double LengthPx() const { return (end_px - start_px).norm(); }
};

// Fits lines to every chain (see the file comment); segments run in the chain's order.
std::vector<LineSegment2d> FitLines(const LineFitOptions& options,
                                    const std::vector<Chain>& chains,
                                    const EdgeMap& edges);

struct LineGraphOptions {
  // An end point joins a junction when the crossing of the lines is at most this far from it,
  // pixels (covers the corner rounding of the edge detector).
  double max_gap_px = 6.0;
  // Lines closer than this to parallel are never crossed, radians (15°).
  double min_crossing_angle_rad = 0.2618;
  // Crossings of more than two lines within this radius form one junction, pixels.
  double merge_radius_px = 2.0;
  // Two parallel lines whose ends lie side by side at most this far apart, with no third line
  // crossing both, are joined by a short link line (Fig. 4-8, bottom), pixels.
  double max_link_px = 8.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

struct SegmentEnd {
  int segment = -1;
  int end = 0;  // 0: start_px, 1: end_px
};

struct Junction2d {
  Eigen::Vector2d position_px = Eigen::Vector2d::Zero();
  std::vector<SegmentEnd> ends;  // segment ends meeting here (their points equal position_px)
};

struct LineGraph2d {
  std::vector<LineSegment2d> segments;
  std::vector<Junction2d> junctions;
};

// Recovers the junctions of fitted lines (Fig. 4-8): end points near the crossing of two lines
// move to it; an end near the interior of another line splits that line there (a T); two
// parallel ends side by side get a link line. Segment ends in no junction are free ends.
LineGraph2d BuildLineGraph(const LineGraphOptions& options,
                           const std::vector<LineSegment2d>& segments);

std::ostream& operator<<(std::ostream& os, const LineSegment2d& segment);
std::ostream& operator<<(std::ostream& os, const Junction2d& junction);

}  // namespace palletlab::recog
