#pragma once

// Every output is written to a temporary file beside it and renamed into place (DESIGN.md,
// Contracts), so an interrupted or failed run never leaves a half-written file that looks whole.

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

namespace facecap {

// Writes `path` through `write`; the file appears only once `write` returned and the stream is
// flushed without error. Throws facecap::Error (kFailure) naming the path when it cannot.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

// For writers that need a file name of their own (cv::VideoWriter, tinygltf): write to
// temporary_path(), then Commit(). A file never committed is removed by the destructor.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Same extension as the final path, so that writers choosing a format by it still work.
  const std::filesystem::path& temporary_path() const { return temporary_path_; }
  const std::filesystem::path& path() const { return path_; }
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temporary_path_;
  bool committed_ = false;
};

// Creates `dir` (and parents) or throws facecap::Error (kBadInput) saying it cannot be written.
void EnsureWritableDirectory(const std::filesystem::path& dir);

}  // namespace facecap
