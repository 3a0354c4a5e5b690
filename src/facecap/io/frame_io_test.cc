#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "facecap/io/frame_sink.h"
#include "facecap/io/frame_source.h"
#include "facecap/io/matroska_uids.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

fs::path TestDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facecap_frame_io_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Frames that exercise a lossless codec: uniform noise (incompressible, every grey level) and a
// smooth gradient with a few saturated pixels.
std::vector<cv::Mat> TestFrames(cv::Size size, int count) {
  std::mt19937 rng(3);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < count; ++i) {
    cv::Mat frame(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        frame.at<uint8_t>(y, x) = i % 2 == 0 ? static_cast<uint8_t>(rng() & 255)
                                             : static_cast<uint8_t>((x + y + i) & 255);
      }
    }
    frame.at<uint8_t>(0, 0) = 255;
    frame.at<uint8_t>(1, 0) = 0;
    frames.push_back(frame);
  }
  return frames;
}

void WriteAll(FrameSink& sink, const std::vector<cv::Mat>& frames) {
  for (const cv::Mat& frame : frames) sink.Write(frame);
  sink.Close();
}

TEST(FrameIoTest, Ffv1VideoRoundTripIsByteExact) {
  const fs::path path = TestDir("video") / "cam0.mkv";
  const std::vector<cv::Mat> frames = TestFrames({160, 120}, 6);
  WriteAll(*OpenVideoSink(path, {160, 120}, 30), frames);

  std::unique_ptr<FrameSource> source = OpenFrameSource(path);
  ASSERT_EQ(source->frame_count(), 6);
  EXPECT_EQ(source->image_size(), cv::Size(160, 120));
  for (int i = 0; i < 6; ++i) {
    const cv::Mat read = source->Read(i);
    ASSERT_EQ(read.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(read, frames[i], cv::NORM_INF), 0) << "frame " << i;
  }
  // Going back reopens the video and still gives the same bytes.
  EXPECT_EQ(cv::norm(source->Read(1), frames[1], cv::NORM_INF), 0);
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(stream), {});
}

TEST(FrameIoTest, SameFramesGiveTheSameVideoBytes) {
  const fs::path dir = TestDir("same_bytes");
  const std::vector<cv::Mat> frames = TestFrames({64, 48}, 3);
  WriteAll(*OpenVideoSink(dir / "a.mkv", {64, 48}, 30), frames);
  WriteAll(*OpenVideoSink(dir / "b.mkv", {64, 48}, 30), frames);
  // FFmpeg would put random segment and track UIDs in each file.
  EXPECT_TRUE(ReadBytes(dir / "a.mkv") == ReadBytes(dir / "b.mkv"));
  std::vector<cv::Mat> other = frames;
  other[2].at<uint8_t>(5, 5) ^= 1;
  WriteAll(*OpenVideoSink(dir / "c.mkv", {64, 48}, 30), other);
  EXPECT_FALSE(ReadBytes(dir / "a.mkv") == ReadBytes(dir / "c.mkv"));
}

TEST(FrameIoTest, MatroskaCrc32IsTheIeeeCrc) {
  // The standard check value of CRC-32 (IEEE 802.3): "123456789" -> 0xCBF43926.
  const std::string check = "123456789";
  EXPECT_EQ(MatroskaCrc32(reinterpret_cast<const uint8_t*>(check.data()), check.size()),
            0xCBF43926u);
}

TEST(FrameIoTest, PngFolderRoundTripIsByteExact) {
  const fs::path folder = TestDir("png") / "cam1";
  const std::vector<cv::Mat> frames = TestFrames({64, 48}, 3);
  WriteAll(*OpenImageFolderSink(folder, {64, 48}), frames);
  EXPECT_TRUE(fs::exists(folder / "000002.png"));

  std::unique_ptr<FrameSource> source = OpenFrameSource(folder);
  ASSERT_EQ(source->frame_count(), 3);
  for (int i = 2; i >= 0; --i) {
    EXPECT_EQ(cv::norm(source->Read(i), frames[i], cv::NORM_INF), 0) << "frame " << i;
  }
}

TEST(FrameIoTest, UnclosedSinksLeaveNothing) {
  const fs::path dir = TestDir("atomic");
  const std::vector<cv::Mat> frames = TestFrames({32, 32}, 2);
  {
    std::unique_ptr<FrameSink> video = OpenVideoSink(dir / "cam0.mkv", {32, 32}, 30);
    std::unique_ptr<FrameSink> images = OpenImageFolderSink(dir / "cam1", {32, 32});
    for (const cv::Mat& frame : frames) {
      video->Write(frame);
      images->Write(frame);
    }
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(FrameIoTest, WrongFrameSizeIsRejectedBySink) {
  const fs::path dir = TestDir("sink_size");
  std::unique_ptr<FrameSink> sink = OpenImageFolderSink(dir / "cam0", {32, 32});
  EXPECT_THROW(sink->Write(cv::Mat(31, 32, CV_8UC1, cv::Scalar(0))), Error);
}

TEST(FrameIoTest, TruncatedVideoNamesFileAndFrame) {
  const fs::path path = TestDir("truncated") / "cam0.mkv";
  const std::vector<cv::Mat> frames = TestFrames({160, 120}, 6);
  WriteAll(*OpenVideoSink(path, {160, 120}, 30), frames);
  fs::resize_file(path, fs::file_size(path) / 2);

  std::unique_ptr<FrameSource> source = OpenVideoSource(path);
  ASSERT_EQ(source->frame_count(), 6);  // The header still announces six frames.
  try {
    for (int i = 0; i < 6; ++i) source->Read(i);
    FAIL() << "reading past the end of a truncated video must throw";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    const std::string message = error.what();
    EXPECT_NE(message.find("cam0.mkv: frame "), std::string::npos) << message;
    EXPECT_NE(message.find("truncated"), std::string::npos) << message;
  }
}

TEST(FrameIoTest, GarbageVideoAndCorruptPngAreBadInput) {
  const fs::path dir = TestDir("garbage");
  std::ofstream(dir / "cam0.mkv") << "this is not a video";
  try {
    OpenVideoSource(dir / "cam0.mkv");
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("cam0.mkv"), std::string::npos);
  }
  fs::create_directories(dir / "cam1");
  cv::imwrite((dir / "cam1" / "000000.png").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(9)));
  std::ofstream(dir / "cam1" / "000001.png") << "broken";
  std::unique_ptr<FrameSource> source = OpenImageFolderSource(dir / "cam1");
  try {
    source->Read(1);
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("000001.png: frame 1"), std::string::npos)
        << error.what();
  }
}

TEST(FrameIoTest, GapInImageFolderNamesMissingFile) {
  const fs::path folder = TestDir("gap") / "cam0";
  fs::create_directories(folder);
  for (int frame : {0, 1, 3}) {
    cv::imwrite((folder / ImageFileName(frame)).string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(1)));
  }
  try {
    OpenImageFolderSource(folder);
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("000002.png"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace facecap
