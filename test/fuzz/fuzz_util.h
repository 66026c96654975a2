#pragma once
// Helpers shared by the libFuzzer harnesses: the readers under test take paths, so each input is
// written to a file in a per-process scratch folder first.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include <sys/stat.h>

namespace vio::fuzz {

/// A scratch folder for this process, created once (under $TMPDIR, else /tmp) and reused: the
/// harnesses overwrite the same files on every input.
inline const std::string& ScratchDir() {
  static const std::string kDir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/vio_fuzz_XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    return pattern;
  }();
  return kDir;
}

/// `ScratchDir()/relative` (its parent folders created) holding exactly the fuzzer's bytes.
inline std::string WriteScratchFile(const std::string& relative, const uint8_t* data, size_t size) {
  std::string path = ScratchDir() + "/" + relative;
  for (size_t slash = path.find('/', ScratchDir().size() + 1); slash != std::string::npos;
       slash = path.find('/', slash + 1)) {
    mkdir(path.substr(0, slash).c_str(), 0700);
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();
  return path;
}

}  // namespace vio::fuzz
