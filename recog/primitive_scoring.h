// Scores the 2-D stage (thesis §4.2.2–4.3.3, DESIGN §4.3 steps 1–4) against the simulator's
// feature ground truth (scenes/feature_truth.h: the visible pieces of every projected model edge,
// the image conic and visible arcs of every model circle): line recall and precision with
// end-point errors, ellipse recall and precision with centre and axis errors, per part and
// overall. Any detector can be scored: lines and ellipses are passed as plain recog types.
//
// Line matching (the choice, written down). A detected segment D and a ground-truth piece G are
// compatible when their directions differ by at most max_line_angle_rad and, over the overlap —
// the part of D whose projection onto G's line falls inside G — both ends of that part of D lie
// within max_line_distance_px of G's line. The overlap length is measured along G.
//  - Recall: the ground-truth pieces longer than min_truth_line_length_px are matched to
//    detections, greedily by overlap length, among compatible pairs whose overlap covers at
//    least min_line_overlap of G. A matched piece is found. Its end-point errors are, for each of
//    G's two ends, the distance to the nearer end of D (both ends pooled into one sample set).
//    With share_line_detections (default) one detection may match several pieces: the ground
//    truth holds near-coincident pieces (a face seen almost edge-on puts two model edges within
//    0.5 px of each other) that no image can tell apart. The strict one-to-one count is kept too.
//    The wording is "a detected segment matches a visible ground-truth segment": one
//    segment, so a piece that several collinear detections cover only together (a line broken
//    by noise into pieces each under min_line_overlap of it) is not found. That count is kept
//    beside it (truth_lines_found_joint: the union of the compatible detections covers at least
//    min_line_overlap of the piece), to show how much of the miss is fragmentation.
//  - Eligibility. The pieces are the visible ones (unoccluded and inside the image, as the
//    renderer's ray casts decide, sim/feature_visibility.h): "longer than 20 px" is applied to
//    each visible piece, not to the whole model edge.
//  - Coverage: the length of eligible G covered by the union of the overlaps of all compatible
//    detections, over their total length (a length-weighted recall that does not need one
//    detection per piece).
//  - Precision: a detection at least min_detected_line_length_px long is true when at least
//    min_line_overlap of its length lies over compatible visible pieces of any length (so a
//    correct detection of a short or split edge is not a false one). With the limb truth given
//    (recog/limb_truth.h), the visible pieces of the silhouette lines of the parts' cylinders
//    count as such pieces too; the count over model edges alone is kept beside it
//    (true_detected_lines_on_edges). Pallet edges and shadows are real image lines but count as
//    false detections, so precision is a lower bound.
//  - Limb recall (with the limb truth): the limb pieces longer than min_truth_line_length_px
//    that one compatible detection covers over at least min_line_overlap of them (one detection
//    may serve several, whatever share_line_detections). Beside line recall, not in it: the issue's
//    lines are the model's. Split by contrast class as line recall is (below).
// Contrast (when the image is given). For each eligible piece, the grey levels are sampled
// bilinearly every pixel along it (3 px kept clear of either end) at ±contrast_offset_px across
// it; its contrast is |median(left − right)| and its noise σ the robust s.d. of one pixel,
// 1.4826 · MAD(left − right) / √2 (at least min_noise_grey). A piece whose contrast is below
// min_contrast_sigma · σ is "not in the image": no detector can see it. The profile across the
// piece also tells where the image's strongest step lies (LineContrast::edge_offset_px). Recall
// over the other pieces is reported beside the overall recall, which counts every eligible piece.
// The "visible" is geometric (unoccluded): the overall recall counts every eligible piece,
// including those with no contrast at all (a part edge over a background of the same grey level,
// a crease between two faces lit alike), which are not physically detectable. Recall is also
// split by contrast class (ContrastClass): none (< min_contrast_sigma σ), weak (below
// strong_contrast_sigma σ) and strong, so a reader sees what is detectable. Ellipse recall is
// split likewise (MeasureEllipseContrast).
// Ellipse matching. A ground-truth circle is eligible for recall when at least
// min_circle_visible_fraction of its parameter range is visible, its full major axis is at
// least min_major_axis_px and its full minor axis at least min_minor_axis_px. The last is a
// choice: a circle seen nearly edge-on (2b < 3 px) is, as an image primitive, a line — its two
// flanks lie closer than the edge detector's smoothing resolves, so no edge chain follows the
// ellipse — and it is excluded from ellipse recall. Such a "thin" circle counts as found as a line
// when a detected segment matches its major axis (centre ± a along it) as a line piece is
// matched; and the recall that counts thin circles as eligible is kept beside the strict one.
// Excluded circles are counted by their first failing test (hidden, small, thin). A detection
// matches a circle when the centres are at most max_centre_error_px apart and both semi-axes agree
// within max(max_axis_error_px, max_axis_error_fraction · semi-axis); eligible circles are matched
// one-to-one greedily by centre error. A detection is true (precision) when it matches any circle
// with a visible arc. The ground-truth conic is in undistorted pixels: exact for the default rig
// (no distortion).
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <numbers>
#include <opencv2/core.hpp>
#include <optional>
#include <ostream>
#include <vector>

