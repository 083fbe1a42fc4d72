// `palletlab score` as a user runs it, on a tiny rendered dataset (2 frames of 128 × 96 px, one
// sample per pixel): the truth scores perfectly, perturbed results do not, a malformed CSV is
// an error naming file and line, and the HTML page renders in headless Chromium with every
// section present and no script error. Chromium is required (tools/debian-packages.txt): the
// test fails, not skips, without it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scenes/dataset_spec.h"
#include "scenes/default_rig.h"
#include "sim/dataset_generation.h"
#include "tests/scenes/dataset_fixtures.h"
#include "tests/testing/run_command.h"
#include "tools/report_html.h"

namespace palletlab::tools {
namespace {

using scenes::testing::TempFolder;
using ::testing::HasSubstr;
using testing::RunPalletlab;

std::string Slurp(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs a shell command, returning its exit status and stdout.
std::pair<int, std::string> Shell(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return {-1, ""};
  char buffer[4096];
  size_t read = 0;
  while ((read = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, read);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

class ScoreCommandTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new TempFolder("score_cmd");
    scenes::DatasetSpec spec;
    spec.generator = "random_pallet";
    spec.seed = 9;
    scenes::DefaultRigOptions rig;
    rig.width_px = 128;
    rig.height_px = 96;
    rig.margin_px = 2;
    spec.base.rig = scenes::DefaultRig(rig);
    spec.base.render.samples_per_pixel = 1;
    spec.random_pallet.frames = 2;
    spec.random_pallet.parts = {{"pin", 1.0}, {"l_bracket", 1.0}, {"hex_prism_bore", 1.0}};
    spec.random_pallet.min_parts = 2;
    spec.random_pallet.max_parts = 2;
    sim::DatasetGenerationOptions options;
    options.out_folder = Dataset().string();
    options.ground_truth.exact_samples_per_axis = 1;
    sim::GenerateDataset(options, spec);
  }
  static void TearDownTestSuite() {
    delete folder_;
    folder_ = nullptr;
  }
  static std::filesystem::path Dataset() { return folder_->Path() / "dataset"; }
  static std::filesystem::path Out(const std::string& name) { return folder_->Path() / name; }

  static TempFolder* folder_;
};

TempFolder* ScoreCommandTest::folder_ = nullptr;

TEST_F(ScoreCommandTest, TruthScoresPerfectlyAndPerturbedResultsDoNot) {
  const auto truth = RunPalletlab("score --dataset " + Dataset().string() +
                                  " --results truth --out " + Out("truth").string());
  ASSERT_EQ(truth.exit_code, 0) << truth.err;
  EXPECT_THAT(truth.out, HasSubstr("AR 1.000"));
  const nlohmann::json summary = nlohmann::json::parse(Slurp(Out("truth") / "summary.json"));
  const nlohmann::json& overall = summary.at("overall");
  EXPECT_GT(overall.at("targets").get<int>(), 0);
  EXPECT_EQ(overall.at("correct").get<int>(), overall.at("targets").get<int>());
  EXPECT_NEAR(overall.at("ar").get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(std::filesystem::exists(Out("truth") / "report.html"));
  EXPECT_TRUE(std::filesystem::exists(Out("truth") / "results.csv"));

  const auto perturbed = RunPalletlab("score --dataset " + Dataset().string() + " --results " +
                                      (Out("truth") / "results.csv").string() +
                                      " --perturb-mm 3 --perturb-deg 2 --perturb-wrong 0.5 --out " +
                                      Out("perturbed").string());
  ASSERT_EQ(perturbed.exit_code, 0) << perturbed.err;
  const nlohmann::json worse = nlohmann::json::parse(Slurp(Out("perturbed") / "summary.json"));
  EXPECT_LT(worse.at("overall").at("ar").get<double>(), 1.0);
}

TEST_F(ScoreCommandTest, MalformedCsvIsAnErrorNamingFileAndLine) {
  const std::filesystem::path csv = Out("bad.csv");
  std::ofstream(csv) << "scene_id,im_id,obj_id,score,R,t,time\n"
                        "0,0,1,1,1 0 0 0 1 0 0 0 1,0 0 600,-1\n"
                        "0,0,1,one,1 0 0 0 1 0 0 0 1,0 0 600,-1\n";
  const auto bad = RunPalletlab("score --dataset " + Dataset().string() + " --results " +
                                csv.string() + " --out " + Out("bad").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("palletlab score: "));
  EXPECT_THAT(bad.err, HasSubstr("bad.csv:3"));
}

TEST_F(ScoreCommandTest, PageRendersInHeadlessChromiumWithEverySectionAndNoScriptError) {
  const auto [found, path] = Shell("command -v chromium");
  ASSERT_EQ(found, 0) << "chromium is not installed: this test needs Debian's `chromium` package "
                         "(listed in tools/debian-packages.txt; apt-get install -y chromium)";
  const auto truth = RunPalletlab("score --dataset " + Dataset().string() +
                                  " --results truth --perturb-mm 1 --perturb-wrong 0.5 --out " +
                                  Out("page").string());
  ASSERT_EQ(truth.exit_code, 0) << truth.err;
  const std::filesystem::path page = std::filesystem::absolute(Out("page") / "report.html");
  const std::string profile = (Out("page") / "chromium-profile").string();
  const auto [status, dom] = Shell(
      "timeout 120 chromium --headless --disable-gpu --no-sandbox --user-data-dir=" + profile +
      " --dump-dom file://" + page.string() + " 2>/dev/null");
  ASSERT_EQ(status, 0) << "chromium --dump-dom failed";
  for (const std::string& id : ReportSectionIds())
    EXPECT_THAT(dom, HasSubstr("id=\"" + id + "\"")) << "section " << id;
  // The page's script runs to its end and reports no error through window.onerror.
  EXPECT_THAT(dom, HasSubstr("<pre id=\"script-errors\"></pre>"));
  EXPECT_THAT(dom, HasSubstr("id=\"script-status\" hidden=\"\">ok</span>"));
  EXPECT_THAT(dom, HasSubstr("data:image/png;base64,"));
  // Self-contained: nothing is fetched from elsewhere.
  EXPECT_THAT(Slurp(page), ::testing::Not(HasSubstr("http://www.example")));
  EXPECT_THAT(Slurp(page), ::testing::Not(HasSubstr("src=\"http")));
}

TEST(ReportHtml, Base64AndEscaping) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(EscapeHtml("<a href='x'>&\"</a>"), "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;");
}

}  // namespace
}  // namespace palletlab::tools
