#pragma once
/// @file
/// Result folders that never cost a user a file.
///
/// A result folder is written into a hidden staging folder beside its destination and
/// moved into place at the end in one atomic exchange (Linux `renameat2` with
/// `RENAME_EXCHANGE`), so the destination is never missing and never half-written. Each
/// result folder holds a marker, `.torsomorph-result`, naming the command that wrote it and
/// every file it wrote. An existing destination is replaced only when it is such a folder,
/// written by the same command and holding nothing else; anything else (a user's folder, a
/// folder holding an input, a file) is refused with an InputError before any work starts.
/// Staging folders are removed on SIGINT, SIGTERM and SIGHUP, and stale ones (left by a
/// killed process) are swept by the next run that writes beside them.

#include <filesystem>
#include <string>
#include <vector>

#include "core/input_file.h"

namespace torsomorph {

/// Name of the marker file in every result folder.
inline constexpr const char* kResultMarker = ".torsomorph-result";

/// Why `dir` is not a result folder of `command` that may be replaced, or "" when it is.
std::string replaceable_result_problem(const std::filesystem::path& dir, const std::string& command);

struct OutputOptions {
  std::string command = "fit";  ///< recorded in the marker; only results of the same command are replaced
  std::string option = "--out"; ///< how the destination was given, for messages
  /// Inputs of the run (case file, template folder, parameter file): the destination may
  /// neither be one of them, nor hold one, nor lie inside one.
  std::vector<std::filesystem::path> inputs;
  /// Other destinations the run may commit to instead, as suffixes of the destination's
  /// name (for example ".not-converged"): checked up front like the destination.
  std::vector<std::string> alternative_suffixes;
};

class OutputDir {
 public:
  /// Checks the destination (and its alternatives), sweeps stale staging folders beside it,
  /// creates missing parent folders and the staging folder. Throws InputError naming the
  /// option and the path for an empty path, `.` or `..`, a file, a symbolic link, a folder
  /// that is not a replaceable result, a folder holding an input, or a parent that cannot
  /// be written. Trailing slashes are ignored.
  explicit OutputDir(const std::filesystem::path& destination, OutputOptions options = {});
  /// Removes the staging folder unless `commit` was called.
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Path of a file inside the staging folder.
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  /// Writes a file into the staging folder (parent folders created).
  void write(const std::string& name, const std::string& content) const;
  /// Writes the marker and moves the staging folder into place: the destination, or the
  /// destination with one of the declared alternative suffixes. An earlier result there is
  /// exchanged atomically and then removed. Returns the final path.
  std::filesystem::path commit(const std::string& suffix = "");
  /// The destination as checked (absolute, without trailing slashes).
  const std::filesystem::path& destination() const { return destination_; }

 private:
  std::filesystem::path destination_, staging_;
  std::string given_;  // the destination as given, for messages
  OutputOptions options_;
  bool committed_ = false;
  int slot_ = -1;  // in the signal handler's list of folders to remove
};

/// Checks that `file` can be written by write_file_atomically, without writing it (so that
/// a command can refuse a destination before its work); returns it absolute.
std::filesystem::path check_output_file(const std::filesystem::path& file, bool overwrite, const std::string& option = "--out");

/// Writes one file atomically (a hidden temporary sibling renamed over it). An existing
/// file is replaced only with `overwrite`; a folder, an empty path or a trailing slash is
/// an InputError naming `option`.
void write_file_atomically(const std::filesystem::path& file, const std::string& content, bool overwrite,
                           const std::string& option = "--out");

}  // namespace torsomorph
