// Ellipses from chain codes (thesis §4.3.3): chain strings are split with the monotone-direction
// grammar (12)/(13), at corners and where a straight run ends tangentially in an arc; the pieces
// are grouped across chains by Takahashi's search (§2.1–2.2, recog/ellipse_search.h); each group
// and each remaining piece gets the algebraic least-squares conic fit of eq. (15) (or OpenCV's
// ellipse-specific fitEllipseDirect, for comparison); ellipses under an RMS-distance threshold
// with enough support are accepted and then merged while the union still fits. Ours (issue 6):
// an arc too short to be accepted, or a search group slightly too loose, seeds a guided completion
// (GrowEllipse) over the low-threshold edge skeleton.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "recog/chain_codes.h"
#include "recog/edges.h"

namespace palletlab::recog {

struct Ellipse2d {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d semi_axes_px = Eigen::Vector2d::Zero();  // (a, b), a ≥ b
  double angle_rad = 0.0;  // of the major axis from +x towards +y (clockwise on screen), [0, π)
  // Conic A x² + B xy + C y² + D x + E y + F = 0 in pixels, unit norm, A + C > 0.
  Eigen::Matrix<double, 6, 1> conic = Eigen::Matrix<double, 6, 1>::Zero();
  double rms_residual_px = 0.0;  // RMS Sampson (first-order geometric) distance of the points
  double arc_coverage = 0.0;     // fraction of the 36 ten-degree sectors holding points
  std::vector<int> chains;       // chains whose points support it (DetectEllipses)
  int point_count = 0;
};

// The ellipse of a conic, or nothing when the conic is no real ellipse.
std::optional<Ellipse2d> EllipseFromConic(const Eigen::Matrix<double, 6, 1>& conic);

// Algebraic least squares of eq. (15) with the x² coefficient fixed to 1, in coordinates centred
// on the points and scaled to unit RMS radius (for conditioning). Nothing for fewer than 6
// points or a conic that is not an ellipse. Fills residual and coverage for `points_px`.
std::optional<Ellipse2d> FitEllipseAlgebraic(const std::vector<Eigen::Vector2d>& points_px);

// The same through cv::fitEllipseDirect (Fitzgibbon's ellipse-specific fit, numerically stable).
std::optional<Ellipse2d> FitEllipseDirect(const std::vector<Eigen::Vector2d>& points_px);

// Fills rms_residual_px and arc_coverage of `ellipse` for the given points.
void EvaluateEllipse(const std::vector<Eigen::Vector2d>& points_px, Ellipse2d& ellipse);

// Splits a Freeman string with grammars (12) (clockwise) and (13) (counter-clockwise): from the
// start, the longest prefix in which the direction only moves monotonically through the
// sixteen directions (one code, or two neighbouring codes alternating), the piece taken after the
// longer of the two; repeated on the rest. Returns the pieces as [first, last] pixel index
// ranges of the chain (a string of n codes has n + 1 pixels; consecutive pieces share a pixel).
std::vector<std::pair<int, int>> SplitByDirectionGrammar(const std::string& freeman);

// Cuts straight runs off the ends of a point sequence (a piece of a chain): a run from an end
// whose points lie within tolerance_px of its chord and that holds at least min_straight_points
// points becomes its own part when the rest holds as many. A cylinder's silhouette line meets the
// ellipse of its end face tangentially, so the direction grammar and the corner cut keep the two
// in one piece; this separates them. Returns [first, last] index ranges, in order, disjoint,
// covering the sequence.
std::vector<std::pair<int, int>> SplitStraightEnds(const std::vector<Eigen::Vector2d>& points_px,
                                                   double tolerance_px,
                                                   int min_straight_points);

enum class EllipseFitMethod { kAlgebraic, kDirect };

struct EllipseOptions {
  EllipseFitMethod method = EllipseFitMethod::kAlgebraic;  // thesis: algebraic (15)
  // Acceptance threshold on the RMS Sampson distance per point, pixels (the thesis tuned its
  // threshold on images and gives no value).
  double max_rms_px = 0.45;
  int min_points = 12;  // pieces with fewer pixels are not fitted alone
  double min_semi_minor_px = 3.0;
  double max_semi_major_px = 2000.0;
  double min_arc_coverage = 0.25;  // an accepted ellipse must be seen over this fraction
  // ... and hold at least this many points per pixel of its perimeter (edge pixels are about one
  // per pixel of arc): pairs of short noise pieces fit small ellipses they barely touch.
  double min_support_fraction = 0.4;
  // Pieces this close to a straight line (max distance, pixels) are lines, not ellipses.
  double min_line_deviation_px = 1.0;
  // Besides the grammar, pieces are cut at corners: where the direction turns by more than
  // corner_angle_rad between the chords corner_arm_px pixels back and ahead (a convex shape of a
  // straight line and an arc obeys the grammar; the merge step rejoins false cuts on small
  // circles).
  double corner_angle_rad = 0.7;
  int corner_arm_px = 4;
  bool merge = true;           // merge ellipses (and unaccepted arcs) while the union fits
  int min_segment_points = 6;  // shorter pieces are dropped
  int end_trim_points = 1;     // points dropped at both ends of a piece (see SegmentChains...)
  // Straight ends of pieces are cut off (SplitStraightEnds) with this chord tolerance and length.
  bool split_straight_ends = true;
  double straight_tolerance_px = 0.5;
  int min_straight_points = 10;
  // Group pieces across chains with Takahashi's search (recog/ellipse_search.h) before merging;
  // its parameters: U (tests), k, σ and the neighbourhood gap.
  bool search = true;
  int64_t search_budget_tests = 20000;
  double search_budget_ratio = 0.5;
  double search_quantisation_px = 1.0;
  double search_max_gap_px = 20.0;
  bool search_seed_any_segment = true;  // EllipseSearchOptions::seed_any_segment
  // Fit to sub-pixel edge locations. The thesis fits pixel centres (the sub-pixel location is
  // biased on curved edges), but on our drawn tests the sub-pixel points halve the centre error
  // of partly occluded circles (0.68 px with pixel centres in DetectEllipses tests), so on.
  bool use_subpixel = true;
  // Guided completion (ours, issue 6; GrowEllipse): an ellipse fitted to an arc too short to be
  // accepted (coverage or support too low) predicts where the rest of its outline lies; the edge
  // skeleton pixels within grow_band_px of the prediction whose gradient lies within
  // grow_max_angle_rad of the ellipse's normal are collected and refitted, grow_iterations times.
  // The skeleton keeps every zero crossing above EdgeOptions::min_strength, below the chain
  // thresholds: the low-contrast rest of an outline (a dark end face on a dark background) that
  // forms no chain of its own is found where a strong arc predicts it. The result must pass the
  // same acceptance tests as any ellipse.
  bool grow = true;
  double grow_band_px = 1.5;
  double grow_max_angle_rad = 0.35;  // 20°
  int grow_iterations = 10;
  int grow_extend_sectors = 3;  // each iteration looks 30° beyond the support's ten-degree sectors
  double grow_inlier_px = 1.0;  // points farther from a refit are dropped before the next
  double grow_max_rms_px = 0.45;  // max_rms_px of the grown ellipses
  // A grown ellipse rests on weak edges: it must cover this fraction of its outline (as well as
  // min_arc_coverage and min_support_fraction).
  double grow_min_arc_coverage = 0.7;
  int grow_max_seeds = 100;  // loose search groups grown at most (bounds the time)
  // Chain windows (ours, issue 6): windows of window_lengths points slid half a window at a
  // time along every strong chain, across the grammar's and the corners' cuts, seed the guided
  // completion as well, when their fit is plausible and no accepted ellipse explains it. The
  // grammar and the corner cut break a thin ellipse (a tube's end seen from the side) near its
  // tips into pieces that fit no ellipse alone, so nothing else seeds it. At most window_max_seeds
  // distinct fits are grown per image (bounds the time). Measured with the rendered-image options:
  // ellipse recall on the main job's 56 pairs 37.8 → 40.5 %, precision 71.6 → 72.7 %; on thesis224
  // 37.8 → 38.7 %, 74.5 → 73.9 %; 0.4–0.7 ms more per image; recognition unchanged on both.
  bool grow_chain_windows = true;
  std::vector<int> window_lengths = {24, 48};
  int window_max_seeds = 300;
  // Elliptic runs (ours, issue 6 ellipse9; FindEllipticRun): a piece whose own fit fails
  // (no ellipse, semi-axes out of range or RMS above max_rms_px) is cut to its longest run of
  // consecutive points within run_inlier_px of an ellipse fitted to a window of it, when that run
  // fits; the rest become pieces of their own. A chain that follows a rim and then wanders onto
  // another contour without a corner (a flange's rim running into the shadow below it, an end
  // face's outline into a tangent silhouette line) obeys the grammar, so the piece holds both and
  // no ellipse fits it.
  bool split_elliptic_runs = true;
  double run_inlier_px = 1.0;
  // Normal agreement (ours, issue 6): an accepted ellipse needs at least this fraction of its
  // points with the image gradient (at the point's pixel) within normal_max_angle_rad of the
  // ellipse's normal, in either sense. The search and the merge group pieces by position only,
  // so a conic through pieces of different contours (a rim's arc and a silhouette line crossing
  // it) can fit within max_rms_px; its normal then crosses the edges' gradients. The grown
  // ellipses already take only such points (grow_max_angle_rad). 0: off (the thesis).
  double min_normal_agreement = 0.0;
  double normal_max_angle_rad = 0.35;  // 20°

