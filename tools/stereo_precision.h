// The precision analysis of `palletlab stereo --precision-renders N` (thesis §4.4.6, Fig. 4-14:
// "in each position 10 image pairs are taken … the precision is much better than the accuracy"):
// the 3-D lines and circles reconstructed from N renders of one frame that differ only in sensor
// noise, associated across renders by the ground-truth feature they lie on, and the spread (s.d.)
// of each feature's reconstruction, lines binned by their angle to the epipolar lines.
#pragma once

#include <Eigen/Core>
#include <array>
#include <ostream>
#include <vector>

#include "cad/wireframe_model.h"

namespace palletlab::tools {

// One reconstructed line of one render, oriented and keyed by the truth segment it lies on.
struct RenderedLine {
  int render = 0;
  int truth = -1;  // index of the nearest truth segment (a key shared by all renders of a frame)
  Eigen::Vector3d start_mm = Eigen::Vector3d::Zero();  // the end nearer the truth segment's `a`
  Eigen::Vector3d end_mm = Eigen::Vector3d::Zero();
  double distance_mm = 0.0;  // sum of both end points' distances to the truth segment
  double epipolar_angle_deg = 0.0;
};

struct RenderedCircle {
  int render = 0;
  int truth = -1;  // index of the nearest truth circle
  cad::Circle3d circle;
};

// The spread of one truth feature's reconstructions over the renders that found it.
struct LineSpread {
  int truth = -1;
  int renders = 0;                  // renders that reconstructed the line (at most one each)
  double epipolar_angle_deg = 0.0;  // mean over the renders
  // s.d. of the end points, mm: sqrt of the mean over both ends of the trace of the sample
  // covariance (n − 1) of that end's positions; `across` the same of their components
  // perpendicular to the truth edge (the thickness of a cluster of lines in Fig. 4-14).
  double end_point_sd_mm = 0.0;
  double end_point_across_sd_mm = 0.0;
};

struct CircleSpread {
  int truth = -1;
  int renders = 0;
  double centre_sd_mm = 0.0;  // sqrt of the trace of the sample covariance of the centres
  double radius_sd_mm = 0.0;
  double normal_sd_deg = 0.0;  // RMS angle of the (sign-aligned) normals to their mean
};

// A truth edge of the frame for the association: a visible piece, left camera frame, mm.
struct PrecisionTruthSegment {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};

// Keys a render's lines by the nearest truth segment (sum of the two end points' distances to
// it); lines farther than match_mm (either end) from every segment are dropped, and of several
// lines on one segment in one render only the nearest is kept (a render contributes at most
// one reconstruction of each edge). Start/end are ordered so start is nearer to segment.a.
std::vector<RenderedLine> AssociateLines(int render,
                                         const std::vector<PrecisionTruthSegment>& truth,
                                         const std::vector<std::array<Eigen::Vector3d, 2>>& lines,
                                         const std::vector<double>& epipolar_angle_deg,
                                         double match_mm);

// Keys a render's circles by the nearest truth circle (centre distance + radius difference, at
// most the truth radius); of several on one truth circle only the nearest is kept.
std::vector<RenderedCircle> AssociateCircles(int render,
                                             const std::vector<cad::Circle3d>& truth,
                                             const std::vector<cad::Circle3d>& circles);

// The spread of every truth feature found in at least `min_renders` (>= 2) renders, in truth
// order. `truth` supplies the edge directions for the perpendicular spread.
std::vector<LineSpread> LineSpreads(const std::vector<RenderedLine>& lines,
                                    const std::vector<PrecisionTruthSegment>& truth,
                                    int min_renders);
std::vector<CircleSpread> CircleSpreads(const std::vector<RenderedCircle>& circles,
                                        const std::vector<cad::Circle3d>& truth,
                                        int min_renders);

// The angle bins of the precision table, degrees: 0–5, 5–15, 15–45, 45–90.
inline constexpr std::array<double, 5> kPrecisionAngleBinsDeg = {0, 5, 15, 45, 90.0001};
// The bin of an angle in [0, 90]; angles above 90 go into the last bin.
int PrecisionAngleBin(double angle_deg);

std::ostream& operator<<(std::ostream& os, const RenderedLine& line);
std::ostream& operator<<(std::ostream& os, const LineSpread& spread);
std::ostream& operator<<(std::ostream& os, const CircleSpread& spread);

}  // namespace palletlab::tools
