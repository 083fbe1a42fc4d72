// Line stereo (thesis §4.4) on exact and noisy images of known 3-D segments seen by the default
// rig: plane crossing, near-epipolar end points, polarity, uniqueness and continuity.
#include "recog/line_stereo.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <utility>

#include "tests/recog/stereo_test_scene.h"
#include "tests/testing/eigen_matchers.h"

namespace palletlab::recog {
namespace {

using palletlab::testing::IsNear;
using testing::DefaultCameras;
using testing::LeftFromWorld;
using testing::ProjectSegment;

// A 60 × 40 × 30 mm box on the pallet, yawed 20°: corners, edges (corner pairs) and, per edge,
// a point on the face beside it that faces the cameras (its bright side).
struct Box {
  std::array<Eigen::Vector3d, 8> corners;  // left camera frame
  std::vector<std::pair<int, int>> edges;
  std::vector<Eigen::Vector3d> bright;
};

Box MakeBox() {
  Box box;
  const Eigen::Isometry3d left_from_box = LeftFromWorld() * Eigen::Translation3d(10, 5, 0) *
                                          Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitZ());
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d in_box((i & 1) ? 30 : -30, (i & 2) ? 20 : -20, (i & 4) ? 30 : 0);
    box.corners[i] = left_from_box * in_box;
  }
  for (int i = 0; i < 8; ++i) {
    for (const int bit : {1, 2, 4}) {
      if (i & bit) continue;
      const int j = i | bit;
      box.edges.emplace_back(i, j);
      // Of the two faces at the edge, the one whose outward normal looks most at the cameras;
      // the bright point lies on it, a step from the edge into the face.
      const Eigen::Vector3d mid = 0.5 * (box.corners[i] + box.corners[j]);
      Eigen::Vector3d best_face_point = mid;
      double best = -1e9;
      for (const int step : {1, 2, 4}) {
        if (step == bit) continue;
        const int fixed = 7 ^ bit ^ step;  // the coordinate constant on this face
        const Eigen::Vector3d into_face = box.corners[i ^ step] - box.corners[i];
        const Eigen::Vector3d outward = (box.corners[i] - box.corners[i ^ fixed]).normalized();
        const double facing = outward.dot(-mid.normalized());
        if (facing > best) {
          best = facing;
          best_face_point = mid + 0.2 * into_face;
        }
      }
      box.bright.push_back(best_face_point);
    }
  }
  return box;
}

LineGraph2d BoxGraph(const StereoCameras& cameras, StereoSide side, const Box& box) {
  LineGraph2d graph;
  std::vector<Junction2d> junctions(8);
  for (size_t e = 0; e < box.edges.size(); ++e) {
    const auto [i, j] = box.edges[e];
    graph.segments.push_back(
        ProjectSegment(cameras, side, box.corners[i], box.corners[j], box.bright[e]));
    junctions[i].ends.push_back({static_cast<int>(e), 0});
    junctions[j].ends.push_back({static_cast<int>(e), 1});
    junctions[i].position_px = graph.segments.back().start_px;
    junctions[j].position_px = graph.segments.back().end_px;
  }
  graph.junctions = junctions;
  return graph;
}

