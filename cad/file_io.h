// Small, careful file primitives shared by the mesh readers and writers (DESIGN §6): reading a
// whole file with a size cap, and publishing a file atomically (temporary name in the same folder,
// fsync, rename, fsync of the folder) so an interrupted write never leaves a half-written file.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace palletlab::cad {

// The bytes of a regular file. Throws std::runtime_error "FILE: reason" when the file is missing,
// not a regular file, larger than `max_bytes`, or unreadable.
std::string ReadFileCapped(const std::filesystem::path& file, std::size_t max_bytes);

// Writes `bytes` to `file` atomically: a temporary file in the same folder is written, flushed to
// disk and renamed over `file`; the folder is then synced. Throws std::runtime_error naming the
// file on any failure (the temporary is removed).
void WriteFileAtomically(const std::filesystem::path& file, std::string_view bytes);

}  // namespace palletlab::cad
