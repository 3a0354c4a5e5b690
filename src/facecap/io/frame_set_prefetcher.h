#pragma once

// A take's frame-sets decoded ahead of their use, one thread per camera, so that video decoding
// (FFV1 at 640x480: some 10 ms a frame on this project's 2-core machine, three times the whole
// per-frame pipeline) runs beside the processing and the cameras' decoders beside each other
// instead of one after the other.

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <opencv2/core/mat.hpp>
#include <thread>
#include <vector>

#include "facecap/io/take_reader.h"

namespace facecap {

class FrameSetPrefetcher {
 public:
  // Decodes frames [0, frame_count) of every camera of `reader`, which must outlive the
  // prefetcher and is not to be read otherwise meanwhile, at most `depth` frames ahead of Next.
  FrameSetPrefetcher(TakeReader& reader, int frame_count, int depth = 4);
  // Stops the decoding threads (a take read only in part).
  ~FrameSetPrefetcher();
  FrameSetPrefetcher(const FrameSetPrefetcher&) = delete;
  FrameSetPrefetcher& operator=(const FrameSetPrefetcher&) = delete;

  // The next frame-set, as TakeReader::ReadFrameSet gives it; rethrows the error a camera met
  // decoding that frame (a truncated video), after the frames before it. Throws facecap::Error
  // past the last frame.
  std::vector<cv::Mat> Next();

 private:
  struct Decoded {
    cv::Mat image;
    std::exception_ptr error;
  };
  void Decode(int camera);

  TakeReader& reader_;
  const int frame_count_;
  const int depth_;
  int next_ = 0;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::deque<Decoded>> queues_;  // Per camera, in frame order.
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace facecap
