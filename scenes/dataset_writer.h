// Writes a dataset in the layout of scenes/dataset_layout.h (DESIGN §3.2), so that a generation
// interrupted at any moment resumes without redoing or corrupting finished frames (DESIGN §6).
//
// How a frame is written (WriteFrame, safe to call from several threads for different frames):
//   1. its own files, each atomically (temporary name in the same folder, fsync, rename):
//      gray/depth/mask/mask_visib PNGs of both sides (and rgb for an RGB sensor),
//      scenes/IIIIII.json (the scene spec), and the
//      staging file .frames/IIIIII.json holding the frame's entries of every folder-level JSON;
//   2. then, under the writer's lock, its entry (file list + FNV-1a hashes) is added to the scene
//      folder's manifest.json, which is rewritten atomically. That entry is the commit point.
// Finish() assembles the folder-level files (scene_camera_*, scene_gt_*, scene_gt_info_*,
// features_*, scene_gt_world) of every folder from the staging files of its finished frames,
// in im_id order, each atomically; the staging files stay, so a dataset can later be extended.
// Reopening a folder removes stale temporaries, re-hashes every finished frame (when
// verify_hashes) and forgets frames whose files are missing or changed, which are then redone.
// Because every byte written depends only on the frame's content, resuming gives exactly the
// files of an uninterrupted run. A lock file (flock on .writer.lock) keeps out a second writer.
#pragma once

#include <filesystem>
#include <map>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

#include "cad/part.h"
#include "scenes/dataset_layout.h"
#include "scenes/frame_manifest.h"
#include "scenes/stereo_rig.h"

namespace palletlab::scenes {

struct DatasetWriterOptions {
  // Re-hash the files of every finished frame when opening an existing dataset (reads all of
  // it); false trusts the manifest.
  bool verify_hashes = true;
};

// What opening found.
struct DatasetResumeReport {
  int finished_frames = 0;          // frames kept as done
  int removed_temporaries = 0;      // stale temporary files deleted
  std::vector<std::string> redone;  // "im_id N: reason" for each frame dropped as corrupt

  bool operator==(const DatasetResumeReport&) const = default;
};

class DatasetWriter {
 public:
  // Creates the dataset in `folder` or resumes it. Throws std::runtime_error when dataset.json
  // there records a different DatasetInfo (after filling library_versions), when another writer
  // holds the folder, or on file errors (naming the file).
  DatasetWriter(const std::filesystem::path& folder,
                DatasetInfo info,
                const DatasetWriterOptions& options = {});
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  const DatasetResumeReport& ResumeReport() const { return report_; }
  const DatasetInfo& Info() const { return info_; }

  bool IsFrameDone(int im_id) const;
  std::vector<int> DoneFrames() const;  // increasing

  // Writes one frame (see above). Runs frame.Check(). Thread-safe; two calls for the same
  // im_id at once are a precondition violation.
  void WriteFrame(const FrameTruth& frame);

  // models/ (scenes/model_files.h) and calibration.yml (scenes/calibration_file.h), atomically.
  void WriteModels(const std::vector<cad::Part>& parts);
  void WriteCalibration(const StereoRig& rig, const RectificationOptions& options = {});

  // Assembles the folder-level JSON files from the finished frames. May be called repeatedly.
  void Finish();

 private:
  std::filesystem::path folder_;
  DatasetInfo info_;
  DatasetWriterOptions options_;
  DatasetResumeReport report_;
  int lock_fd_ = -1;
  mutable std::mutex mutex_;                // guards manifests_
  std::map<int, FrameManifest> manifests_;  // scene_id → manifest
};

std::ostream& operator<<(std::ostream& os, const DatasetResumeReport& report);

}  // namespace palletlab::scenes
