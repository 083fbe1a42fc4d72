#include "cad/mesh_import.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/version.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "cad/gltf_io.h"
#include "cad/ply_io.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PALLETLAB_SANITIZER_RESERVES_ADDRESS_SPACE 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define PALLETLAB_SANITIZER_RESERVES_ADDRESS_SPACE 1
#endif
#endif

namespace palletlab::cad {
namespace {

std::runtime_error ImportError(const std::filesystem::path& file, const std::string& reason) {
  return std::runtime_error(file.string() + ": " + reason);
}

// ---------------------------------------------------------------------------------------------
// Routing and pre-checks from the file's bytes.

enum class Route { kTinygltf, kPly, kAssimp };

struct RawMesh {
  TriangleMesh mesh;  // file units, file frame
  std::string importer;
  std::vector<std::string> notes;
};

std::string LowerExtension(const std::filesystem::path& file) {
  std::string extension = file.extension().string();
  if (!extension.empty() && extension[0] == '.') extension.erase(0, 1);
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) {
    return static_cast<char>(std::tolower(c));
  });
  return extension;
}

std::string ReadHead(const std::filesystem::path& file, std::size_t bytes) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw ImportError(file, "cannot open for reading");
  std::string head(bytes, '\0');
  stream.read(head.data(), static_cast<std::streamsize>(bytes));
  head.resize(static_cast<std::size_t>(stream.gcount()));
  return head;
}

char FirstNonSpace(const std::string& head) {
  for (const char c : head) {
    if (!std::isspace(static_cast<unsigned char>(c))) return c;
  }
  return '\0';
}

// The content decides where glTF and PLY go, whatever the extension says, so a renamed file can
// never reach assimp's glTF or PLY importers.
Route ChooseRoute(const std::string& extension, const std::string& head) {
  if (head.compare(0, 4, "glTF") == 0) return Route::kTinygltf;
  if (head.compare(0, 4, "ply\n") == 0 || head.compare(0, 5, "ply\r\n") == 0) return Route::kPly;
  if (extension == "gltf" || extension == "glb") return Route::kTinygltf;
  if (extension == "ply") return Route::kPly;
  // A JSON document is glTF or nothing assimp should see (assimp's glTF 1/2 importers).
  if (FirstNonSpace(head) == '{') return Route::kTinygltf;
  return Route::kAssimp;
}

std::uint32_t LittleEndianU32(const std::string& bytes, std::size_t offset) {
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) {
    value = (value << 8) | static_cast<unsigned char>(bytes[offset + static_cast<std::size_t>(i)]);
  }
  return value;
}

// assimp decides binary vs ASCII STL by whether the size is exactly 84 + 50 n; a truncated binary
// file whose header starts with "solid" would be parsed as text. Decide it here and fail clearly.
void PrecheckStl(const std::filesystem::path& file, const std::string& head, std::uintmax_t size) {
  const bool has_nul = head.find('\0') != std::string::npos;
  const bool starts_solid = head.compare(0, 5, "solid") == 0;
  if (size >= 84 && size == 84 + 50 * static_cast<std::uintmax_t>(LittleEndianU32(head, 80))) {
    return;  // binary STL with a consistent size
  }
  if (starts_solid && !has_nul) return;  // ASCII STL
  if (size < 84) {
    throw ImportError(file,
                      "too short for a binary STL (" + std::to_string(size) +
                          " bytes, the header alone is 84) and not ASCII STL");
  }
  const std::uint32_t count = LittleEndianU32(head, 80);
  throw ImportError(file,
                    "truncated or corrupt binary STL: its header says " + std::to_string(count) +
                        " triangles (" + std::to_string(84 + 50 * std::uintmax_t{count}) +
                        " bytes) but the file has " + std::to_string(size) + " bytes");
}

// assimp's OFF importer reserves what the header claims before reading; check the claim against
// the size (a vertex line takes at least 6 bytes, a face line at least 8).
void PrecheckOff(const std::filesystem::path& file, const std::string& head, std::uintmax_t size) {
  std::istringstream stream(head);
  std::string keyword;
  stream >> keyword;
  if (keyword.find("OFF") == std::string::npos) return;  // let assimp judge it
  std::string line;
  std::getline(stream, line);  // rest of the keyword line (may hold the counts)
  std::istringstream counts_stream(line);
  long double vertices = 0;
  long double faces = 0;
  if (!(counts_stream >> vertices >> faces) && !(stream >> vertices >> faces)) return;
  if (vertices < 0 || faces < 0 || vertices * 6 + faces * 8 > static_cast<long double>(size)) {
    throw ImportError(file,
                      "OFF header claims " + std::to_string(static_cast<double>(vertices)) +
                          " vertices and " + std::to_string(static_cast<double>(faces)) +
                          " faces, more than a " + std::to_string(size) + "-byte file can hold");
  }
}

