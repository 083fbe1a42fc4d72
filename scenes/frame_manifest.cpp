#include "scenes/frame_manifest.h"

#include <cstdio>
#include <system_error>

#include "cad/file_io.h"
#include "scenes/bop_json.h"
#include "scenes/json_reader.h"

namespace palletlab::scenes {
namespace {

constexpr std::size_t kMaxFrameFileBytes = std::size_t{1} << 30;
constexpr std::size_t kMaxManifestBytes = std::size_t{1} << 28;

std::string HashToHex(std::uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

std::optional<std::uint64_t> HexToHash(const std::string& text) {
  if (text.size() != 16) return std::nullopt;
  std::uint64_t hash = 0;
  for (char c : text) {
    int digit = 0;
    if (c >= '0' && c <= '9') {
      digit = c - '0';
    } else if (c >= 'a' && c <= 'f') {
      digit = c - 'a' + 10;
    } else {
      return std::nullopt;
    }
    hash = (hash << 4) | static_cast<std::uint64_t>(digit);
  }
  return hash;
}

}  // namespace

std::uint64_t Fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  return hash;
}

std::string ManifestToJson(const FrameManifest& manifest) {
  std::map<int, nlohmann::json> entries;
  for (const auto& [im_id, entry] : manifest) {
    nlohmann::json files = nlohmann::json::object();
    for (const auto& [path, hash] : entry.file_hashes) files[path] = HashToHex(hash);
    entries.emplace(im_id, files);
  }
  return DumpFrameMap(entries);
}

FrameManifest ManifestFromJson(const std::string& text, const std::string& file) {
  FrameManifest manifest;
  const JsonLocation root{file, ""};
  for (const auto& [im_id, files] : ParseFrameMap(text, file)) {
    const JsonLocation at = root.Child(std::to_string(im_id));
    if (!files.is_object()) ThrowJsonError(at, "expected an object of file → hash");
    ManifestEntry entry;
    for (const auto& [path, hash_json] : files.items()) {
      std::string hash_text;
      ReadJsonValue(hash_json, at.Child(path), hash_text);
      const std::optional<std::uint64_t> hash = HexToHash(hash_text);
      if (!hash) ThrowJsonError(at.Child(path), "expected 16 lowercase hex digits");
      if (path.empty() || path.front() == '/' || path.find("..") != std::string::npos) {
        ThrowJsonError(at.Child(path), "file name must be a relative path inside the folder");
      }
      entry.file_hashes.emplace(path, *hash);
    }
    manifest.emplace(im_id, std::move(entry));
  }
  return manifest;
}

FrameManifest ReadManifestFile(const std::filesystem::path& file) {
  std::error_code error;
  if (!std::filesystem::exists(file, error)) return {};
  return ManifestFromJson(cad::ReadFileCapped(file, kMaxManifestBytes), file.string());
}

void WriteManifestFile(const FrameManifest& manifest, const std::filesystem::path& file) {
  cad::WriteFileAtomically(file, ManifestToJson(manifest));
}

ManifestEntry HashFiles(const std::filesystem::path& scene_folder,
                        const std::vector<std::string>& relative_paths) {
  ManifestEntry entry;
  for (const std::string& path : relative_paths) {
    entry.file_hashes[path] = Fnv1a64(cad::ReadFileCapped(scene_folder / path, kMaxFrameFileBytes));
  }
  return entry;
}

std::optional<std::string> FindMismatch(const ManifestEntry& entry,
                                        const std::filesystem::path& scene_folder) {
  for (const auto& [path, hash] : entry.file_hashes) {
    std::string bytes;
    try {
      bytes = cad::ReadFileCapped(scene_folder / path, kMaxFrameFileBytes);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    if (Fnv1a64(bytes) != hash) {
      return (scene_folder / path).string() + ": content hash " + HashToHex(Fnv1a64(bytes)) +
             " differs from the manifest's " + HashToHex(hash);
    }
  }
  return std::nullopt;
}

std::ostream& operator<<(std::ostream& os, const ManifestEntry& entry) {
  os << "ManifestEntry{";
  bool first = true;
  for (const auto& [path, hash] : entry.file_hashes) {
    os << (first ? "" : ", ") << path << ": " << HashToHex(hash);
    first = false;
  }
  return os << "}";
}

}  // namespace palletlab::scenes
