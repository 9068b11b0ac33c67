#pragma once
// Scratch paths of a test: in the temporary folder, named after the test and this process,
// so that parallel test runs never share one.

#include <filesystem>
#include <string>

#include <unistd.h>

namespace torsomorph::test {

/// temp/torsomorph_<pid>_<name> (the name last, so that it keeps its extension).
inline std::filesystem::path scratch_name(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("torsomorph_" + std::to_string(::getpid()) + "_" + name);
}

/// The same, removed first if it is there.
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path p = scratch_name(name);
  std::filesystem::remove_all(p);
  return p;
}

}  // namespace torsomorph::test
