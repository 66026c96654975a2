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

/// CI sets VIO_REQUIRE_SHARED_DATA=1: there, missing real data fails a test instead of skipping it.
inline bool SharedDataRequired() {
  const char* env = std::getenv("VIO_REQUIRE_SHARED_DATA");
  return env != nullptr && std::string(env) == "1";
}

}  // namespace vio::test

/// First statement of a test that reads ../shared/data: skips it (saying why) where the data is
/// absent, fails it where the data is required.
#define VIO_SKIP_WITHOUT_SHARED_DATA()                                                                       \
  do {                                                                                                       \
    if (!::vio::test::SharedDataAvailable()) {                                                               \
      if (::vio::test::SharedDataRequired()) FAIL() << "no shared data at " << ::vio::test::SharedDataDir(); \
      GTEST_SKIP() << "no shared data at " << ::vio::test::SharedDataDir();                                  \
    }                                                                                                        \
  } while (false)

namespace vio::test {

/// A fresh, empty temporary folder for one test.
inline std::string MakeTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("vio_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace vio::test
