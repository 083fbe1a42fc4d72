// A temporary folder for one test, removed when it goes out of scope. It lives in /dev/shm when
// there is one, because the dataset writer fsyncs every file and a disk makes tests slow. The name
// holds the process id, so the same test run twice in parallel (ctest -j, Release and ASan) never
// shares a folder.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace palletlab::testing {

class TempFolder {
 public:
  explicit TempFolder(const std::string& name)
      : path_((std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                         : std::filesystem::temp_directory_path()) /
              ("palletlab_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempFolder() { std::filesystem::remove_all(path_); }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;

  const std::filesystem::path& Path() const { return path_; }

  // Creates the folder `relative` inside this one; returns its path.
  std::filesystem::path Subfolder(const std::filesystem::path& relative) const {
    std::filesystem::create_directories(path_ / relative);
    return path_ / relative;
  }

  // Writes `bytes` to `relative` inside the folder (parent folders created); returns the path.
  std::filesystem::path Write(const std::filesystem::path& relative,
                              const std::string& bytes) const {
    std::filesystem::path file = path_ / relative;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << bytes;
    return file;
  }

 private:
  std::filesystem::path path_;
};

// The name of the running GoogleTest test, for a TempFolder per test of a fixture.
inline std::string CurrentTestName() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

}  // namespace palletlab::testing
