#pragma once
/// @file
/// `torsomorph example-case KIND --out FILE`: one of the bundled synthetic cases.

#include <filesystem>
#include <string>

namespace torsomorph {

/// Checks `out` before any work, writes atomically, replaces a file only with `force`.
int run_example_case(const std::string& kind, const std::filesystem::path& out, bool force);

}  // namespace torsomorph