#include "recog/ellipse_fit.h"
#include "recog/limb_truth.h"
#include "recog/line_fit.h"
#include "scenes/feature_truth.h"

namespace palletlab::recog {

struct PrimitiveScoringOptions {
  double max_line_distance_px = 1.5;                           // issue 6: within 1.5 px
  double max_line_angle_rad = 5.0 * std::numbers::pi / 180.0;  // issue 6: within 5°
  double min_truth_line_length_px = 20.0;     // issue 6: ground-truth lines longer than 20 px
  double min_line_overlap = 0.5;              // fraction of G (recall) or D (precision) overlapped
  double min_detected_line_length_px = 10.0;  // shorter detections are not counted for precision
  double min_circle_visible_fraction = 0.5;   // issue 6: at least 50 % of the arc visible
  double min_major_axis_px = 20.0;            // issue 6: major axis (2a) at least 20 px
  // Ours: minor axis (2b) at least this, px; a thinner ellipse is a line (see the file comment).
  // 0 counts every circle that passes the other two tests.
  double min_minor_axis_px = 3.0;
  bool share_line_detections = true;  // see the file comment
  double max_centre_error_px = 3.0;
  double max_axis_error_px = 2.0;
  double max_axis_error_fraction = 0.1;
  double contrast_offset_px = 2.0;     // sampling distance either side of a piece
  double min_contrast_sigma = 2.0;     // contrast below this many σ: not in the image
  double min_noise_grey = 0.5;         // floor of σ (8-bit quantisation alone gives 0.29)
  double strong_contrast_sigma = 5.0;  // contrast at least this many σ: a strong edge
  // Ellipses (MeasureEllipseContrast): a perimeter sample is an image edge ON the ellipse when
  // |outside − inside| ≥ min_contrast_sigma σ and the strongest step of its profile lies within
  // max_edge_offset_px of the ellipse; a circle is "edge-supported" when at least
  // min_ellipse_edge_fraction of its perimeter is (0.4: EllipseOptions::min_support_fraction).
  double max_edge_offset_px = 1.0;
  double min_ellipse_edge_fraction = 0.4;

  void Check() const;  // throws std::invalid_argument naming the field
};

// Contrast class of a ground-truth piece (see the file comment); indexes the by-contrast counts.
enum class ContrastClass { kNone = 0, kWeak = 1, kStrong = 2 };
inline constexpr int kContrastClasses = 3;

// What a detector found in one image.
struct DetectedPrimitives {
  std::vector<LineSegment2d> lines;  // only start_px and end_px are used
  std::vector<Ellipse2d> ellipses;   // only centre_px, semi_axes_px and angle_rad are used
  double seconds = 0.0;              // time the detector took on the image
};

// Sums over images; medians come from the pooled samples.
struct PrimitiveCounts {
  int images = 0;
  double seconds = 0.0;
  int truth_lines = 0;        // eligible ground-truth pieces
  int truth_lines_found = 0;  // matched (detections shared per share_line_detections)
  int truth_lines_found_one_to_one = 0;
  int truth_lines_found_joint = 0;  // covered together by compatible detections (file comment)
  // Eligible pieces with contrast ≥ min_contrast_sigma · σ ("in the image") and those found; 0
  // when no image was given to ScorePrimitives.
  int truth_lines_in_image = 0;
  int truth_lines_in_image_found = 0;
  // Eligible pieces and those found (per share_line_detections) by ContrastClass; all 0 when no
  // image was given. Weak + strong = in the image.
  std::array<int, kContrastClasses> truth_lines_by_contrast{};
  std::array<int, kContrastClasses> truth_lines_found_by_contrast{};
  double truth_line_length_px = 0.0;
  double covered_line_length_px = 0.0;
  int detected_lines = 0;       // detections counted for precision (no part: overall only)
  int true_detected_lines = 0;  // of those, over visible ground truth (limbs included if given)
  int true_detected_lines_on_edges = 0;  // of those, over visible model edges
  int truth_limbs = 0;                   // eligible limb pieces; 0 without the limb truth
  int truth_limbs_found = 0;
  // Eligible limb pieces and those found by ContrastClass; all 0 without image or limb truth.
  std::array<int, kContrastClasses> truth_limbs_by_contrast{};
  std::array<int, kContrastClasses> truth_limbs_found_by_contrast{};
  int truth_ellipses = 0;  // eligible circles
  int truth_ellipses_found = 0;
  // Eligible circles and those found by ContrastClass (MeasureEllipseContrast); 0 without image.
  std::array<int, kContrastClasses> truth_ellipses_by_contrast{};
  std::array<int, kContrastClasses> truth_ellipses_found_by_contrast{};
  // Eligible circles that are edge-supported (PrimitiveScoringOptions::min_ellipse_edge_fraction)
  // and those found; 0 without image.
  int truth_ellipses_edge_supported = 0;
  int truth_ellipses_edge_supported_found = 0;
  // Circles not eligible, by the first failing test (see the file comment): visible fraction
  // below min_circle_visible_fraction (degenerate conics, seen exactly edge-on, included), major
  // axis too short, minor axis too short.
  int truth_ellipses_excluded_hidden = 0;
  int truth_ellipses_excluded_small = 0;
  int truth_ellipses_excluded_thin = 0;
  int truth_ellipses_thin_found_as_line =
      0;  // thin circles whose major axis a detected line matches
  // Matched when the thin circles count as eligible too (a separate one-to-one matching).
  int truth_ellipses_with_thin_found = 0;
  int detected_ellipses = 0;  // overall only
  int true_detected_ellipses = 0;
  std::vector<double> end_point_errors_px;  // both ends of each matched line
  std::vector<double> centre_errors_px;     // matched ellipses
  std::vector<double> axis_errors_px;       // both semi-axes of each matched ellipse, |Δ|

