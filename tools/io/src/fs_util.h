#pragma once
// Non-throwing file-system helpers shared by the tools/io sources (private to vio_io).

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "vio/core/status.h"

namespace vio::io::internal {

/// Entries of `dir`; std::filesystem's range-for would throw on a read error mid-listing.
inline Status ListDirectory(const std::filesystem::path& dir, std::vector<std::filesystem::path>* entries) {
  std::error_code error;
  std::filesystem::directory_iterator it(dir, error);
  for (const std::filesystem::directory_iterator end; !error && it != end; it.increment(error)) {
    entries->push_back(it->path());
  }
  if (error) return Status::Error(dir.string() + ": cannot list folder: " + error.message());
  return Status::Ok();
}

}  // namespace vio::io::internal
