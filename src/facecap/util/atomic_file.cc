#include "facecap/util/atomic_file.h"

#include <unistd.h>

#include <fstream>
#include <system_error>

#include "facecap/util/error.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

fs::path TemporaryPathFor(const fs::path& path) {
  // The process id keeps two runs writing into one folder from sharing a temporary file.
  std::string name = ".";
  name += path.stem().string();
  name += ".partial-" + std::to_string(::getpid());
  name += path.extension().string();
  return path.parent_path() / name;
}

}  // namespace

AtomicFile::AtomicFile(fs::path path)
    : path_(std::move(path)), temporary_path_(TemporaryPathFor(path_)) {}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove(temporary_path_, ignored);
  }
}

void AtomicFile::Commit() {
  std::error_code error;
  fs::rename(temporary_path_, path_, error);
  if (error) {
    throw Failure(path_.string(), "cannot move the finished file into place: " + error.message(),
                  "check that the folder is writable");
  }
  committed_ = true;
}

void WriteFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  AtomicFile file(path);
  {
    std::ofstream stream(file.temporary_path(), std::ios::binary | std::ios::trunc);
    if (!stream) {
      throw Failure(path.string(), "cannot open for writing",
                    "check that the folder exists and is writable");
    }
    write(stream);
    stream.flush();
    if (!stream) throw Failure(path.string(), "write failed", "check the free disk space");
  }
  file.Commit();
}

void EnsureWritableDirectory(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir)) {
    throw BadInput(
        dir.string(),
        "cannot create the output folder" + (error ? ": " + error.message() : std::string()),
        "choose a folder you can write to");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw BadInput(dir.string(), "the output folder is not writable",
                   "choose a folder you can write to");
  }
}

}  // namespace facecap