void PrecheckForAssimp(const std::filesystem::path& file,
                       const std::string& extension,
                       const std::string& head,
                       std::uintmax_t size) {
  // assimp 5.2.5 over-reads the heap converting UTF-32 text (DESIGN §6).
  if (head.size() >= 4 && (head.compare(0, 4, std::string("\xFF\xFE\x00\x00", 4)) == 0 ||
                           head.compare(0, 4, std::string("\x00\x00\xFE\xFF", 4)) == 0)) {
    throw ImportError(file, "starts with a UTF-32 byte-order mark; save it as ASCII or UTF-8");
  }
  if (extension == "stl") PrecheckStl(file, head, size);
  if (extension == "off") PrecheckOff(file, head, size);
}

// ---------------------------------------------------------------------------------------------
// assimp with its file access confined to the model's folder.

class CappedFileStream : public Assimp::IOStream {
 public:
  CappedFileStream(std::FILE* handle, std::size_t size) : handle_(handle), size_(size) {}
  ~CappedFileStream() override { std::fclose(handle_); }
  size_t Read(void* buffer, size_t size, size_t count) override {
    return std::fread(buffer, size, count, handle_);
  }
  size_t Write(const void*, size_t, size_t) override { return 0; }
  aiReturn Seek(size_t offset, aiOrigin origin) override {
    const int whence = origin == aiOrigin_SET   ? SEEK_SET
                       : origin == aiOrigin_CUR ? SEEK_CUR
                                                : SEEK_END;
    return std::fseek(handle_, static_cast<long>(offset), whence) == 0 ? aiReturn_SUCCESS
                                                                       : aiReturn_FAILURE;
  }
  size_t Tell() const override { return static_cast<size_t>(std::ftell(handle_)); }
  size_t FileSize() const override { return size_; }
  void Flush() override {}

 private:
  std::FILE* handle_;
  std::size_t size_;
};

// Opens only regular files inside `folder` (after resolving symbolic links and `..`), read-only,
// up to `max_bytes`; records every refusal so the import can report it (e.g. `mtllib ../../x`).
class ConfinedIOSystem : public Assimp::IOSystem {
 public:
  ConfinedIOSystem(std::filesystem::path folder,
                   std::size_t max_bytes,
                   std::vector<std::string>* refused)
      : folder_(std::move(folder)), max_bytes_(max_bytes), refused_(refused) {}

  bool Exists(const char* name) const override { return Resolve(name, false).has_value(); }
  char getOsSeparator() const override { return '/'; }

  Assimp::IOStream* Open(const char* name, const char* mode) override {
    if (mode == nullptr || std::strchr(mode, 'w') || std::strchr(mode, 'a') ||
        std::strchr(mode, '+')) {
      refused_->push_back("refused to write '" + std::string(name ? name : "") + "'");
      return nullptr;
    }
    const std::optional<std::filesystem::path> path = Resolve(name, true);
    if (!path) return nullptr;
    std::error_code error;
    const std::uintmax_t size = std::filesystem::file_size(*path, error);
    std::FILE* handle = std::fopen(path->c_str(), "rb");
    if (handle == nullptr || error) {
      if (handle) std::fclose(handle);
      return nullptr;
    }
    return new CappedFileStream(handle, static_cast<std::size_t>(size));
  }

  void Close(Assimp::IOStream* stream) override { delete stream; }

