#include "scenes/dataset_writer.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstring>
#include <regex>
#include <stdexcept>
#include <system_error>

#include "cad/file_io.h"
#include "scenes/bop_json.h"
#include "scenes/calibration_file.h"
#include "scenes/dataset_spec.h"
#include "scenes/model_files.h"
#include "scenes/scene_json.h"

namespace palletlab::scenes {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// "a different spec (at /spec/seed: 3 there, 4 now; ...)": the first three JSON paths where two
// dataset.json texts differ, for the refusal to resume.
std::string DescribeDifference(const std::string& there_text, const std::string& now_text) {
  const json there = json::parse(there_text, nullptr, false);
  const json now = json::parse(now_text, nullptr, false);
  const auto value_at = [](const json& root, const std::string& path) {
    const json::json_pointer pointer(path);
    if (!root.contains(pointer)) return std::string("nothing");
    std::string text = root.at(pointer).dump();
    return text.size() > 60 ? text.substr(0, 57) + "..." : text;
  };
  std::string differences;
  int listed = 0;
  const json patch = json::diff(there, now);
  for (const json& op : patch) {
    if (listed++ == 3) break;
    const std::string path = op.at("path").get<std::string>();
    differences += (differences.empty() ? "" : "; ") + path + ": " + value_at(there, path) +
                   " there, " + value_at(now, path) + " now";
  }
  if (patch.size() > 3) differences += "; and " + std::to_string(patch.size() - 3) + " more";
  return "a different spec, seed, generator, model list or library versions (at " + differences +
         ")";
}

// `info` with its spec as this version writes it: a key an older text lacks reads as its default,
// so two infos compare (and a refusal names what differs) by meaning. A spec this version cannot
// read stays as it is, and so differs from any spec it writes.
DatasetInfo AsWrittenNow(DatasetInfo info) {
  try {
    info.spec_json = DatasetSpecToJson(DatasetSpecFromJson(info.spec_json, "dataset.json"));
  } catch (const std::exception&) {
  }
  return info;
}

constexpr std::size_t kMaxJsonBytes = std::size_t{1} << 30;
constexpr const char* kFolderKinds[] = {"scene_camera", "scene_gt", "scene_gt_info", "features"};
constexpr Side kSides[] = {Side::kLeft, Side::kRight};

std::string StagingKey(const std::string& kind, Side side) {
  return kind + "_" + std::string(SideSuffix(side));
}

// The frame's entries of every folder-level file, keyed like the files without ".json".
json StagingJson(const FrameTruth& frame) {
  json staging = json::object();
  for (const Side side : kSides) {
    const ViewTruth& view = side == Side::kLeft ? frame.left : frame.right;
    json gt = json::array();
    json info = json::array();
    json features = json::array();
    for (size_t i = 0; i < view.gt.size(); ++i) {
      gt.push_back(ToJson(view.gt[i]));
      info.push_back(ToJson(view.gt_info[i]));
      features.push_back(ToJson(view.features[i]));
    }
    staging[StagingKey("scene_camera", side)] = ToJson(view.camera);
    staging[StagingKey("scene_gt", side)] = gt;
    staging[StagingKey("scene_gt_info", side)] = info;
    staging[StagingKey("features", side)] = features;
  }
  json world = json::array();
  for (const GtWorld& w : frame.world) world.push_back(ToJson(w));
  staging["scene_gt_world"] = world;
  return staging;
}

// A file left behind by cad::WriteFileAtomically: "." + name + "." + 6 mkstemp characters.
bool IsStaleTemporary(const fs::path& file) {
  static const std::regex kPattern(R"(\..+\.[A-Za-z0-9]{6})");
  return std::regex_match(file.filename().string(), kPattern);
}

int RemoveStaleTemporaries(const fs::path& folder) {
  int removed = 0;
  std::vector<fs::path> stale;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_regular_file() && IsStaleTemporary(entry.path())) stale.push_back(entry.path());
  }
  for (const fs::path& file : stale) {
    std::error_code error;
    if (fs::remove(file, error)) ++removed;
  }
  return removed;
}

}  // namespace

DatasetWriter::DatasetWriter(const fs::path& folder,
                             DatasetInfo info,
                             const DatasetWriterOptions& options)
    : folder_(folder), info_(std::move(info)), options_(options) {
  if (info_.frames_per_scene <= 0) {
    throw std::invalid_argument("DatasetWriter: DatasetInfo::frames_per_scene must be positive");
  }
  info_.library_versions = LibraryVersions();
  fs::create_directories(folder_);
  const fs::path lock_file = folder_ / ".writer.lock";
  lock_fd_ = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) {
    throw std::runtime_error(lock_file.string() + ": cannot open: " + std::strerror(errno));
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    throw std::runtime_error(folder_.string() + ": another DatasetWriter is writing this dataset");
  }
  try {
    const std::string info_text = DatasetInfoToJson(info_);
    const fs::path info_file = folder_ / "dataset.json";
    if (fs::exists(info_file)) {
      const std::string existing = cad::ReadFileCapped(info_file, kMaxJsonBytes);
      // Compare what the texts mean, so a reformatted file, or one written before a spec key
      // with a default was added, still resumes.
      const DatasetInfo found = AsWrittenNow(DatasetInfoFromJson(existing, info_file.string()));
      const DatasetInfo wanted = AsWrittenNow(DatasetInfoFromJson(info_text, "<new dataset.json>"));
      if (found != wanted) {
        throw std::runtime_error(
            info_file.string() + ": the dataset there was made from " +
            DescribeDifference(DatasetInfoToJson(found), DatasetInfoToJson(wanted)) +
            "; refusing to resume into it (choose another folder, or remove "
            "this one to render anew)");
      }
    } else {
      cad::WriteFileAtomically(info_file, info_text);
    }
    report_.removed_temporaries = RemoveStaleTemporaries(folder_);
    const fs::path test_folder = folder_ / "test";
    if (fs::is_directory(test_folder)) {
      for (const fs::directory_entry& entry : fs::directory_iterator(test_folder)) {
        const std::string name = entry.path().filename().string();
        if (!entry.is_directory() || name.size() != 6 ||
            name.find_first_not_of("0123456789") != std::string::npos) {
          continue;
        }
        const fs::path manifest_file = entry.path() / kManifestFile;
        FrameManifest manifest = ReadManifestFile(manifest_file);
        bool dropped = false;
        for (auto it = manifest.begin(); it != manifest.end();) {
          const std::optional<std::string> problem =
              options_.verify_hashes ? FindMismatch(it->second, entry.path()) : std::nullopt;
          if (problem) {
            report_.redone.push_back("im_id " + std::to_string(it->first) + ": " + *problem);
            spdlog::warn("dataset: frame {} will be redone: {}", it->first, *problem);
            it = manifest.erase(it);
            dropped = true;
          } else {
            ++it;
          }
        }
        // Forget dropped frames on disk at once, so a second interruption cannot revive them.
        if (dropped) WriteManifestFile(manifest, manifest_file);
        report_.finished_frames += static_cast<int>(manifest.size());
        if (!manifest.empty()) manifests_[std::stoi(name)] = std::move(manifest);
      }
    }
  } catch (...) {
    ::close(lock_fd_);
    throw;
  }
}

