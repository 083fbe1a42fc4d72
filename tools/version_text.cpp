// `palletlab --version`: what this build is and what it is linked with. Versions are asked of the
// libraries at run time where they can tell; the rest are the versions CMake found.
#include <fmt/format.h>
#include <oneapi/tbb/version.h>
#include <spdlog/version.h>

#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <sstream>

#include "sim/embree_scene.h"
#include "sim/generator_version.h"
#include "tools/command.h"

namespace palletlab::tools {

std::string VersionText() {
  std::ostringstream text;
  text << "palletlab " << PALLETLAB_VERSION << " (renderer revision " << sim::kRendererRevision
       << ")\n"
       << "  Embree        " << sim::EmbreeVersion() << "\n"
       << "  assimp        " << PALLETLAB_ASSIMP_VERSION << "\n"
       << "  tinygltf      " << PALLETLAB_TINYGLTF_VERSION << "\n"
       << "  OpenCV        " << cv::getVersionString() << "\n"
       << "  Eigen         " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "."
       << EIGEN_MINOR_VERSION << "\n"
       << "  oneTBB        " << TBB_runtime_version() << "\n"
       << "  nlohmann_json " << NLOHMANN_JSON_VERSION_MAJOR << "." << NLOHMANN_JSON_VERSION_MINOR
       << "." << NLOHMANN_JSON_VERSION_PATCH << "\n"
       << "  CLI11         " << CLI11_VERSION << "\n"
       << "  spdlog        " << SPDLOG_VER_MAJOR << "." << SPDLOG_VER_MINOR << "."
       << SPDLOG_VER_PATCH << "\n"
       << "  fmt           " << FMT_VERSION / 10000 << "." << FMT_VERSION / 100 % 100 << "."
       << FMT_VERSION % 100;
  return text.str();
}

}  // namespace palletlab::tools