 private:
  std::optional<std::filesystem::path> Resolve(const char* name, bool record) const {
    if (name == nullptr || *name == '\0') return std::nullopt;
    std::filesystem::path candidate(name);
    if (candidate.is_relative()) candidate = folder_ / candidate;
    std::error_code error;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(candidate, error);
    std::string why;
    if (error) {
      why = "cannot resolve";
    } else if (std::mismatch(folder_.begin(), folder_.end(), canonical.begin(), canonical.end())
                   .first != folder_.end()) {
      why = "outside the model's folder " + folder_.string();
    } else if (!std::filesystem::is_regular_file(canonical, error)) {
      why = "not a regular file";
    } else if (std::filesystem::file_size(canonical, error) > max_bytes_ || error) {
      why = "larger than the limit of " + std::to_string(max_bytes_) + " bytes";
    } else {
      return canonical;
    }
    // Missing files are not worth a note (assimp probes for optional companions).
    if (record && !(why == "not a regular file" && !std::filesystem::exists(canonical, error))) {
      refused_->push_back("refused to open '" + std::string(name) + "': " + why);
    }
    return std::nullopt;
  }

  std::filesystem::path folder_;
  std::size_t max_bytes_;
  std::vector<std::string>* refused_;
};

RawMesh LoadWithAssimp(const MeshImportOptions& options,
                       const std::filesystem::path& file,
                       const std::string& extension) {
  RawMesh raw;
  raw.importer = "assimp:" + extension;
  std::vector<std::string> refused;
  Assimp::Importer importer;
  importer.SetIOHandler(new ConfinedIOSystem(file.parent_path(), options.max_file_bytes, &refused));
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  constexpr unsigned int kFlags = aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                  aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                                  aiProcess_PreTransformVertices;
  const aiScene* scene = importer.ReadFile(file.string(), kFlags);
  for (std::string& line : refused) raw.notes.push_back(std::move(line));
  if (scene == nullptr) {
    std::string reason = importer.GetErrorString();
    if (reason.empty()) reason = "unknown error";
    std::string refusals;
    for (const std::string& note : raw.notes) refusals += "; " + note;
    throw ImportError(file, "assimp could not read it: " + reason + refusals);
  }
  if (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) {
    raw.notes.push_back("assimp marked the scene incomplete");
  }
  int skipped_faces = 0;
  for (unsigned int m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (mesh == nullptr || mesh->mVertices == nullptr) continue;
    const int base = static_cast<int>(raw.mesh.vertices_mm.size());
    for (unsigned int v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      raw.mesh.vertices_mm.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned int f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3 || face.mIndices == nullptr) {
        ++skipped_faces;
        continue;
      }
      if (raw.mesh.triangles.size() >= options.max_triangles) {
        throw ImportError(file,
                          "more than " + std::to_string(options.max_triangles) + " triangles");
      }
      auto global = [&](unsigned int local) {
        return local < mesh->mNumVertices ? base + static_cast<int>(local) : -1;
      };
      raw.mesh.triangles.emplace_back(
          global(face.mIndices[0]), global(face.mIndices[1]), global(face.mIndices[2]));
    }
  }
  if (skipped_faces > 0) {
    raw.notes.push_back("skipped " + std::to_string(skipped_faces) + " non-triangle faces");
  }
  return raw;
}

RawMesh LoadRaw(const MeshImportOptions& options,
                const std::filesystem::path& file,
                Route route,
                const std::string& extension) {
  switch (route) {
    case Route::kTinygltf: {
      GltfReadResult gltf = ReadGltf(file, options.max_file_bytes, options.max_triangles);
      return RawMesh{std::move(gltf.mesh), "tinygltf", std::move(gltf.notes)};
    }
    case Route::kPly:
      return RawMesh{ReadPly(file, options.max_file_bytes), "palletlab:ply", {}};
    case Route::kAssimp:
      return LoadWithAssimp(options, file, extension);
  }
  throw std::logic_error("LoadRaw: unknown route");
}

// ---------------------------------------------------------------------------------------------
// The child process and its wire format (child → parent through a pipe).

