#include "facecap/pipeline/output_folder.h"

#include <unistd.h>

#include <system_error>

#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {

namespace fs = std::filesystem;

OutputFolder::OutputFolder(fs::path destination) : destination_(std::move(destination)) {
  if (destination_.filename().empty()) destination_ = destination_.parent_path();
  if (fs::exists(destination_) && !fs::is_directory(destination_)) {
    throw BadInput(destination_.string(), "is a file, not a folder",
                   "give --out a folder to write the results into");
  }
  fs::path parent = destination_.parent_path();
  if (parent.empty()) parent = ".";
  EnsureWritableDirectory(parent);
  if (fs::exists(destination_)) EnsureWritableDirectory(destination_);
  staging_ =
      parent / ("." + destination_.filename().string() + ".partial-" + std::to_string(::getpid()));
  std::error_code error;
  fs::remove_all(staging_, error);
  EnsureWritableDirectory(staging_);
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code error;
  fs::remove_all(staging_, error);
}

void OutputFolder::Commit() {
  std::error_code error;
  if (!fs::exists(destination_)) {
    fs::rename(staging_, destination_, error);
    if (error) {
      throw Failure(destination_.string(),
                    "cannot move the results into place: " + error.message());
    }
    committed_ = true;
    return;
  }
  for (const fs::directory_entry& entry : fs::directory_iterator(staging_)) {
    const fs::path target = destination_ / entry.path().filename();
    if (fs::is_directory(target) && !fs::is_directory(entry.path())) fs::remove_all(target);
    if (fs::is_directory(entry.path())) fs::remove_all(target, error);
    fs::rename(entry.path(), target, error);
    if (error) {
      throw Failure(target.string(), "cannot move the result into place: " + error.message());
    }
  }
  fs::remove_all(staging_, error);
  committed_ = true;
}

}  // namespace facecap
