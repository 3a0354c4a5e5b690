#include "facecap/pipeline/output_folder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "facecap/util/error.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

class OutputFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("facecap_output_folder_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  static void Write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }
  static std::string Read(const fs::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  size_t Entries() const {
    return std::distance(fs::directory_iterator(root_), fs::directory_iterator());
  }
  fs::path root_;
};

TEST_F(OutputFolderTest, CommitMovesANewFolderIntoPlace) {
  const fs::path out = root_ / "result";
  {
    OutputFolder folder(out);
    Write(folder / "a.csv", "a");
    EXPECT_FALSE(fs::exists(out));
    folder.Commit();
  }
  EXPECT_EQ(Read(out / "a.csv"), "a");
  EXPECT_EQ(Entries(), 1u);  // No staging folder left.
}

TEST_F(OutputFolderTest, WithoutCommitNothingIsLeft) {
  const fs::path out = root_ / "result";
  {
    OutputFolder folder(out);
    Write(folder / "a.csv", "a");
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(Entries(), 0u);
}

TEST_F(OutputFolderTest, CommitIntoAnExistingFolderReplacesFilesOfTheSameName) {
  const fs::path out = root_ / "result";
  fs::create_directories(out);
  Write(out / "a.csv", "old");
  Write(out / "keep.txt", "keep");
  {
    OutputFolder folder(out);
    Write(folder / "a.csv", "new");
    folder.Commit();
  }
  EXPECT_EQ(Read(out / "a.csv"), "new");
  EXPECT_EQ(Read(out / "keep.txt"), "keep");
  EXPECT_EQ(Entries(), 1u);
}

TEST_F(OutputFolderTest, AFileInTheWayIsBadInput) {
  Write(root_ / "file", "x");
  try {
    OutputFolder folder(root_ / "file");
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
  }
  EXPECT_THROW(OutputFolder(root_ / "file" / "result"), Error);
}

}  // namespace
}  // namespace facecap
