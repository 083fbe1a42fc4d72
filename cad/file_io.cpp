#include "cad/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace palletlab::cad {
namespace {

std::runtime_error FileError(const std::filesystem::path& file, const std::string& reason) {
  return std::runtime_error(file.string() + ": " + reason);
}

// Writes all of `bytes` to `fd`, retrying on short writes and EINTR.
bool WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t written = ::write(fd, bytes.data(), bytes.size());
    if (written < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes.remove_prefix(static_cast<std::size_t>(written));
  }
  return true;
}

}  // namespace

std::string ReadFileCapped(const std::filesystem::path& file, std::size_t max_bytes) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(file, error);
  if (error || !std::filesystem::exists(status)) throw FileError(file, "no such file");
  if (!std::filesystem::is_regular_file(status)) throw FileError(file, "not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(file, error);
  if (error) throw FileError(file, "cannot read its size: " + error.message());
  if (size > max_bytes) {
    throw FileError(file,
                    "file is " + std::to_string(size) + " bytes, over the limit of " +
                        std::to_string(max_bytes) + " bytes");
  }
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw FileError(file, "cannot open for reading");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  stream.read(bytes.data(), static_cast<std::streamsize>(size));
  if (stream.gcount() != static_cast<std::streamsize>(size)) {
    throw FileError(file, "read failed (file changed while reading?)");
  }
  return bytes;
}

void WriteFileAtomically(const std::filesystem::path& file, std::string_view bytes) {
  const std::filesystem::path folder =
      file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  // mkstemp gives a unique name in the target folder, so the rename stays on one file system.
  // Built by appends: GCC 12 warns falsely (-Wrestrict) on the equivalent operator+ chain.
  std::string temp_leaf(".");
  temp_leaf.append(file.filename().string()).append(".XXXXXX");
  std::string temp_name = (folder / temp_leaf).string();
  const int fd = ::mkstemp(temp_name.data());
  if (fd < 0) {
    throw FileError(file, std::string("cannot create a temporary file: ") + std::strerror(errno));
  }
  const bool ok = WriteAll(fd, bytes) && ::fchmod(fd, 0644) == 0 && ::fsync(fd) == 0;
  const int saved_errno = errno;
  ::close(fd);
  if (!ok) {
    ::unlink(temp_name.c_str());
    throw FileError(file, std::string("write failed: ") + std::strerror(saved_errno));
  }
  if (::rename(temp_name.c_str(), file.c_str()) != 0) {
    const int rename_errno = errno;
    ::unlink(temp_name.c_str());
    throw FileError(file, std::string("rename failed: ") + std::strerror(rename_errno));
  }
  // The rename is durable only once the folder entry is on disk.
  const int folder_fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (folder_fd >= 0) {
    ::fsync(folder_fd);
    ::close(folder_fd);
  }
}

}  // namespace palletlab::cad
