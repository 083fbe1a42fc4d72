#include "tools/progress_bar.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>

namespace palletlab::tools {
namespace {

using ::testing::HasSubstr;

TEST(ProgressBar, FormatsDurations) {
  EXPECT_EQ(ProgressBar::FormatDuration(0.4), "0s");
  EXPECT_EQ(ProgressBar::FormatDuration(59), "59s");
  EXPECT_EQ(ProgressBar::FormatDuration(125), "2:05");
  EXPECT_EQ(ProgressBar::FormatDuration(3 * 3600 + 62), "3:01:02");
  EXPECT_EQ(ProgressBar::FormatDuration(-1), "?");
}

TEST(ProgressBar, TerminalBarShowsFractionRateAndEta) {
  const std::string bar = ProgressBar::Render("render", 50, 200, "frames", 25.0, 100, true);
  EXPECT_THAT(bar, HasSubstr("[##"));
  EXPECT_THAT(bar, HasSubstr("50/200 frames"));
  EXPECT_THAT(bar, HasSubstr("25.0%"));
  EXPECT_THAT(bar, HasSubstr("2.00 frames/s"));
  EXPECT_THAT(bar, HasSubstr("ETA 1:15"));  // 150 frames at 2 per second
  EXPECT_LE(bar.size(), 100u);
}

TEST(ProgressBar, PlainLineForLogsAndDoneAtTheEnd) {
  const std::string line = ProgressBar::Render("render", 200, 200, "frames", 100.0, 80, false);
  EXPECT_EQ(line.find('['), std::string::npos);
  EXPECT_THAT(line, HasSubstr("render: 200/200 frames 100.0%"));
  EXPECT_THAT(line, HasSubstr("done"));
}

TEST(ProgressBar, WritesAFinalLineToItsStream) {
  std::FILE* stream = std::tmpfile();
  ASSERT_NE(stream, nullptr);
  {
    ProgressBar bar("score", 3, "images", stream);
    bar.Update(1);
    bar.Update(7);  // clamped to the total
  }
  std::rewind(stream);
  char text[512] = {};
  const size_t n = std::fread(text, 1, sizeof(text) - 1, stream);
  std::fclose(stream);
  EXPECT_THAT(std::string(text, n), HasSubstr("score: 3/3 images"));
}

}  // namespace
}  // namespace palletlab::tools