  void Add(const PrimitiveCounts& other);
  // Ratios; NaN when the denominator is 0.
  double LineRecall() const;
  double LineRecallOneToOne() const;
  double LineRecallInImage() const;  // recall over the pieces in the image (see the file comment)
  double LineRecallJoint() const;    // counting truth_lines_found_joint
  double LineRecallByContrast(ContrastClass contrast) const;
  double LineCoverage() const;
  double LinePrecision() const;
  double LinePrecisionOnEdges() const;  // counting true_detected_lines_on_edges
  double LimbRecall() const;
  double EllipseRecall() const;
  double EllipseRecallByContrast(ContrastClass contrast) const;
  double EllipseRecallEdgeSupported() const;
  double EllipseRecallWithThin() const;  // counting the thin circles as eligible ellipses
  double EllipsePrecision() const;
  double MillisecondsPerImage() const;
};

// The median of `values` (the mean of the middle two for an even count); NaN when empty.
double Median(std::vector<double> values);

struct LineMatch {
  int instance = 0;  // gt index
  int edge = 0;      // index into InstanceFeatures::lines
  int piece = 0;     // index into ProjectedEdge::segments_px
  int detection = 0;
  double overlap_px = 0.0;
  Eigen::Vector2d end_errors_px = Eigen::Vector2d::Zero();  // at G's start and end
};

// Grey-level contrast across a straight piece of edge (see the file comment).
struct LineContrast {
  double contrast_grey = 0.0;  // |median(left − right)|
  double noise_grey = 0.0;     // σ of one pixel, at least min_noise_grey
  int samples = 0;             // sample pairs inside the image
  // Where the median grey profile across the piece (offsets −4…4 px, step 0.5 px, + along
  // (−u.y, u.x) for u the unit vector start → end) steps most, px: near 0 when the image edge lies
  // on the piece; ±2 or more when e.g. a shadow beside a silhouette puts the image's edge off the
  // model edge.
  double edge_offset_px = 0.0;
  // Ellipses only (MeasureEllipseContrast): fraction of the perimeter samples that are an image
  // edge on the ellipse (see PrimitiveScoringOptions::max_edge_offset_px).
  double edge_fraction = 0.0;
  double Ratio() const { return contrast_grey / noise_grey; }
};

// Contrast across an ellipse: sampled about every pixel of its perimeter at ±contrast_offset_px
// along the normal, contrast_grey is the 75th percentile of |outside − inside| (a circle counted
// for recall is at least half visible, and its hidden part gives no contrast; the absolute value
// because the polarity may change around a rim), and noise_grey the robust s.d. of one pixel from
// the differences of samples about 2 px apart along the two rings (1.4826 · MAD / √2, at least
// min_noise_grey). Pure noise gives about 1.6 σ, below the default min_contrast_sigma.
// The profile across each sample (offsets −4…4 px, step 0.5 px, + outwards) also gives the offset
// of its strongest step: edge_offset_px is the median of those offsets over the samples with
// |outside − inside| ≥ min_contrast_sigma σ (0 when none), and edge_fraction the fraction of all
// samples that have such a contrast with the step within max_edge_offset_px of the ellipse. A
// high contrast with a low edge fraction is an edge NEAR the ellipse: the 75th percentile counts
// a shadow band beside a lying cylinder's end face, whose rim itself is no image edge.
LineContrast MeasureEllipseContrast(const PrimitiveScoringOptions& options,
                                    const cv::Mat& grey,
                                    const Ellipse2d& ellipse);

ContrastClass ClassifyContrast(const PrimitiveScoringOptions& options,
                               const LineContrast& contrast);

// Samples `grey` (CV_8UC1) across the segment start → end (see the file comment). With no
// sample inside the image, contrast 0 and noise min_noise_grey.
LineContrast MeasureLineContrast(const PrimitiveScoringOptions& options,
                                 const cv::Mat& grey,
                                 const Eigen::Vector2d& start_px,
                                 const Eigen::Vector2d& end_px);

// The score of one eligible ground-truth piece, for diagnosis.
struct TruthLineScore {
  int instance = 0;
  int edge = 0;
  int piece = 0;
  double length_px = 0.0;
  std::optional<LineContrast> contrast;  // when the image was given
  bool found = false;                    // per share_line_detections
  bool found_joint = false;              // coverage ≥ min_line_overlap
  double best_overlap = 0.0;  // largest fraction of the piece one compatible detection covers
  double coverage = 0.0;      // fraction covered by the union of compatible detections
  int compatible_detections = 0;
};

// The score of one eligible ground-truth circle, for diagnosis.
struct TruthEllipseScore {
  int instance = 0;
  int circle = 0;
  Ellipse2d ellipse;  // of the ground-truth conic
  double visible_fraction = 0.0;
  std::optional<LineContrast> contrast;  // when the image was given
  bool found = false;
};

// One visible limb piece (recog/limb_truth.h) and whether it was found (eligible ones only).
struct TruthLimbScore {
  int instance = 0;
  int limb = 0;   // index into the instance's ViewLimbs entry
  int piece = 0;  // index into ProjectedLimb::segments_px
  double length_px = 0.0;
  bool eligible = false;  // longer than min_truth_line_length_px
  bool found = false;
  std::optional<LineContrast> contrast;  // of an eligible piece, when the image was given
};

struct EllipseMatch {
  int instance = 0;
  int circle = 0;  // index into InstanceFeatures::circles
  int detection = 0;
  double centre_error_px = 0.0;
  Eigen::Vector2d axis_errors_px = Eigen::Vector2d::Zero();  // |Δa|, |Δb|
};

struct PrimitiveScore {
  PrimitiveCounts overall;
  std::map<int, PrimitiveCounts> by_obj_id;  // recall and errors of each part's features
  std::vector<LineMatch> line_matches;
  std::vector<TruthLineScore> truth_line_scores;  // every eligible piece
  std::vector<TruthLimbScore> truth_limb_scores;  // every visible limb piece
  std::vector<EllipseMatch> ellipse_matches;
  std::vector<TruthEllipseScore> truth_ellipse_scores;  // every eligible circle
  std::vector<bool> line_is_true;     // per detected line (false also when too short to count)
  std::vector<bool> ellipse_is_true;  // per detected ellipse
};

// Scores one image. `truth` and `obj_ids` are indexed by gt index (ViewTruth::features and the
// obj_id of ViewTruth::gt). `grey`, when not empty, is the image (CV_8UC1) the detections come
// from: it gives each piece its contrast. `limbs`, when not empty, is the limb truth of the view
// (ComputeViewLimbs), indexed by gt index as `truth`. Throws std::invalid_argument when their
// sizes differ, the image is not CV_8UC1, or the options are bad.
PrimitiveScore ScorePrimitives(const PrimitiveScoringOptions& options,
                               const scenes::ViewFeatures& truth,
                               const std::vector<int>& obj_ids,
                               const DetectedPrimitives& detected,
                               const cv::Mat& grey = cv::Mat(),
                               const ViewLimbs& limbs = {});

// Fraction of the circle's parameter range that is visible, in [0, 1].
double VisibleFraction(const scenes::ProjectedCircle& circle);

std::ostream& operator<<(std::ostream& os, ContrastClass contrast);
std::ostream& operator<<(std::ostream& os, const PrimitiveCounts& counts);
std::ostream& operator<<(std::ostream& os, const LineMatch& match);
std::ostream& operator<<(std::ostream& os, const EllipseMatch& match);
std::ostream& operator<<(std::ostream& os, const LineContrast& contrast);
std::ostream& operator<<(std::ostream& os, const TruthLineScore& score);
std::ostream& operator<<(std::ostream& os, const TruthLimbScore& score);
std::ostream& operator<<(std::ostream& os, const TruthEllipseScore& score);

}  // namespace palletlab::recog