double DistanceToSegment(const Eigen::Vector3d& p,
                         const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

TEST(LineStereo, ExactPairsReconstructExactly) {
  const StereoCameras cameras = DefaultCameras();
  const Box box = MakeBox();
  int plane_crossings = 0;
  for (size_t e = 0; e < box.edges.size(); ++e) {
    const auto [i, j] = box.edges[e];
    const LineSegment2d l =
        ProjectSegment(cameras, StereoSide::kLeft, box.corners[i], box.corners[j], box.bright[e]);
    const LineSegment2d r =
        ProjectSegment(cameras, StereoSide::kRight, box.corners[i], box.corners[j], box.bright[e]);
    const auto line = ReconstructLinePair({}, {}, cameras, l, r);
    ASSERT_TRUE(line.has_value()) << "edge " << e;
    EXPECT_THAT(line->start_mm, IsNear(box.corners[i], 1e-6)) << *line;
    EXPECT_THAT(line->end_mm, IsNear(box.corners[j], 1e-6)) << *line;
    EXPECT_NEAR(line->e, 0.0, 1e-12);
    EXPECT_NEAR(line->confidence, 1.0, 1e-12);
    if (!line->near_epipolar) ++plane_crossings;
  }
  EXPECT_GE(plane_crossings, 8);  // most box edges are far from the epipolar direction
}

TEST(LineStereo, ReversedRightSegmentStillMatches) {
  const StereoCameras cameras = DefaultCameras();
  const Box box = MakeBox();
  const auto [i, j] = box.edges[2];
  const LineSegment2d l =
      ProjectSegment(cameras, StereoSide::kLeft, box.corners[i], box.corners[j], box.bright[2]);
  const LineSegment2d r =
      ProjectSegment(cameras, StereoSide::kRight, box.corners[j], box.corners[i], box.bright[2]);
  const auto line = ReconstructLinePair({}, {}, cameras, l, r);
  ASSERT_TRUE(line.has_value());
  EXPECT_TRUE(line->right_reversed);
  EXPECT_THAT(line->start_mm, IsNear(box.corners[i], 1e-6));
  EXPECT_THAT(line->end_mm, IsNear(box.corners[j], 1e-6));
}

TEST(LineStereo, NearEpipolarPairUsesEndPoints) {
  const StereoCameras cameras = DefaultCameras();
  // A segment along the baseline: its image runs along the epipolar lines in both views.
  const Eigen::Vector3d baseline = cameras.Centre(StereoSide::kRight).normalized();
  const Eigen::Vector3d a = LeftFromWorld() * Eigen::Vector3d(-20, 10, 5);
  const Eigen::Vector3d b = a + 45.0 * baseline;
  const Eigen::Vector3d bright = 0.5 * (a + b) + Eigen::Vector3d(0, 0, -10);
  const LineSegment2d l = ProjectSegment(cameras, StereoSide::kLeft, a, b, bright);
  const LineSegment2d r = ProjectSegment(cameras, StereoSide::kRight, a, b, bright);
  EXPECT_LT(EpipolarAngleRad(cameras, StereoSide::kLeft, l.start_px, l.end_px), 1e-6);
  const auto line = ReconstructLinePair({}, {}, cameras, l, r);
  ASSERT_TRUE(line.has_value());
  EXPECT_TRUE(line->near_epipolar);
  EXPECT_THAT(line->start_mm, IsNear(a, 1e-6));
  EXPECT_THAT(line->end_mm, IsNear(b, 1e-6));
  EXPECT_NEAR(line->e, 0.0, 1e-12);

  // The same pair forced through the plane crossing fails: the two planes coincide.
  const auto crossed =
      ReconstructLinePair(LineStereoOptions{.near_epipolar_angle_rad = 0.0}, {}, cameras, l, r);
  EXPECT_FALSE(crossed.has_value());
}

TEST(LineStereo, ShortSegmentsRejected) {
  const StereoCameras cameras = DefaultCameras();
  // A 6 mm piece of a box edge images at about 11 px: below the default 15 px, above 5 px.
  const Box box = MakeBox();
  const auto [i, j] = box.edges[4];
  const Eigen::Vector3d a = box.corners[i];
  const Eigen::Vector3d b = a + 6.0 * (box.corners[j] - a).normalized();
  const LineSegment2d l = ProjectSegment(cameras, StereoSide::kLeft, a, b, box.bright[4]);
  const LineSegment2d r = ProjectSegment(cameras, StereoSide::kRight, a, b, box.bright[4]);
  ASSERT_LT(std::max(l.LengthPx(), r.LengthPx()), 15.0);
  ASSERT_GT(std::min(l.LengthPx(), r.LengthPx()), 5.0);
  EXPECT_FALSE(ReconstructLinePair({}, {}, cameras, l, r).has_value());
  const auto line = ReconstructLinePair(LineStereoOptions{.min_length_px = 5.0}, {}, cameras, l, r);
  ASSERT_TRUE(line.has_value());
  EXPECT_THAT(line->start_mm, IsNear(a, 1e-6));
  EXPECT_THAT(line->end_mm, IsNear(b, 1e-6));
}

// A near-epipolar edge a → b along the baseline with an edge running down the image from each of
// its ends (a U seen from the front), as a line graph of one view: segment 0 the near-epipolar
// edge, 1 and 2 the edges from a and b, junctions at a and b. `b_partner_down` false turns the
// edge at b upwards (the view sees the edge end at a different line); `b_junction` false leaves
// b a free end; `b_t_junction` continues the edge at b upwards past b (a T-junction).
LineGraph2d UGraph(const StereoCameras& cameras,
                   StereoSide side,
                   bool b_partner_down = true,
                   bool b_junction = true,
                   bool b_t_junction = false) {
  const Eigen::Vector3d baseline = cameras.Centre(StereoSide::kRight).normalized();
  const Eigen::Vector3d a = LeftFromWorld() * Eigen::Vector3d(-20, 10, 5);
  const Eigen::Vector3d b = a + 45.0 * baseline;
  const Eigen::Vector3d down(0, 30, 0), out(0, 0, -10), side_step(-8, 0, 0);
  // The edge at b shorter than the one at a, so that neither pairs with the other.
  const Eigen::Vector3d b_far = b_partner_down ? Eigen::Vector3d(b + 0.7 * down) : b - 0.7 * down;
  LineGraph2d graph;
  graph.segments.push_back(ProjectSegment(cameras, side, a, b, 0.5 * (a + b) + out));
  graph.segments.push_back(ProjectSegment(cameras, side, a, a + down, a + 0.5 * down + side_step));
  graph.segments.push_back(ProjectSegment(cameras, side, b, b_far, 0.5 * (b + b_far) + side_step));
  graph.junctions.push_back({graph.segments[0].start_px, {{0, 0}, {1, 0}}});
  if (b_junction) graph.junctions.push_back({graph.segments[0].end_px, {{0, 1}, {2, 0}}});
  if (b_t_junction) {
    // The edge at b continues upwards past b: segment 0 ends at a T.
    const Eigen::Vector3d up = b - 0.5 * down;
    graph.segments.push_back(ProjectSegment(cameras, side, b, up, 0.5 * (b + up) + side_step));
    graph.junctions.back().ends.push_back({3, 0});
  }
  return graph;
}

bool HasNearEpipolarLine(const LineStereoResult& result) {
  return std::any_of(result.lines.begin(), result.lines.end(), [](const StereoLine& line) {
    return line.near_epipolar && line.left_segment == 0 && line.right_segment == 0;
  });
}

TEST(LineStereo, NearEpipolarLineKeptAtCornersSeenAlike) {
  const StereoCameras cameras = DefaultCameras();
  const LineStereoResult result = ReconstructLines(
      {}, {}, cameras, UGraph(cameras, StereoSide::kLeft), UGraph(cameras, StereoSide::kRight));
  EXPECT_TRUE(HasNearEpipolarLine(result));
  EXPECT_EQ(result.uncornered_pairs, 0);
  EXPECT_EQ(result.lines.size(), 3u);
}

TEST(LineStereo, NearEpipolarLineDroppedAtFreeOrDifferentEnds) {
  const StereoCameras cameras = DefaultCameras();
  const LineGraph2d left = UGraph(cameras, StereoSide::kLeft);
  for (const bool free_end : {true, false}) {
    // b is a free end in the right view, or the edge at b runs the other way there.
    const LineGraph2d right = UGraph(cameras, StereoSide::kRight, free_end, !free_end);
    const LineStereoResult result = ReconstructLines({}, {}, cameras, left, right);
    EXPECT_FALSE(HasNearEpipolarLine(result)) << "free end " << free_end << "\n"
                                              << ::testing::PrintToString(result.lines);
    EXPECT_EQ(result.uncornered_pairs, 1) << "free end " << free_end << "\n"
                                          << ::testing::PrintToString(result.lines);
    const LineStereoResult anywhere = ReconstructLines(
        LineStereoOptions{.near_epipolar_needs_corners = false}, {}, cameras, left, right);
    EXPECT_TRUE(HasNearEpipolarLine(anywhere)) << "free end " << free_end << "\n"
                                               << ::testing::PrintToString(result.lines);
    EXPECT_EQ(anywhere.uncornered_pairs, 0);
  }
}

TEST(LineStereo, NearEpipolarLineDroppedAtTJunction) {
  const StereoCameras cameras = DefaultCameras();
  const LineGraph2d left = UGraph(cameras, StereoSide::kLeft, true, true, true);
  const LineGraph2d right = UGraph(cameras, StereoSide::kRight, true, true, true);
  const LineStereoResult result = ReconstructLines({}, {}, cameras, left, right);
  EXPECT_FALSE(HasNearEpipolarLine(result)) << ::testing::PrintToString(result.lines);
  EXPECT_EQ(result.uncornered_pairs, 1);
  EXPECT_TRUE(HasNearEpipolarLine(ReconstructLines(
      LineStereoOptions{.near_epipolar_needs_corners = false}, {}, cameras, left, right)));
}

TEST(LineStereo, PolarityMismatchRejected) {
  const StereoCameras cameras = DefaultCameras();
  const Box box = MakeBox();
  const auto [i, j] = box.edges[0];
  const LineSegment2d l =
      ProjectSegment(cameras, StereoSide::kLeft, box.corners[i], box.corners[j], box.bright[0]);
  LineSegment2d r =
      ProjectSegment(cameras, StereoSide::kRight, box.corners[i], box.corners[j], box.bright[0]);
  ASSERT_EQ(l.polarity, r.polarity);  // the face beside the edge is seen from the same side
  r.polarity = -r.polarity;
  EXPECT_FALSE(ReconstructLinePair({}, {}, cameras, l, r).has_value());
  EXPECT_TRUE(
      ReconstructLinePair(LineStereoOptions{.use_polarity = false}, {}, cameras, l, r).has_value());
  r.polarity = 0;  // unknown polarity matches either
  EXPECT_TRUE(ReconstructLinePair({}, {}, cameras, l, r).has_value());
}

TEST(LineStereo, RegionOfInterestRejectsOutsidePoints) {
  const StereoCameras cameras = DefaultCameras();
  const Box box = MakeBox();
  const auto [i, j] = box.edges[0];
  const LineSegment2d l =
      ProjectSegment(cameras, StereoSide::kLeft, box.corners[i], box.corners[j], box.bright[0]);
  const LineSegment2d r =
      ProjectSegment(cameras, StereoSide::kRight, box.corners[i], box.corners[j], box.bright[0]);
  const RegionOfInterest near_only{.min_depth_mm = 100, .max_depth_mm = 500};
  EXPECT_FALSE(ReconstructLinePair({}, near_only, cameras, l, r).has_value());
  RegionOfInterest pallet{.use_box = true,
                          .box_from_left_cam = LeftFromWorld().inverse(),
                          .box_min_mm = Eigen::Vector3d(-150, -150, -5),
                          .box_max_mm = Eigen::Vector3d(150, 150, 200)};
  EXPECT_TRUE(ReconstructLinePair({}, pallet, cameras, l, r).has_value());
  pallet.box_max_mm.z() = 10;              // the box is 30 mm high
  const auto [ti, tj] = box.edges.back();  // a top edge
  ASSERT_GT(std::min((LeftFromWorld().inverse() * box.corners[ti]).z(),
                     (LeftFromWorld().inverse() * box.corners[tj]).z()),
            20.0);
  const LineSegment2d lt = ProjectSegment(
      cameras, StereoSide::kLeft, box.corners[ti], box.corners[tj], box.bright.back());
  const LineSegment2d rt = ProjectSegment(
      cameras, StereoSide::kRight, box.corners[ti], box.corners[tj], box.bright.back());
  EXPECT_FALSE(ReconstructLinePair({}, pallet, cameras, lt, rt).has_value());
}

TEST(LineStereo, ExactBoxGraphKeepsTheTruePartnersAndItsCorners) {
  const StereoCameras cameras = DefaultCameras();
  const Box box = MakeBox();
  const LineGraph2d left = BoxGraph(cameras, StereoSide::kLeft, box);
  const LineGraph2d right = BoxGraph(cameras, StereoSide::kRight, box);
  const LineStereoResult result = ReconstructLines({}, {}, cameras, left, right);
  // Uniqueness keeps exactly the true pairs: every edge finds its own partner.
  ASSERT_EQ(result.lines.size(), box.edges.size());
  for (const StereoLine& line : result.lines) EXPECT_EQ(line.left_segment, line.right_segment);
  // Continuity: the twelve edges share the eight corners.
  ASSERT_EQ(result.vertices_mm.size(), 8u);
  EXPECT_EQ(result.joined_ends, 16);  // 24 end points into 8 vertices
  for (size_t k = 0; k < result.edges.size(); ++k) {
    const auto [i, j] = box.edges[result.lines[k].left_segment];
    EXPECT_THAT(result.vertices_mm[result.edges[k].start], IsNear(box.corners[i], 1e-6));
    EXPECT_THAT(result.vertices_mm[result.edges[k].end], IsNear(box.corners[j], 1e-6));
    EXPECT_EQ(result.edges[k].polarity, left.segments[result.lines[k].left_segment].polarity);
  }
}

TEST(LineStereo, UniquenessPrefersTheBetterPartner) {
  const StereoCameras cameras = DefaultCameras();
  const Box box = MakeBox();
  const auto [i, j] = box.edges[0];
  LineGraph2d left, right;
  left.segments.push_back(
      ProjectSegment(cameras, StereoSide::kLeft, box.corners[i], box.corners[j], box.bright[0]));
  right.segments.push_back(
      ProjectSegment(cameras, StereoSide::kRight, box.corners[i], box.corners[j], box.bright[0]));
  // A shorter decoy in the same epipolar band, 3 px to the side: a worse E.
  LineSegment2d decoy = right.segments[0];
  decoy.start_px += Eigen::Vector2d(3, 0);
  decoy.end_px = decoy.start_px + 0.6 * (right.segments[0].end_px - right.segments[0].start_px);
  right.segments.insert(right.segments.begin(), decoy);
  const LineStereoResult result = ReconstructLines({}, {}, cameras, left, right);
  EXPECT_EQ(result.candidate_pairs, 2);
  ASSERT_EQ(result.lines.size(), 1u);
  EXPECT_EQ(result.lines[0].right_segment, 1);
  EXPECT_THAT(result.lines[0].start_mm, IsNear(box.corners[i], 1e-6));
}

// Two parallel 3-D segments, a0–a1 and the same shifted by `offset`, each with the same
// bright side, projected into both cameras: segment 0 is the first line, 1 the second.
std::pair<LineGraph2d, LineGraph2d> ParallelLinePair(const StereoCameras& cameras,
                                                     const Eigen::Vector3d& a0,
                                                     const Eigen::Vector3d& a1,
                                                     const Eigen::Vector3d& offset,
                                                     const Eigen::Vector3d& bright) {
  LineGraph2d left, right;
  for (const Eigen::Vector3d& shift : {Eigen::Vector3d::Zero().eval(), offset}) {
    left.segments.push_back(
        ProjectSegment(cameras, StereoSide::kLeft, a0 + shift, a1 + shift, bright + shift));
    right.segments.push_back(
        ProjectSegment(cameras, StereoSide::kRight, a0 + shift, a1 + shift, bright + shift));
  }
  return {left, right};
}

// Whether some reconstructed line has both end points within 0.5 mm of the segment a–b.
bool Reconstructs(const LineStereoResult& result,
                  const Eigen::Vector3d& a,
                  const Eigen::Vector3d& b) {
  return std::any_of(result.lines.begin(), result.lines.end(), [&](const StereoLine& line) {
    return DistanceToSegment(line.start_mm, a, b) < 0.5 &&
           DistanceToSegment(line.end_mm, a, b) < 0.5;
  });
}

// Two parallel 3-D lines of one length and polarity, 8 mm apart at the same depth — a lying
// shaft's silhouette line and the edge of its highlight strip. The true partner of the first
// left segment ends 0.5 px short in the right image; the other right segment, which belongs to
// the second line, then rates a hair better for it, and strict uniqueness, which keeps only
// mutual best partners, loses the first line. unique_tie_confidence keeps partners rated alike.
TEST(LineStereo, UniquenessTieKeepsPartnersRatedAlike) {
  const StereoCameras cameras = DefaultCameras();
  const Eigen::Vector3d a0(0, -40, 640), a1(0, 40, 640);
  const Eigen::Vector3d offset(8, 0, 0);
  const Eigen::Vector3d bright(20, 0, 640);  // the same side of both lines
  auto [left, right] = ParallelLinePair(cameras, a0, a1, offset, bright);
  LineSegment2d& short_partner = right.segments[0];
  short_partner.end_px -= 0.5 * (short_partner.end_px - short_partner.start_px).normalized();
  const LineStereoResult strict = ReconstructLines({}, {}, cameras, left, right);
  EXPECT_EQ(strict.candidate_pairs, 4);
  EXPECT_FALSE(Reconstructs(strict, a0, a1));
  EXPECT_TRUE(Reconstructs(strict, a0 + offset, a1 + offset));
  const LineStereoResult ties =
      ReconstructLines({.unique_tie_confidence = 0.02}, {}, cameras, left, right);
  EXPECT_TRUE(Reconstructs(ties, a0, a1));
  EXPECT_TRUE(Reconstructs(ties, a0 + offset, a1 + offset));
  // The price: both crossed pairs too, 45 and 40 mm off in depth, for the matcher to reject.
  EXPECT_EQ(ties.lines.size(), 4u);
}

// Repeated structure along the epipolar lines: two parallel 3-D lines A and B, 20 mm apart at
// 640 mm depth, of one length and polarity (the sides of a slot opening next to a face of the
// same width). Besides the true pairs, B's left segment pairs with A's right one, 92 mm nearer
// (A's left with B's right lies beyond the region). Both true pairs end 0.5 px short in one view,
// so the crossed pair rates a hair better than either, and each of its segments is the other's
// best partner: mutual best keeps only the crossed pair. The assignment (largest total
// confidence) keeps both true pairs; the crossed one, which would cost both, not even as a tie.
TEST(LineStereo, AssignmentPairsRepeatedStructure) {
  const StereoCameras cameras = DefaultCameras();
  const Eigen::Vector3d a0(0, -40, 640), a1(0, 40, 640);
  const Eigen::Vector3d offset(20, 0, 0);
  const Eigen::Vector3d bright(-5, 0, 640);  // the same side of both lines
  auto [left, right] = ParallelLinePair(cameras, a0, a1, offset, bright);
  for (LineSegment2d* short_one : {&left.segments[0], &right.segments[1]}) {
    short_one->end_px -= 0.5 * (short_one->end_px - short_one->start_px).normalized();
  }
  const RegionOfInterest region{.max_depth_mm = 700};
  const LineStereoResult mutual = ReconstructLines({}, region, cameras, left, right);
  EXPECT_EQ(mutual.reconstructed_pairs, 3);
  ASSERT_EQ(mutual.lines.size(), 1u);
  EXPECT_EQ(mutual.lines[0].left_segment, 1);
  EXPECT_EQ(mutual.lines[0].right_segment, 0);
  EXPECT_FALSE(Reconstructs(mutual, a0, a1));
  for (const double tie : {0.0, 0.02}) {
    const LineStereoResult assigned = ReconstructLines(
        {.unique_tie_confidence = tie, .uniqueness = LineStereoOptions::Uniqueness::kAssignment},
        region,
        cameras,
        left,
        right);
    EXPECT_EQ(assigned.lines.size(), 2u) << "tie " << tie;
    EXPECT_TRUE(Reconstructs(assigned, a0, a1)) << "tie " << tie;
    EXPECT_TRUE(Reconstructs(assigned, a0 + offset, a1 + offset)) << "tie " << tie;
  }
}

// The assignment keeps UniquenessTieKeepsPartnersRatedAlike's first line as the mutual best
// does not, and with unique_tie_confidence the pairs it rates alike.
TEST(LineStereo, AssignmentWithTieKeepsPartnersRatedAlike) {
  const StereoCameras cameras = DefaultCameras();
  const Eigen::Vector3d a0(0, -40, 640), a1(0, 40, 640);
  const Eigen::Vector3d offset(8, 0, 0);
  const Eigen::Vector3d bright(20, 0, 640);
  auto [left, right] = ParallelLinePair(cameras, a0, a1, offset, bright);
  LineSegment2d& short_partner = right.segments[0];
  short_partner.end_px -= 0.5 * (short_partner.end_px - short_partner.start_px).normalized();
  const LineStereoOptions assignment{.uniqueness = LineStereoOptions::Uniqueness::kAssignment};
  const LineStereoResult strict = ReconstructLines(assignment, {}, cameras, left, right);
  ASSERT_EQ(strict.lines.size(), 2u);
  EXPECT_EQ(strict.lines[0].right_segment, 0);
  EXPECT_EQ(strict.lines[1].right_segment, 1);
  LineStereoOptions with_ties = assignment;
  with_ties.unique_tie_confidence = 0.02;
  EXPECT_EQ(ReconstructLines(with_ties, {}, cameras, left, right).lines.size(), 4u);
}

TEST(LineStereo, NoisyBoxWithinStatedBound) {
  // 0.2 px Gaussian noise on every end point (fixed seed). With 650 mm range, 120 mm baseline and
  // f = 1141 px, a pixel of disparity is 3.1 mm of depth, so 0.2 px gives about 0.6 mm, and
  // 1.4 mm for lines 17° off the epipolar direction (the box's long edges; 1 / sin 17° = 3.4).
  // The corners, weighted towards the better lines, keep the median within 0.8 mm of the true
  // edge and every end point within 2 mm (measured: 0.55 and 1.54 mm).
  const StereoCameras cameras = DefaultCameras();
  const Box box = MakeBox();
  LineGraph2d left = BoxGraph(cameras, StereoSide::kLeft, box);
  LineGraph2d right = BoxGraph(cameras, StereoSide::kRight, box);
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (LineGraph2d* graph : {&left, &right}) {
    for (LineSegment2d& s : graph->segments) {
      s.start_px += Eigen::Vector2d(noise(random), noise(random));
      s.end_px += Eigen::Vector2d(noise(random), noise(random));
    }
  }
  const LineStereoResult result = ReconstructLines({}, {}, cameras, left, right);
  EXPECT_GE(result.lines.size(), 11u);
  std::vector<double> distances;
  for (size_t k = 0; k < result.edges.size(); ++k) {
    const auto [i, j] = box.edges[result.lines[k].left_segment];
    for (const int v : {result.edges[k].start, result.edges[k].end}) {
      distances.push_back(DistanceToSegment(result.vertices_mm[v], box.corners[i], box.corners[j]));
    }
  }
  std::sort(distances.begin(), distances.end());
  EXPECT_LT(distances[distances.size() / 2], 0.8);
  EXPECT_LT(distances.back(), 2.0);
}

TEST(LineStereo, OptionsAreChecked) {
  EXPECT_THROW(LineStereoOptions{.max_plane_e = 0}.Check(), std::invalid_argument);
  EXPECT_THROW(LineStereoOptions{.min_length_px = -1}.Check(), std::invalid_argument);
  EXPECT_THROW(LineStereoOptions{.near_epipolar_angle_rad = 2.0}.Check(), std::invalid_argument);
  EXPECT_THROW(LineStereoOptions{.unique_tie_confidence = -0.1}.Check(), std::invalid_argument);
  EXPECT_THROW((RegionOfInterest{.min_depth_mm = 10, .max_depth_mm = 5}.Check()),
               std::invalid_argument);
  EXPECT_NO_THROW(LineStereoOptions{}.Check());
}

}  // namespace
}  // namespace palletlab::recog
