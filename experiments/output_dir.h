#pragma once
/// @file
/// Writing a result folder all at once: files go to a temporary sibling folder that is
/// renamed to the destination at the end, so a failed run leaves nothing half-written.

#include <filesystem>
#include <string>

namespace torsomorph {

class OutputDir {
 public:
  /// Prepares a temporary folder next to `destination`. Throws if `destination` exists and
  /// is not a folder.
  explicit OutputDir(std::filesystem::path destination);
  /// Removes the temporary folder unless `commit` was called.
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Path of a file inside the temporary folder.
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  /// Writes a text file into the temporary folder.
  void write(const std::string& name, const std::string& content) const;
  /// Replaces `destination` (and what it held) by the temporary folder.
  void commit();
  const std::filesystem::path& destination() const { return destination_; }

 private:
  std::filesystem::path destination_, staging_;
  bool committed_ = false;
};

}  // namespace torsomorph