  void Check() const;  // throws std::invalid_argument naming the field
};

// A piece of a chain that may belong to one ellipse.
struct EllipseSegment {
  std::vector<Eigen::Vector2d> points_px;  // sub-pixel locations when use_subpixel
  int chain = 0;                           // index into the chains
  bool straight = false;  // within min_line_deviation_px of a line: no ellipse on its own
};

// The chains split for ellipses: direction grammar, corners, straight ends (SplitStraightEnds);
// pieces shorter than min_segment_points dropped. Order: by chain, then along it.
std::vector<EllipseSegment> SegmentChainsForEllipses(const EllipseOptions& options,
                                                     const std::vector<Chain>& chains,
                                                     const EdgeMap& edges);

// The longest run [first, last] of consecutive points (gaps of up to two outliers bridged) within
// run_inlier_px of an ellipse fitted to a window of the points (the whole, then windows of 3/4,
// 1/2 and 1/3 of them at five positions), refitted to the run: it must hold min_points, fit
// within max_rms_px with semi-axes in range, and lie at least min_line_deviation_px off a line.
// Nothing when no window gives such a run.
std::optional<std::pair<int, int>> FindEllipticRun(const EllipseOptions& options,
                                                   const std::vector<Eigen::Vector2d>& points_px);

// Guided completion of `seed` (see EllipseOptions::grow): the refitted ellipse with its support
// points, or nothing when a refit fails (too few points, no ellipse, RMS above max_rms_px or
// semi-axes out of range). Acceptance (coverage, support) is left to the caller.
std::optional<Ellipse2d> GrowEllipse(const EllipseOptions& options,
                                     const EdgeMap& edges,
                                     const Ellipse2d& seed,
                                     const std::vector<Eigen::Vector2d>& seed_points_px);

// Whether two ellipses' centres and both semi-axes agree within tolerance_px.
bool SimilarEllipses(const Ellipse2d& a, const Ellipse2d& b, double tolerance_px);

// The acceptance tests of a grown ellipse (see EllipseOptions::grow): arc coverage at least
// min_arc_coverage and grow_min_arc_coverage, and at least min_support_fraction points per pixel
// of its perimeter.
bool AcceptsGrownEllipse(const EllipseOptions& options, const Ellipse2d& ellipse);

// Finds ellipses in chains (see the file comment).
std::vector<Ellipse2d> DetectEllipses(const EllipseOptions& options,
                                      const std::vector<Chain>& chains,
                                      const EdgeMap& edges);

std::ostream& operator<<(std::ostream& os, const Ellipse2d& ellipse);

}  // namespace palletlab::recog
