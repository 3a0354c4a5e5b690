#include "facecap/util/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("facecap_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadAll(const fs::path& path) {
  std::ifstream stream(path);
  std::stringstream text;
  text << stream.rdbuf();
  return text.str();
}

TEST(WriteFileAtomically, WritesTheWholeFile) {
  const fs::path dir = FreshDir("atomic_ok");
  WriteFileAtomically(dir / "a.csv", [](std::ostream& out) { out << "x,y\n1,2\n"; });
  EXPECT_EQ(ReadAll(dir / "a.csv"), "x,y\n1,2\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(WriteFileAtomically, AWriterThatThrowsLeavesNothingBehind) {
  const fs::path dir = FreshDir("atomic_throw");
  EXPECT_THROW(WriteFileAtomically(dir / "a.csv",
                                   [](std::ostream& out) {
                                     out << "half";
                                     throw std::runtime_error("interrupted");
                                   }),
               std::runtime_error);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(WriteFileAtomically, KeepsTheOldFileUntilTheNewOneIsComplete) {
  const fs::path dir = FreshDir("atomic_keep");
  WriteFileAtomically(dir / "a.txt", [](std::ostream& out) { out << "old"; });
  EXPECT_THROW(
      WriteFileAtomically(dir / "a.txt", [](std::ostream&) { throw std::runtime_error("stop"); }),
      std::runtime_error);
  EXPECT_EQ(ReadAll(dir / "a.txt"), "old");
}

TEST(WriteFileAtomically, AMissingFolderIsAFailureNamingThePath) {
  const fs::path path = FreshDir("atomic_missing") / "no" / "such" / "a.txt";
  try {
    WriteFileAtomically(path, [](std::ostream& out) { out << "x"; });
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kFailure);
    EXPECT_NE(std::string(error.what()).find(path.string()), std::string::npos);
  }
}

TEST(AtomicFile, AnUncommittedFileIsRemoved) {
  const fs::path dir = FreshDir("atomic_uncommitted");
  {
    AtomicFile file(dir / "v.mkv");
    EXPECT_EQ(file.temporary_path().extension(), ".mkv");
    std::ofstream(file.temporary_path()) << "data";
    EXPECT_TRUE(fs::exists(file.temporary_path()));
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AtomicFile, CommitMovesIntoPlace) {
  const fs::path dir = FreshDir("atomic_commit");
  {
    AtomicFile file(dir / "v.bin");
    std::ofstream(file.temporary_path()) << "data";
    file.Commit();
  }
  EXPECT_EQ(ReadAll(dir / "v.bin"), "data");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(EnsureWritableDirectory, AFolderUnderAFileIsBadInput) {
  const fs::path dir = FreshDir("atomic_dir");
  std::ofstream(dir / "file") << "x";
  try {
    EnsureWritableDirectory(dir / "file" / "out");
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    EXPECT_NE(error.where().find("out"), std::string::npos);
  }
  EnsureWritableDirectory(dir / "a" / "b");
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
}

}  // namespace
}  // namespace facecap
