// Recognition results as the BOP challenge's CSV (DESIGN §3.3): one line per estimated pose,
// `scene_id,im_id,obj_id,score,R,t,time` with R the 9 values of cam_R_m2c row-major and t the 3
// values of cam_t_m2c (mm), each space-separated, time in seconds (BOP: the same for every
// estimate of an image; −1 when unknown). Poses are in the left camera frame. Our recogniser
// writes these; the scorer reads them from any method.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace palletlab::scenes {

struct BopResult {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  double score = 0.0;                                       // higher is more confident
  Eigen::Matrix3d cam_R_m2c = Eigen::Matrix3d::Identity();  // left_cam_from_model rotation
  Eigen::Vector3d cam_t_m2c_mm = Eigen::Vector3d::Zero();   // left_cam_from_model translation
  double time_s = -1.0;                                     // −1: not measured

  bool operator==(const BopResult&) const = default;
};

// CSV text with the header line; numbers with 17 significant digits, so reading gives back the
// same doubles.
std::string ResultsToCsv(const std::vector<BopResult>& results);

// Parses CSV text with the BOP header; `source` names it in errors, which read
// "<source>:<line>: reason" (wrong column count, a value that is not a number, an id < 0).
std::vector<BopResult> ResultsFromCsv(const std::string& text, const std::string& source);

void WriteResultsCsv(const std::vector<BopResult>& results, const std::filesystem::path& file);
std::vector<BopResult> ReadResultsCsv(const std::filesystem::path& file);

std::ostream& operator<<(std::ostream& os, const BopResult& result);

}  // namespace palletlab::scenes