DatasetWriter::~DatasetWriter() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

bool DatasetWriter::IsFrameDone(int im_id) const {
  const int scene_id = SceneIdOfFrame(im_id, info_.frames_per_scene);
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto folder = manifests_.find(scene_id);
  return folder != manifests_.end() && folder->second.count(im_id) > 0;
}

std::vector<int> DatasetWriter::DoneFrames() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<int> done;
  for (const auto& [scene_id, manifest] : manifests_) {
    for (const auto& [im_id, entry] : manifest) done.push_back(im_id);
  }
  return done;
}

void DatasetWriter::WriteFrame(const FrameTruth& frame) {
  frame.Check();
  const int scene_id = SceneIdOfFrame(frame.im_id, info_.frames_per_scene);
  const fs::path scene_folder = folder_ / SceneFolder(scene_id);
  ManifestEntry entry;
  // Each file is hashed from the bytes written, so no file is read back.
  const auto publish = [&](const fs::path& relative, const std::string& bytes) {
    const fs::path file = scene_folder / relative;
    fs::create_directories(file.parent_path());
    cad::WriteFileAtomically(file, bytes);
    entry.file_hashes[relative.generic_string()] = Fnv1a64(bytes);
  };
  for (const Side side : kSides) {
    const ViewTruth& view = side == Side::kLeft ? frame.left : frame.right;
    publish(GrayFile(side, frame.im_id), EncodePng(view.gray));
    if (!view.rgb.Empty()) publish(RgbFile(side, frame.im_id), EncodePng(view.rgb));
    publish(DepthFile(side, frame.im_id), EncodePng(view.depth));
    for (size_t i = 0; i < view.masks.size(); ++i) {
      publish(MaskFile(side, frame.im_id, static_cast<int>(i), false), EncodePng(view.masks[i]));
      publish(MaskFile(side, frame.im_id, static_cast<int>(i), true),
              EncodePng(view.masks_visib[i]));
    }
  }
  publish(SceneSpecFile(frame.im_id), SceneToJson(frame.scene));
  publish(StagingFile(frame.im_id), StagingJson(frame).dump() + "\n");

  const std::lock_guard<std::mutex> lock(mutex_);
  FrameManifest& manifest = manifests_[scene_id];
  manifest[frame.im_id] = std::move(entry);
  WriteManifestFile(manifest, scene_folder / kManifestFile);
}

void DatasetWriter::WriteModels(const std::vector<cad::Part>& parts) {
  WriteModelFiles(parts, folder_ / "models");
}

void DatasetWriter::WriteCalibration(const StereoRig& rig, const RectificationOptions& options) {
  WriteCalibrationFile(rig, folder_ / kCalibrationFile, options);
}

void DatasetWriter::Finish() {
  std::map<int, FrameManifest> manifests;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    manifests = manifests_;
  }
  for (const auto& [scene_id, manifest] : manifests) {
    const fs::path scene_folder = folder_ / SceneFolder(scene_id);
    std::map<std::string, std::map<int, json>> files;  // staging key → im_id → entry
    for (const auto& [im_id, entry] : manifest) {
      const fs::path staging_file = scene_folder / StagingFile(im_id);
      const json staging =
          ParseJsonText(cad::ReadFileCapped(staging_file, kMaxJsonBytes), staging_file.string());
      for (const auto& [key, value] : staging.items()) files[key][im_id] = value;
    }
    for (const char* kind : kFolderKinds) {
      for (const Side side : kSides) {
        cad::WriteFileAtomically(scene_folder / FolderJsonFile(kind, side),
                                 DumpFrameMap(files[StagingKey(kind, side)]));
      }
    }
    cad::WriteFileAtomically(scene_folder / kSceneGtWorldFile,
                             DumpFrameMap(files["scene_gt_world"]));
  }
}

std::ostream& operator<<(std::ostream& os, const DatasetResumeReport& report) {
  os << "DatasetResumeReport(finished_frames=" << report.finished_frames
     << ", removed_temporaries=" << report.removed_temporaries << ", redone=[";
  for (size_t i = 0; i < report.redone.size(); ++i) os << (i ? "; " : "") << report.redone[i];
  return os << "])";
}

}  // namespace palletlab::scenes
