#include "scenes/bop_results.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::scenes {
namespace {

using ::testing::HasSubstr;

std::vector<BopResult> SomeResults() {
  BopResult a;
  a.scene_id = 1;
  a.im_id = 1234;
  a.obj_id = 7;
  a.score = 0.1 + 0.2;
  a.cam_R_m2c = testing::Pose(0.7, Eigen::Vector3d(1, -1, 0.5), Eigen::Vector3d::Zero()).linear();
  a.cam_t_m2c_mm << 1.0 / 3.0, -250.125, 1e-7;
  a.time_s = 0.0625;
  BopResult b;
  b.obj_id = 2;
  return {a, b};
}

TEST(BopResults, CsvRoundTripIsExact) {
  const std::string text = ResultsToCsv(SomeResults());
  EXPECT_EQ(text.substr(0, text.find('\n')), "scene_id,im_id,obj_id,score,R,t,time");
  EXPECT_EQ(ResultsFromCsv(text, "r.csv"), SomeResults());
}

TEST(BopResults, FileRoundTripIsExact) {
  const testing::TempFolder folder("bop_results");
  WriteResultsCsv(SomeResults(), folder.Path() / "results.csv");
  EXPECT_EQ(ReadResultsCsv(folder.Path() / "results.csv"), SomeResults());
}

TEST(BopResults, ErrorsNameTheFileAndLine) {
  const std::string header = "scene_id,im_id,obj_id,score,R,t,time\n";
  const std::string good = "0,1,2,0.5,1 0 0 0 1 0 0 0 1,0 0 100,-1\n";
  const auto message = [](const std::string& text) {
    try {
      ResultsFromCsv(text, "r.csv");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(ResultsFromCsv(header + good, "r.csv").size(), 1u);
  EXPECT_THAT(message(good), HasSubstr("r.csv:1: expected the header"));
  EXPECT_THAT(message(header + good + "0,1,2,0.5,1 0 0 0 1 0 0 0,0 0 100,-1\n"),
              HasSubstr("r.csv:3: R: expected 9"));
  EXPECT_THAT(message(header + "0,1,x,0.5,1 0 0 0 1 0 0 0 1,0 0 100,-1\n"),
              HasSubstr("r.csv:2: obj_id"));
  EXPECT_THAT(message(header + "0,1,2,0.5,1 0 0 0 1 0 0 0 1,0 0 100\n"),
              HasSubstr("r.csv:2: expected 7"));
  EXPECT_THAT(message(header + "0,1,2,nan,1 0 0 0 1 0 0 0 1,0 0 100,1\n"),
              HasSubstr("r.csv:2: score"));
  // R must be a rotation, to the rounding of a text file.
  EXPECT_THAT(message(header + "0,1,2,0.5,1 0 0 0 1 0 0 0 5,0 0 100,-1\n"),
              HasSubstr("r.csv:2: R: not a rotation matrix"));
  EXPECT_THAT(message(header + "0,1,2,0.5,0 0 0 0 0 0 0 0 0,0 0 100,-1\n"),
              HasSubstr("r.csv:2: R: not a rotation matrix"));
  EXPECT_THAT(message(header + "0,1,2,0.5,-1 0 0 0 1 0 0 0 1,0 0 100,-1\n"),
              HasSubstr("r.csv:2: R: not a rotation matrix"));  // a mirror
  EXPECT_EQ(ResultsFromCsv(header + "0,1,2,0.5,0.8660 -0.5000 0 0.5000 0.8660 0 0 0 1,0 0 100,-1\n",
                           "r.csv")
                .size(),
            1u);  // 30° about z, rounded to 4 decimals
}

}  // namespace
}  // namespace palletlab::scenes