class WireWriter {
 public:
  void U64(std::uint64_t value) { Raw(&value, sizeof(value)); }
  void Text(const std::string& text) {
    U64(text.size());
    bytes_ += text;
  }
  void Raw(const void* data, std::size_t size) {
    bytes_.append(static_cast<const char*>(data), size);
  }
  const std::string& Bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class WireReader {
 public:
  WireReader(const std::filesystem::path& file, const std::string& bytes)
      : file_(file), bytes_(bytes) {}
  std::uint64_t U64() {
    std::uint64_t value = 0;
    Raw(&value, sizeof(value));
    return value;
  }
  std::string Text() {
    const std::uint64_t size = Count(1);
    std::string text = bytes_.substr(pos_, size);
    pos_ += size;
    return text;
  }
  // A count of items of `item_bytes` each that must fit in what is left.
  std::uint64_t Count(std::size_t item_bytes) {
    const std::uint64_t count = U64();
    if (count > (bytes_.size() - pos_) / item_bytes)
      throw ImportError(file_, "importer process sent a malformed result");
    return count;
  }
  void Raw(void* data, std::size_t size) {
    if (bytes_.size() - pos_ < size)
      throw ImportError(file_, "importer process sent a truncated result");
    std::memcpy(data, bytes_.data() + pos_, size);
    pos_ += size;
  }

 private:
  const std::filesystem::path& file_;
  const std::string& bytes_;
  std::size_t pos_ = 0;
};

constexpr std::uint64_t kWireOk = 0x4f4b;
constexpr std::uint64_t kWireError = 0x4552;

std::string SerializeRaw(const RawMesh& raw) {
  WireWriter wire;
  wire.U64(kWireOk);
  wire.Text(raw.importer);
  wire.U64(raw.notes.size());
  for (const std::string& note : raw.notes) wire.Text(note);
  wire.U64(raw.mesh.vertices_mm.size());
  for (const Eigen::Vector3d& v : raw.mesh.vertices_mm) wire.Raw(v.data(), 3 * sizeof(double));
  wire.U64(raw.mesh.triangles.size());
  for (const Eigen::Vector3i& t : raw.mesh.triangles) wire.Raw(t.data(), 3 * sizeof(int));
  return wire.Bytes();
}

std::string SerializeError(const std::string& message) {
  WireWriter wire;
  wire.U64(kWireError);
  wire.Text(message);
  return wire.Bytes();
}

RawMesh DeserializeRaw(const std::filesystem::path& file, const std::string& bytes) {
  WireReader wire(file, bytes);
  const std::uint64_t status = wire.U64();
  if (status == kWireError) throw std::runtime_error(wire.Text());
  if (status != kWireOk) throw ImportError(file, "importer process sent a malformed result");
  RawMesh raw;
  raw.importer = wire.Text();
  const std::uint64_t notes = wire.Count(8);
  for (std::uint64_t i = 0; i < notes; ++i) raw.notes.push_back(wire.Text());
  raw.mesh.vertices_mm.resize(wire.Count(3 * sizeof(double)));
  for (Eigen::Vector3d& v : raw.mesh.vertices_mm) wire.Raw(v.data(), 3 * sizeof(double));
  raw.mesh.triangles.resize(wire.Count(3 * sizeof(int)));
  for (Eigen::Vector3i& t : raw.mesh.triangles) wire.Raw(t.data(), 3 * sizeof(int));
  return raw;
}

bool WriteAllToFd(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t written = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (written < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(written);
  }
  return true;
}

// Runs in the forked child: only this thread exists, so no logging (spdlog's mutex may be held by
// a thread of the parent that does not exist here); glibc's malloc is fork-safe. Never returns.
[[noreturn]] void RunChild(const MeshImportOptions& options,
                           const std::filesystem::path& file,
                           Route route,
                           const std::string& extension,
                           int fd) {
  const rlim_t cpu = static_cast<rlim_t>(options.cpu_limit_s);
  const rlimit cpu_limit{cpu, cpu + 1};  // soft limit: SIGXCPU; hard limit: SIGKILL
  ::setrlimit(RLIMIT_CPU, &cpu_limit);
#ifndef PALLETLAB_SANITIZER_RESERVES_ADDRESS_SPACE
  const rlim_t bytes = static_cast<rlim_t>(options.memory_limit_mb) * 1024 * 1024;
  const rlimit memory_limit{bytes, bytes};
  ::setrlimit(RLIMIT_AS, &memory_limit);
#endif
  std::string message;
  try {
    message = SerializeRaw(LoadRaw(options, file, route, extension));
  } catch (const std::bad_alloc&) {
    message = SerializeError(file.string() + ": importer ran out of memory (limit " +
                             std::to_string(options.memory_limit_mb) + " MB)");
  } catch (const std::exception& e) {
    message = SerializeError(e.what());
  } catch (...) {
    message = SerializeError(file.string() + ": importer threw an unknown exception");
  }
  WriteAllToFd(fd, message);
  ::close(fd);
  ::_exit(0);
}

RawMesh LoadIsolated(const MeshImportOptions& options,
                     const std::filesystem::path& file,
                     Route route,
                     const std::string& extension) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw ImportError(file, std::string("cannot create a pipe: ") + std::strerror(errno));
  }
  std::fflush(nullptr);  // so buffered output is not written twice
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw ImportError(file,
                      std::string("cannot fork the importer process: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    RunChild(options, file, route, extension, fds[1]);
  }
  ::close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(options.timeout_s));
  std::string bytes;
  bool timed_out = false;
  char chunk[1 << 16];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd poll_fd{fds[0], POLLIN, 0};
    const int ready =
        ::poll(&poll_fd, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno != EINTR) break;
    if (ready <= 0) continue;
    const ssize_t got = ::read(fds[0], chunk, sizeof(chunk));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;  // EOF: the child finished or died
    bytes.append(chunk, static_cast<std::size_t>(got));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    throw ImportError(file,
                      "importer did not finish within " + std::to_string(options.timeout_s) +
                          " s (killed; a hang in the importer?)");
  }
  if (WIFSIGNALED(status)) {
    const int signal = WTERMSIG(status);
    if (signal == SIGXCPU || (signal == SIGKILL && bytes.empty())) {
      throw ImportError(file,
                        "importer exceeded its CPU limit of " +
                            std::to_string(options.cpu_limit_s) + " s (killed by signal " +
                            std::to_string(signal) + ")");
    }
    throw ImportError(
        file,
        "importer crashed (signal " + std::to_string(signal) + ", " + strsignal(signal) + ")");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw ImportError(
        file, "importer process failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")");
  }
  return DeserializeRaw(file, bytes);
}

