// The manifest of finished frames of one scene folder (DESIGN §3.2, §6: "record finished frames
// with their hashes"): test/SSSSSS/manifest.json maps each finished im_id to the files it wrote
// and a 64-bit FNV-1a hash of each file's bytes. A frame counts as done only when its entry is
// present and every file still hashes to it, so a resumed generation skips finished frames and
// redoes missing, partial or corrupted ones.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace palletlab::scenes {

// 64-bit FNV-1a (offset basis 0xcbf29ce484222325, prime 0x100000001b3). Hand-written because no
// library in the build offers a hash: OpenSSL's libcrypto is not a dependency, and this is 5
// lines. It detects truncation and corruption, not tampering.
std::uint64_t Fnv1a64(std::string_view bytes);

struct ManifestEntry {
  // Path relative to the scene folder ("gray_left/000003.png") → FNV-1a 64 of the file's bytes.
  std::map<std::string, std::uint64_t> file_hashes;

  bool operator==(const ManifestEntry&) const = default;
};

using FrameManifest = std::map<int, ManifestEntry>;  // im_id → entry

// {"<im_id>": {"<relative path>": "<16 hex digits>", ...}, ...}, one frame per line.
std::string ManifestToJson(const FrameManifest& manifest);
// Throws std::runtime_error naming `file` and the JSON path for malformed text.
FrameManifest ManifestFromJson(const std::string& text, const std::string& file);

// An absent file is an empty manifest. Writing is atomic.
FrameManifest ReadManifestFile(const std::filesystem::path& file);
void WriteManifestFile(const FrameManifest& manifest, const std::filesystem::path& file);

// The entry for the files under `scene_folder` as they are now (hashing each named file).
ManifestEntry HashFiles(const std::filesystem::path& scene_folder,
                        const std::vector<std::string>& relative_paths);

// The first file of `entry` that is missing, unreadable or whose bytes no longer hash to the
// recorded value, with the reason; nothing when the frame is intact.
std::optional<std::string> FindMismatch(const ManifestEntry& entry,
                                        const std::filesystem::path& scene_folder);

std::ostream& operator<<(std::ostream& os, const ManifestEntry& entry);

}  // namespace palletlab::scenes
