// Takahashi's time-bounded search for the sets of curve segments that form one ellipse (can
// paper §2.1–2.2): segments sorted by length, a recursive search where level n may spend
// U·k^(n−1) (so the whole search is bounded by U/(1−k)), and a set is valid when its
// least-squares conic is an ellipse and every point lies between the larger and the smaller
// ellipse within the quantisation error σ. The budget counts validity tests, not seconds, so
// that results do not depend on the machine.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <ostream>
#include <vector>

#include "recog/ellipse_fit.h"

namespace palletlab::recog {

struct EllipseSearchOptions {
  // U: validity tests the top level may spend (the paper's time limit, in tests).
  int64_t top_level_budget_tests = 20000;
  double budget_ratio = 0.5;     // k, 0 < k < 1: each level gets k times its parent's budget
  double quantisation_px = 1.0;  // σ: half-width of the band between smaller and larger ellipse
  int min_segment_points = 5;    // shorter segments are not searched
  double min_semi_minor_px = 3.0;
  double max_semi_major_px = 2000.0;
  // Neighbourhood restriction (ours, not the paper's: it searched small images): a segment may
  // join a set only when its bounding box lies within this many pixels of the set's bounding box.
  // Without it every pair of segments in the image is tested, which on a 512 × 512 image with a
  // few hundred segments spends the whole budget on impossible pairs. 0: no restriction.
  double max_gap_px = 0.0;
  // Ours: the paper extends only valid sets, so a segment too short or too straight to be an
  // ellipse alone (a piece of a small noisy circle: the conic of 10–20 points is as often a
  // hyperbola) starts nothing, and an ellipse made only of such pieces is never found. With
  // this, every segment seeds a search of its neighbours (at budget k·U, as a valid one); a set
  // is still recorded only when valid.
  bool seed_any_segment = false;

  void Check() const;  // throws std::invalid_argument naming the field
};

struct EllipseCandidate {
  std::vector<int> segments;  // indices into the input
  Ellipse2d ellipse;
};

struct EllipseSearchResult {
  std::vector<EllipseCandidate> candidates;  // every valid set found, in search order
  std::vector<EllipseCandidate> ellipses;    // maximal valid sets, disjoint, most points first
  int64_t tests_used = 0;
  bool budget_exhausted = false;  // a level stopped on its budget before trying every segment
};

// Searches ellipses among `segments_px` (each a list of points in pixels, e.g. the pieces of
// SplitByDirectionGrammar or of a line fit). Uses the conic a x² + h xy + b y² + d x + e y = 1
// fitted by least squares in coordinates centred on the set's points.
EllipseSearchResult SearchEllipses(const EllipseSearchOptions& options,
                                   const std::vector<std::vector<Eigen::Vector2d>>& segments_px);

// The paper's validity test of one point set (exposed for tests): the fitted conic is an
// ellipse and every point lies between the ellipses with semi-axes a ± σ and b ± σ.
std::optional<Ellipse2d> ValidEllipse(const EllipseSearchOptions& options,
                                      const std::vector<Eigen::Vector2d>& points_px);

std::ostream& operator<<(std::ostream& os, const EllipseCandidate& candidate);

}  // namespace palletlab::recog