// ---------------------------------------------------------------------------------------------
// Units and axes.

double MillimetresPer(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMillimetre:
    case LengthUnit::kFileDefault:
      return 1.0;
    case LengthUnit::kCentimetre:
      return 10.0;
    case LengthUnit::kMetre:
      return 1000.0;
    case LengthUnit::kInch:
      return 25.4;
  }
  return 1.0;
}

}  // namespace

void MeshImportOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("MeshImportOptions: " + what);
  };
  if (!(scale > 0.0) || !std::isfinite(scale)) fail("scale must be finite and > 0");
  if (cpu_limit_s < 1) fail("cpu_limit_s must be >= 1");
  if (memory_limit_mb < 64) fail("memory_limit_mb must be >= 64");
  if (!(timeout_s > 0.0) || !std::isfinite(timeout_s)) fail("timeout_s must be finite and > 0");
  if (!(min_size_mm > 0.0) || !(max_size_mm > min_size_mm) || !std::isfinite(max_size_mm)) {
    fail("need 0 < min_size_mm < max_size_mm < inf");
  }
  if (max_file_bytes == 0) fail("max_file_bytes must be > 0");
  if (max_triangles == 0) fail("max_triangles must be > 0");
  repair.Check();
}

MeshImportResult ImportMesh(const MeshImportOptions& options, const std::filesystem::path& file) {
  options.Check();
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(file, error);
  if (error || !std::filesystem::exists(status)) throw ImportError(file, "no such file");
  if (!std::filesystem::is_regular_file(status)) throw ImportError(file, "not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(file, error);
  if (error) throw ImportError(file, "cannot read its size: " + error.message());
  if (size == 0) throw ImportError(file, "empty file");
  if (size > options.max_file_bytes) {
    throw ImportError(file,
                      "file is " + std::to_string(size) + " bytes, over max_file_bytes = " +
                          std::to_string(options.max_file_bytes));
  }
  // Canonical, so the confinement folder is the real folder and messages name the real file.
  const std::filesystem::path canonical = std::filesystem::canonical(file, error);
  if (error) throw ImportError(file, "cannot resolve the path: " + error.message());

  const std::string extension = LowerExtension(canonical);
  const std::string head = ReadHead(canonical, 512);
  const Route route = ChooseRoute(extension, head);
  if (route == Route::kAssimp) PrecheckForAssimp(file, extension, head, size);

  RawMesh raw;
  try {
    raw = options.isolate ? LoadIsolated(options, canonical, route, extension)
                          : LoadRaw(options, canonical, route, extension);
  } catch (const std::bad_alloc&) {
    throw ImportError(file, "out of memory while importing");
  }

  MeshImportResult result;
  result.importer = raw.importer;
  result.notes = std::move(raw.notes);
  const bool gltf = route == Route::kTinygltf;

  // Units.
  const LengthUnit unit = options.units != LengthUnit::kFileDefault ? options.units
                          : gltf                                    ? LengthUnit::kMetre
                                                                    : LengthUnit::kMillimetre;
  result.mm_per_file_unit = MillimetresPer(unit) * options.scale;
  std::ostringstream units_note;
  units_note << "units: " << unit
             << (options.units != LengthUnit::kFileDefault ? " (as requested)"
                 : gltf                                    ? " (glTF spec)"
                        : " (assumed: the format carries no unit)")
             << ", scale " << options.scale << " → ×" << result.mm_per_file_unit << " to mm";
  result.notes.push_back(units_note.str());

  // Up axis.
  result.file_up_axis = options.up_axis != UpAxis::kFileDefault ? options.up_axis
                        : gltf                                  ? UpAxis::kY
                                                                : UpAxis::kZ;
  std::ostringstream axis_note;
  axis_note << "up axis: " << result.file_up_axis
            << (options.up_axis != UpAxis::kFileDefault ? " (as requested)"
                : gltf                                  ? " (glTF spec)"
                                                        : " (assumed)")
            << (result.file_up_axis == UpAxis::kY ? ", turned +90° about x to +z up" : ", kept");
  result.notes.push_back(axis_note.str());

  for (Eigen::Vector3d& v : raw.mesh.vertices_mm) {
    v *= result.mm_per_file_unit;
    if (result.file_up_axis == UpAxis::kY) v = Eigen::Vector3d(v.x(), -v.z(), v.y());
  }

  const int raw_triangles = static_cast<int>(raw.mesh.triangles.size());
  MeshRepairResult repaired = RepairMesh(options.repair, raw.mesh);
  result.mesh = std::move(repaired.mesh);
  result.repairs = std::move(repaired.repairs);
  result.dropped_triangles = repaired.DroppedTriangles();
  result.merged_vertices = repaired.merged_vertices;
  result.edges = repaired.edges;

  if (result.mesh.triangles.empty()) {
    if (raw_triangles == 0) throw ImportError(file, "contains no triangles (" + raw.importer + ")");
    std::string why;
    for (const std::string& repair : result.repairs) why += "; " + repair;
    throw ImportError(file, "no valid triangle left after cleaning" + why);
  }
  const Eigen::Vector3d extent_mm = BoundingBox(result.mesh).Size();
  const double largest_mm = extent_mm.maxCoeff();
  if (largest_mm > options.max_size_mm || largest_mm < options.min_size_mm) {
    std::ostringstream reason;
    reason << "absurd size: " << largest_mm << " mm across after conversion (accepted "
           << options.min_size_mm << " to " << options.max_size_mm
           << " mm); wrong units? set MeshImportOptions::units or scale";
    throw ImportError(file, reason.str());
  }
  for (const std::string& repair : result.repairs) {
    spdlog::warn("{}: {}", file.string(), repair);
  }
  for (const std::string& note : result.notes) {
    spdlog::debug("{}: {}", file.string(), note);
  }
  return result;
}

std::string AssimpVersion() {
  return std::to_string(aiGetVersionMajor()) + "." + std::to_string(aiGetVersionMinor()) + "." +
         std::to_string(aiGetVersionPatch()) + " (revision " +
         std::to_string(aiGetVersionRevision()) + ")";
}

std::ostream& operator<<(std::ostream& os, LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kFileDefault:
      return os << "file default";
    case LengthUnit::kMillimetre:
      return os << "mm";
    case LengthUnit::kCentimetre:
      return os << "cm";
    case LengthUnit::kMetre:
      return os << "m";
    case LengthUnit::kInch:
      return os << "inch";
  }
  return os << "?";
}

std::ostream& operator<<(std::ostream& os, UpAxis axis) {
  switch (axis) {
    case UpAxis::kFileDefault:
      return os << "file default";
    case UpAxis::kZ:
      return os << "+z";
    case UpAxis::kY:
      return os << "+y";
  }
  return os << "?";
}

std::ostream& operator<<(std::ostream& os, const MeshImportResult& result) {
  os << "MeshImportResult{importer=" << result.importer << ", " << result.mesh
     << ", mm_per_file_unit=" << result.mm_per_file_unit << ", file_up_axis=" << result.file_up_axis
     << ", dropped_triangles=" << result.dropped_triangles
     << ", merged_vertices=" << result.merged_vertices << ", " << result.edges << "}";
  return os;
}

}  // namespace palletlab::cad
