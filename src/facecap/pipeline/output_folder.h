#pragma once

// A result folder written all or nothing (DESIGN.md, Contracts): every output goes into a
// staging folder beside the destination (".<name>.partial-<pid>"), which Commit() moves into
// place: renamed as a whole when the destination does not exist, else file by file (each rename
// atomic, replacing the older file of the same name). A folder never committed is removed by
// the destructor, so a failed run leaves nothing that looks like a result.

#include <filesystem>

namespace facecap {

class OutputFolder {
 public:
  // Throws facecap::Error (kBadInput) naming `destination` when it (or its parent) cannot be
  // created or written, or when it is a file.
  explicit OutputFolder(std::filesystem::path destination);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Where the outputs are written until Commit().
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& destination() const { return destination_; }
  std::filesystem::path operator/(const std::filesystem::path& name) const {
    return staging_ / name;
  }

  // Throws facecap::Error (kFailure) naming the file when a rename fails.
  void Commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace facecap
