// kRendererRevision pins what the renderer draws: two small frames (the aluminium spool and the
// glass tube of the thesis protocol, at the spec's default render settings) must render as this
// revision's golden images. A change that draws them differently must bump kRendererRevision
// (so that no dataset resumes across it) and record the new revision's images:
//
//   PALLETLAB_RECORD_GOLDEN=1 build/release/tests/sim/test_sim_generator_version
//
// writes tests/sim/golden/renderer_revision_<N>_frame<k>.png for the current N.
#include "sim/generator_version.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <numeric>
#include <string>

#include "scenes/dataset_reader.h"
#include "scenes/dataset_spec.h"
#include "scenes/default_rig.h"
#include "scenes/image_png.h"
#include "sim/dataset_generation.h"
#include "tests/scenes/dataset_fixtures.h"

namespace palletlab::sim {
namespace {

constexpr int kFrames = 2;

scenes::DatasetSpec PinnedSpec() {
  scenes::DatasetSpec spec;  // thesis_protocol: the default lights, sensor and render settings
  spec.thesis_protocol.parts = {"spool", "glass_tube"};
  spec.thesis_protocol.max_poses = 1;
  spec.thesis_protocol.yaw_steps = 1;
  scenes::DefaultRigOptions rig;
  rig.width_px = 96;
  rig.height_px = 72;
  rig.region_mm = 120;
  spec.base.rig = scenes::DefaultRig(rig);
  return spec;
}

std::filesystem::path GoldenFile(int frame) {
  return std::filesystem::path(PALLETLAB_SOURCE_DIR) / "tests" / "sim" / "golden" /
         ("renderer_revision_" + std::to_string(kRendererRevision) + "_frame" +
          std::to_string(frame) + ".png");
}

TEST(RendererRevision, PinnedFramesRenderAsThisRevisionsGoldenImages) {
  const scenes::testing::TempFolder folder("renderer_revision");
  DatasetGenerationOptions options;
  options.out_folder = folder.Path().string();
  options.threads = 2;
  options.frames = std::make_pair(0, kFrames);
  GenerateDataset(options, PinnedSpec());
  const scenes::DatasetReader reader(folder.Path());
  const bool record = std::getenv("PALLETLAB_RECORD_GOLDEN") != nullptr;
  for (int frame = 0; frame < kFrames; ++frame) {
    const scenes::GrayImage image = reader.ReadFrameGray(frame).left.gray;
    if (record) {
      scenes::WritePngFile(image, GoldenFile(frame));
      continue;
    }
    ASSERT_TRUE(std::filesystem::exists(GoldenFile(frame)))
        << GoldenFile(frame) << " is missing: kRendererRevision " << kRendererRevision
        << " has no golden images; record them (see this file's comment)";
    const scenes::GrayImage golden = scenes::ReadGrayPngFile(GoldenFile(frame));
    ASSERT_EQ(image.width_px, golden.width_px);
    ASSERT_EQ(image.height_px, golden.height_px);
    // Embree picks its kernels by the CPU (SSE, AVX2, AVX-512), which may move a hit in its last
    // bits and so flip a few silhouette pixels' samples. Measured on an AVX-512 machine with the
    // kernels forced to SSE2, SSE4.2, AVX and AVX2: at most 13 of the 6912 pixels differ; with a
    // maximum path depth of 4 instead of 5, 758 of the glass tube's do.
    const int differing = std::inner_product(image.pixels.begin(),
                                             image.pixels.end(),
                                             golden.pixels.begin(),
                                             0,
                                             std::plus<>(),
                                             std::not_equal_to<>());
    EXPECT_LE(differing, static_cast<int>(image.pixels.size() / 100))
        << "frame " << frame << ": " << differing << " of " << image.pixels.size()
        << " pixels differ from " << GoldenFile(frame)
        << ". The renderer draws differently: bump sim::kRendererRevision and record the new "
           "revision's images (see this file's comment).";
  }
  if (record) GTEST_SKIP() << "recorded the golden images of revision " << kRendererRevision;
}

}  // namespace
}  // namespace palletlab::sim
