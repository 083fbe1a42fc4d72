// Guided completion of ellipses across the views: a disc on the pallet drawn into both images of
// the default rig; the right image's ellipse is taken away (as if the detector had missed it) and
// must come back from the left one's prediction, at the true image of the circle.
#include "recog/guided_ellipses.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <vector>

#include "recog/stereo.h"
#include "scenes/default_rig.h"
#include "tests/recog/stereo_test_scene.h"

namespace palletlab::recog {
namespace {

using testing::DefaultCameras;
using ::testing::HasSubstr;
using testing::ProjectCircle;

using Disc = testing::TrueCircle;

// A 12 mm disc 30 mm above the pallet, tilted 40° so the two views see it differently.
Disc TiltedDisc() { return testing::TiltedCircleOnPallet({-20, 15, 30}, 0.7, {0.3, 1, 0}, 12.0); }

// The disc, dark on a bright background, antialiased, with grey-level noise of s.d. 2.
cv::Mat DrawDisc(const StereoCameras& cameras, StereoSide side, const Disc& disc, bool draw) {
  cv::Mat image(512, 512, CV_8UC1, cv::Scalar(150));
  if (draw) {
    const Ellipse2d e = ProjectCircle(cameras, side, disc.centre, disc.normal, disc.radius);
    constexpr int kShift = 4;
    std::vector<cv::Point> outline;
    const double c = std::cos(e.angle_rad), s = std::sin(e.angle_rad);
    for (int i = 0; i < 720; ++i) {
      const double t = 2.0 * M_PI * i / 720;
      const double x = e.semi_axes_px.x() * std::cos(t), y = e.semi_axes_px.y() * std::sin(t);
      // cv::fillPoly's integer vertices lie on pixel centres, as our pixel coordinates.
      outline.emplace_back(static_cast<int>(std::lround((e.centre_px.x() + c * x - s * y) * 16)),
                           static_cast<int>(std::lround((e.centre_px.y() + s * x + c * y) * 16)));
    }
    cv::fillPoly(
        image, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(90), cv::LINE_AA, kShift);
  }
  cv::Mat noise(image.size(), CV_16SC1);
  cv::RNG random(side == StereoSide::kLeft ? 7 : 8);
  random.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
  cv::Mat noisy;
  image.convertTo(noisy, CV_16SC1);
  noisy += noise;
  noisy.convertTo(image, CV_8UC1);
  return image;
}

struct Views {
  StereoCameras cameras = DefaultCameras();
  StereoOptions stereo = RecognitionStereoOptions(scenes::DefaultRig());
  PrimitiveOptions primitives = RenderedImagePrimitiveOptions(EdgeMethod::kThesis);
  Disc disc = TiltedDisc();
  ImagePrimitives left;
  ImagePrimitives right;

  explicit Views(bool disc_in_right = true) {
    left = DetectPrimitives(primitives, DrawDisc(cameras, StereoSide::kLeft, disc, true));
    right =
        DetectPrimitives(primitives, DrawDisc(cameras, StereoSide::kRight, disc, disc_in_right));
  }
  Ellipse2d TrueRight() const {
    return ProjectCircle(cameras, StereoSide::kRight, disc.centre, disc.normal, disc.radius);
  }
};

TEST(CompleteEllipsesAcrossViews, AMissedEllipseComesBackAtTheCirclesImage) {
  Views views;
  ASSERT_EQ(views.left.ellipses.size(), 1u);
  ASSERT_EQ(views.right.ellipses.size(), 1u);
  const Ellipse2d detected = views.right.ellipses[0];
  views.right.ellipses.clear();  // the detector missed it
  const GuidedEllipseCounts counts = CompleteEllipsesAcrossViews(
      {}, views.primitives.ellipses, views.stereo, views.cameras, views.left, views.right);
  EXPECT_EQ(counts.added_right, 1);
  EXPECT_EQ(counts.added_left, 0);
  ASSERT_EQ(views.right.ellipses.size(), 1u);
  // It is the ellipse the detector reports when it does find it (whose axes, like the left
  // one's, are 0.6 px longer than the truth's: fillPoly's antialiased outline lies outside the
  // polygon), and centred on the circle's image.
  const Ellipse2d& added = views.right.ellipses[0];
  EXPECT_TRUE(SimilarEllipses(added, detected, 0.1)) << added << " against " << detected;
  EXPECT_LT((added.centre_px - views.TrueRight().centre_px).norm(), 0.3);
  // The pair now gives the circle.
  const std::vector<ObservedCircle> circles = ReconstructCircles(views.stereo.circles,
                                                                 views.stereo.region,
                                                                 views.cameras,
                                                                 views.left.ellipses,
                                                                 views.right.ellipses);
  ASSERT_EQ(circles.size(), 1u);
  EXPECT_LT((circles[0].circle.centre_mm - views.disc.centre).norm(), 0.5);
}

TEST(CompleteEllipsesAcrossViews, NothingIsAddedWhereTheOtherImageShowsNoCircle) {
  Views views(/*disc_in_right=*/false);
  ASSERT_EQ(views.left.ellipses.size(), 1u);
  ASSERT_TRUE(views.right.ellipses.empty());
  const GuidedEllipseCounts counts = CompleteEllipsesAcrossViews(
      {}, views.primitives.ellipses, views.stereo, views.cameras, views.left, views.right);
  EXPECT_EQ(counts.added_right, 0);
  EXPECT_TRUE(views.right.ellipses.empty());
}

TEST(CompleteEllipsesAcrossViews, AnEllipseWithAPartnerAlreadyIsNoSource) {
  Views views;
  ASSERT_EQ(views.left.ellipses.size(), 1u);
  ASSERT_EQ(views.right.ellipses.size(), 1u);
  const GuidedEllipseCounts counts = CompleteEllipsesAcrossViews(
      {}, views.primitives.ellipses, views.stereo, views.cameras, views.left, views.right);
  EXPECT_EQ(counts.added_left + counts.added_right, 0);
  EXPECT_EQ(views.right.ellipses.size(), 1u);
  EXPECT_EQ(views.left.ellipses.size(), 1u);
}

TEST(CompleteEllipsesAcrossViews, SwitchedOffChangesNothing) {
  Views views;
  views.right.ellipses.clear();
  GuidedEllipseOptions off;
  off.enabled = false;
  EXPECT_EQ(
      CompleteEllipsesAcrossViews(
          off, views.primitives.ellipses, views.stereo, views.cameras, views.left, views.right)
          .added_right,
      0);
  EXPECT_TRUE(views.right.ellipses.empty());
}

TEST(GuidedEllipseOptions, ImpossibleValuesNameTheField) {
  const auto message = [](const GuidedEllipseOptions& options) {
    try {
      options.Check();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  GuidedEllipseOptions options;
  EXPECT_NO_THROW(options.Check());
  options.fine_step_px = 5.0;  // coarser than the coarse steps
  EXPECT_THAT(message(options), HasSubstr("fine_step_px"));
  options = {};
  options.sweep_points = 3;
  EXPECT_THAT(message(options), HasSubstr("sweep_points"));
  options = {};
  options.min_supported_fraction = 1.5;
  EXPECT_THAT(message(options), HasSubstr("min_supported_fraction"));
}

}  // namespace
}  // namespace palletlab::recog
