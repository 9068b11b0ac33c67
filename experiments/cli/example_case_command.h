#pragma once
/// @file
/// `torsomorph example-case KIND --out FILE`: one of the bundled synthetic cases, or
/// (`aasce --csv FILE --line N`) one real radiograph of an AASCE landmark CSV as a case.

#include <filesystem>
#include <string>

namespace torsomorph {

/// Checks `out` before any work, writes atomically, replaces a file only with `force`.
/// `csv` and `line` are for the kind `aasce` only (InputError if given with another kind, or
/// missing, or if the CSV has no such line).
int run_example_case(const std::string& kind, const std::filesystem::path& out, bool force, const std::filesystem::path& csv = {},
                     int line = 0);

}  // namespace torsomorph
