#pragma once
// Shared helpers for the test suites.

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace vio::test {

/// Folder of the real EuRoC material (../shared/data); VIO_DATA_DIR overrides the CMake default.
inline std::string SharedDataDir() {
  if (const char* env = std::getenv("VIO_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return VIO_DEFAULT_DATA_DIR;
}

inline bool SharedDataAvailable() { return std::filesystem::exists(SharedDataDir() + "/README.md"); }

/// A fresh, empty temporary folder for one test.
inline std::string MakeTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("vio_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace vio::test
