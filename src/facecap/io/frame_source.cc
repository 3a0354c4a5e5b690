#include "facecap/io/frame_source.h"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

#include "facecap/util/error.h"

namespace facecap {
namespace fs = std::filesystem;

namespace {

std::string SizeText(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

// 8-bit grey from what a decoder returns: grey stays as it is (byte-exact), BGR and BGRA go
// through cvtColor, whose fixed-point weights sum to one so that equal channels stay exact.
cv::Mat ToGrey(const cv::Mat& image, const std::string& where) {
  if (image.depth() != CV_8U) {
    throw BadInput(where, "is not 8-bit (OpenCV depth " + std::to_string(image.depth()) + ")",
                   "facecap reads 8-bit grey or colour frames; convert the take first");
  }
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

class VideoSource final : public FrameSource {
 public:
  explicit VideoSource(fs::path path) : path_(std::move(path)) {
    if (!fs::is_regular_file(path_)) {
      throw BadInput(path_.string(), "video file not found", "check the take folder");
    }
    Reopen();
    frame_count_ = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
    size_ = {static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH)),
             static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT))};
    if (frame_count_ <= 0 || size_.area() <= 0) {
      throw BadInput(path_.string(), "the video has no frames or no frame size in its header",
                     "the file is truncated or corrupt; export it again");
    }
  }

  const fs::path& path() const override { return path_; }
  int frame_count() const override { return frame_count_; }
  cv::Size image_size() const override { return size_; }

  cv::Mat Read(int frame) override {
    const std::string where = path_.string() + ": frame " + std::to_string(frame);
    if (frame < 0 || frame >= frame_count_) {
      throw BadInput(where,
                     "out of range: the video has " + std::to_string(frame_count_) + " frames");
    }
    if (frame < next_frame_) Reopen();
    cv::Mat decoded;
    while (next_frame_ <= frame) {
      if (!capture_.read(decoded) || decoded.empty()) {
        throw BadInput(path_.string() + ": frame " + std::to_string(next_frame_),
                       "cannot be decoded: the video ends after " + std::to_string(next_frame_) +
                           " of the " + std::to_string(frame_count_) +
                           " frames its header announces",
                       "the file is truncated or corrupt; record or export it again");
      }
      ++next_frame_;
    }
    if (decoded.size() != size_) {
      throw BadInput(
          where, "decodes to " + SizeText(decoded.size()) + ", the header says " + SizeText(size_),
          "the file is corrupt");
    }
    return ToGrey(decoded, where);
  }

 private:
  void Reopen() {
    capture_.release();
    if (!capture_.open(path_.string(), cv::CAP_FFMPEG)) {
      throw BadInput(path_.string(), "cannot be opened as a video (OpenCV FFmpeg backend)",
                     "check that the file is a complete video, e.g. FFV1 in Matroska (.mkv)");
    }
    next_frame_ = 0;
  }

  fs::path path_;
  cv::VideoCapture capture_;
  int frame_count_ = 0;
  cv::Size size_;
  int next_frame_ = 0;
};

class ImageFolderSource final : public FrameSource {
 public:
  explicit ImageFolderSource(fs::path folder) : folder_(std::move(folder)) {
    if (!fs::is_directory(folder_)) {
      throw BadInput(folder_.string(), "image folder not found", "check the take folder");
    }
    // Count the numbered images, then insist that they run from 000000 without gaps: a missing
    // file in the middle would otherwise shift every later frame in time.
    int highest = -1;
    int count = 0;
    for (const fs::directory_entry& entry : fs::directory_iterator(folder_)) {
      const std::string name = entry.path().filename().string();
      int number = 0;
      char tail = 0;
      if (name.size() == 10 && std::sscanf(name.c_str(), "%6d.pn%c", &number, &tail) == 2 &&
          tail == 'g') {
        highest = std::max(highest, number);
        ++count;
      }
    }
    if (count == 0) {
      throw BadInput(folder_.string(), "holds no images named 000000.png, 000001.png, ...",
                     "write the frames with six-digit numbers from 000000");
    }
    if (count != highest + 1) {
      for (int frame = 0; frame <= highest; ++frame) {
        if (!fs::exists(folder_ / ImageFileName(frame))) {
          throw BadInput((folder_ / ImageFileName(frame)).string(),
                         "is missing: the folder's images must run from 000000.png to " +
                             ImageFileName(highest) + " without gaps",
                         "restore the missing frame or renumber the images");
        }
      }
    }
    frame_count_ = count;
    size_ = Load(0).size();
  }

  const fs::path& path() const override { return folder_; }
  int frame_count() const override { return frame_count_; }
  cv::Size image_size() const override { return size_; }

  cv::Mat Read(int frame) override {
    if (frame < 0 || frame >= frame_count_) {
      throw BadInput(folder_.string() + ": frame " + std::to_string(frame),
                     "out of range: the folder has " + std::to_string(frame_count_) + " images");
    }
    cv::Mat image = Load(frame);
    if (image.size() != size_) {
      throw BadInput((folder_ / ImageFileName(frame)).string() + ": frame " + std::to_string(frame),
                     "is " + SizeText(image.size()) + ", frame 0 is " + SizeText(size_),
                     "all images of a camera must have the same size");
    }
    return image;
  }

 private:
  cv::Mat Load(int frame) const {
    const fs::path file = folder_ / ImageFileName(frame);
    const std::string where = file.string() + ": frame " + std::to_string(frame);
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) {
      throw BadInput(where, "cannot be decoded as an image", "the file is truncated or corrupt");
    }
    return ToGrey(image, where);
  }

  fs::path folder_;
  int frame_count_ = 0;
  cv::Size size_;
};

}  // namespace

std::string ImageFileName(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", frame);
  return name;
}

std::unique_ptr<FrameSource> OpenVideoSource(const fs::path& path) {
  return std::make_unique<VideoSource>(path);
}

std::unique_ptr<FrameSource> OpenImageFolderSource(const fs::path& folder) {
  return std::make_unique<ImageFolderSource>(folder);
}

std::unique_ptr<FrameSource> OpenFrameSource(const fs::path& path) {
  if (fs::is_directory(path)) return OpenImageFolderSource(path);
  return OpenVideoSource(path);
}

}  // namespace facecap
