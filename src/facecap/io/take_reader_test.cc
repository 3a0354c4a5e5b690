#include "facecap/io/take_reader.h"

#include <gtest/gtest.h>

#include <fstream>

#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/io/frame_set_prefetcher.h"
#include "facecap/io/frame_sink.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {
namespace fs = std::filesystem;

constexpr int kWidth = 64;
constexpr int kHeight = 48;

fs::path TestDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("facecap_take_reader_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Noise, so that a video of these frames is large enough to truncate in the middle of frames.
cv::Mat Frame(int camera, int frame, cv::Size size = {kWidth, kHeight}) {
  cv::Mat image(size, CV_8UC1);
  cv::RNG rng(100 * camera + frame);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

// A take with the paper's three cameras at 64x48: camera 0 as a video, the others as PNG folders,
// `frames[i]` frames for camera i.
fs::path MakeTake(const std::string& name, std::vector<int> frames,
                  cv::Size camera1_size = {kWidth, kHeight}) {
  const fs::path take = TestDir(name);
  StandardRigOptions options;
  options.image_width = kWidth;
  options.image_height = kHeight;
  options.focal_px = 100;
  WriteRig(MakePaperRig(options), take / "rig.yaml");
  for (int camera = 0; camera < 3; ++camera) {
    const cv::Size size = camera == 1 ? camera1_size : cv::Size(kWidth, kHeight);
    std::unique_ptr<FrameSink> sink =
        camera == 0 ? OpenVideoSink(TakeVideoPath(take, camera), size, 30)
                    : OpenImageFolderSink(TakeImageFolderPath(take, camera), size);
    for (int frame = 0; frame < frames[camera]; ++frame) sink->Write(Frame(camera, frame, size));
    sink->Close();
  }
  return take;
}

TEST(TakeReaderTest, ReadsEveryCameraOfAGoodTake) {
  const fs::path take = MakeTake("good", {4, 4, 4});
  TakeReader reader(take);
  EXPECT_EQ(reader.camera_count(), 3);
  EXPECT_EQ(reader.frame_count(), 4);
  EXPECT_FALSE(reader.layout_path().has_value());
  EXPECT_TRUE(reader.notes().empty());
  for (int frame = 0; frame < 4; ++frame) {
    const std::vector<cv::Mat> images = reader.ReadFrameSet(frame);
    ASSERT_EQ(images.size(), 3u);
    for (int camera = 0; camera < 3; ++camera) {
      EXPECT_EQ(cv::norm(images[camera], Frame(camera, frame), cv::NORM_INF), 0);
    }
  }
  std::ofstream(take / "layout.yaml") << "markers: []\n";
  EXPECT_EQ(TakeReader(take).layout_path(), take / "layout.yaml");
}

TEST(TakeReaderTest, SizeMismatchNamesCameraFileAndBothSizes) {
  const fs::path take = MakeTake("size", {2, 2, 2}, {60, 48});
  try {
    TakeReader reader(take);
    FAIL() << "a frame size different from rig.yaml's must be rejected";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    EXPECT_NE(message.find("cam1"), std::string::npos) << message;
    EXPECT_NE(message.find("60x48"), std::string::npos) << message;
    EXPECT_NE(message.find("64x48"), std::string::npos) << message;
  }
}

TEST(TakeReaderTest, MissingCameraSourceNamesTheCamera) {
  const fs::path take = MakeTake("missing", {2, 2, 2});
  fs::remove_all(TakeImageFolderPath(take, 2));
  try {
    TakeReader reader(take);
    FAIL() << "a camera without frames must be rejected";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("camera 2"), std::string::npos) << message;
    EXPECT_NE(message.find("cam2.mkv"), std::string::npos) << message;
  }
}

TEST(TakeReaderTest, DifferentFrameCountsReadTheShortestOrFail) {
  const fs::path take = MakeTake("counts", {5, 3, 4});
  TakeReader reader(take);
  EXPECT_EQ(reader.frame_count(), 3);
  ASSERT_EQ(reader.notes().size(), 1u);
  EXPECT_NE(reader.notes()[0].find("cam1 has 3"), std::string::npos) << reader.notes()[0];
  EXPECT_EQ(cv::norm(reader.ReadFrameSet(2)[0], Frame(0, 2), cv::NORM_INF), 0);
  EXPECT_THROW(reader.ReadFrameSet(3), Error);

  TakeReaderOptions strict;
  strict.allow_different_frame_counts = false;
  try {
    TakeReader strict_reader(take, strict);
    FAIL() << "different frame counts must be rejected in strict mode";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("cam0.mkv has 5"), std::string::npos) << message;
  }
}

TEST(TakeReaderTest, TruncatedVideoInTakeNamesFileAndFrame) {
  const fs::path take = MakeTake("truncated", {6, 6, 6});
  fs::resize_file(TakeVideoPath(take, 0), fs::file_size(TakeVideoPath(take, 0)) / 3);
  TakeReader reader(take);
  try {
    for (int frame = 0; frame < reader.frame_count(); ++frame) reader.ReadFrameSet(frame);
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("cam0.mkv: frame"), std::string::npos) << error.what();
  }
}

TEST(FrameSetPrefetcherTest, GivesTheFrameSetsTheReaderGivesInOrder) {
  const fs::path take = MakeTake("prefetch", {7, 7, 7});
  TakeReader reader(take), direct(take);
  FrameSetPrefetcher prefetcher(reader, 7, 2);
  for (int frame = 0; frame < 7; ++frame) {
    const std::vector<cv::Mat> ahead = prefetcher.Next();
    const std::vector<cv::Mat> expected = direct.ReadFrameSet(frame);
    ASSERT_EQ(ahead.size(), 3u);
    for (int camera = 0; camera < 3; ++camera) {
      EXPECT_EQ(cv::norm(ahead[camera], expected[camera], cv::NORM_INF), 0)
          << "frame " << frame << " camera " << camera;
    }
  }
  EXPECT_THROW(prefetcher.Next(), Error);
}

TEST(FrameSetPrefetcherTest, StopsWhenATakeIsReadOnlyInPart) {
  const fs::path take = MakeTake("prefetch_part", {6, 6, 6});
  TakeReader reader(take);
  FrameSetPrefetcher prefetcher(reader, 6, 1);
  EXPECT_EQ(cv::norm(prefetcher.Next()[2], Frame(2, 0), cv::NORM_INF), 0);
  // The destructor stops the threads waiting to decode ahead.
}

TEST(FrameSetPrefetcherTest, RethrowsADecodingErrorAtItsFrame) {
  const fs::path take = MakeTake("prefetch_truncated", {6, 6, 6});
  fs::resize_file(TakeVideoPath(take, 0), fs::file_size(TakeVideoPath(take, 0)) / 3);
  TakeReader reader(take), direct(take);
  int direct_frames = 0;
  try {
    for (; direct_frames < direct.frame_count(); ++direct_frames)
      direct.ReadFrameSet(direct_frames);
  } catch (const Error&) {
  }
  ASSERT_LT(direct_frames, 6);
  FrameSetPrefetcher prefetcher(reader, reader.frame_count());
  for (int frame = 0; frame < direct_frames; ++frame) {
    EXPECT_EQ(cv::norm(prefetcher.Next()[0], Frame(0, frame), cv::NORM_INF), 0) << frame;
  }
  try {
    prefetcher.Next();
    FAIL() << "the frame after the last decodable one";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("cam0.mkv: frame " + std::to_string(direct_frames)),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace facecap
