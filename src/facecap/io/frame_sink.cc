#include "facecap/io/frame_sink.h"

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

#include "facecap/io/frame_source.h"
#include "facecap/io/matroska_uids.h"
#include "facecap/util/atomic_file.h"
#include "facecap/util/error.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

void CheckFrame(const cv::Mat& grey, cv::Size size, const fs::path& path, int frame) {
  if (grey.type() != CV_8UC1 || grey.size() != size) {
    throw Failure(path.string() + ": frame " + std::to_string(frame),
                  "a frame must be 8-bit grey of " + std::to_string(size.width) + "x" +
                      std::to_string(size.height) + " (got type " + std::to_string(grey.type()) +
                      ", " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) + ")");
  }
}

class VideoSink final : public FrameSink {
 public:
  VideoSink(const fs::path& path, cv::Size size, double fps) : file_(path), size_(size) {
    if (size.area() <= 0 || !(fps > 0)) {
      throw Failure(path.string(), "a video needs a frame size > 0 and fps > 0");
    }
    const bool opened = writer_.open(file_.temporary_path().string(), cv::CAP_FFMPEG,
                                     cv::VideoWriter::fourcc('F', 'F', 'V', '1'), fps, size,
                                     std::vector<int>{cv::VIDEOWRITER_PROP_IS_COLOR, 0});
    if (!opened) {
      throw Failure(path.string(), "OpenCV's FFmpeg backend cannot write an FFV1 video here",
                    "check that the folder is writable, or write PNG folders (--format png)");
    }
  }

  void Write(const cv::Mat& grey) override {
    CheckFrame(grey, size_, file_.path(), frames_);
    writer_.write(grey);
    ++frames_;
  }

  void Close() override {
    if (closed_) return;
    writer_.release();
    closed_ = true;
    std::error_code error;
    if (!fs::is_regular_file(file_.temporary_path(), error) ||
        fs::file_size(file_.temporary_path(), error) == 0) {
      throw Failure(file_.path().string(), "the video writer produced no file",
                    "check the free disk space");
    }
    MakeMatroskaUidsDeterministic(file_.temporary_path());
    file_.Commit();
  }

  const fs::path& path() const override { return file_.path(); }
  int frames_written() const override { return frames_; }

 private:
  AtomicFile file_;
  cv::Size size_;
  cv::VideoWriter writer_;
  int frames_ = 0;
  bool closed_ = false;
};

class ImageFolderSink final : public FrameSink {
 public:
  ImageFolderSink(fs::path folder, cv::Size size) : folder_(std::move(folder)), size_(size) {
    // The temporary folder sits beside the final one, so that Close() is a rename on one file
    // system; the process id keeps two runs apart.
    temporary_ = folder_.parent_path() /
                 ("." + folder_.filename().string() + ".partial-" + std::to_string(::getpid()));
    std::error_code error;
    fs::remove_all(temporary_, error);
    fs::create_directories(temporary_, error);
    if (error) {
      throw Failure(folder_.string(), "cannot create the image folder: " + error.message(),
                    "check that the output folder is writable");
    }
  }

  ~ImageFolderSink() override {
    if (!closed_) {
      std::error_code ignored;
      fs::remove_all(temporary_, ignored);
    }
  }

  void Write(const cv::Mat& grey) override {
    CheckFrame(grey, size_, folder_, frames_);
    const fs::path file = temporary_ / ImageFileName(frames_);
    // Level 1: camera noise makes higher levels cost much more time for little space.
    if (!cv::imwrite(file.string(), grey, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
      throw Failure((folder_ / ImageFileName(frames_)).string(), "cannot write the image",
                    "check the free disk space");
    }
    ++frames_;
  }

  void Close() override {
    if (closed_) return;
    std::error_code error;
    fs::remove_all(folder_, error);
    fs::rename(temporary_, folder_, error);
    if (error) {
      throw Failure(folder_.string(),
                    "cannot move the image folder into place: " + error.message());
    }
    closed_ = true;
  }

  const fs::path& path() const override { return folder_; }
  int frames_written() const override { return frames_; }

 private:
  fs::path folder_;
  fs::path temporary_;
  cv::Size size_;
  int frames_ = 0;
  bool closed_ = false;
};

}  // namespace

std::unique_ptr<FrameSink> OpenVideoSink(const fs::path& path, cv::Size size, double fps) {
  return std::make_unique<VideoSink>(path, size, fps);
}

std::unique_ptr<FrameSink> OpenImageFolderSink(const fs::path& folder, cv::Size size) {
  return std::make_unique<ImageFolderSink>(folder, size);
}

}  // namespace facecap
