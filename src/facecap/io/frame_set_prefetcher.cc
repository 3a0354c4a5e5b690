#include "facecap/io/frame_set_prefetcher.h"

#include <string>

#include "facecap/util/error.h"

namespace facecap {

FrameSetPrefetcher::FrameSetPrefetcher(TakeReader& reader, int frame_count, int depth)
    : reader_(reader), frame_count_(frame_count), depth_(depth), queues_(reader.camera_count()) {
  if (frame_count < 0 || frame_count > reader.frame_count() || depth < 1) {
    throw BadInput("frame-set prefetcher",
                   "frame count " + std::to_string(frame_count) + " of a take of " +
                       std::to_string(reader.frame_count()) + ", depth " + std::to_string(depth));
  }
  for (int c = 0; c < reader.camera_count(); ++c) threads_.emplace_back([this, c] { Decode(c); });
}

FrameSetPrefetcher::~FrameSetPrefetcher() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  for (std::thread& thread : threads_) thread.join();
}

void FrameSetPrefetcher::Decode(int camera) {
  FrameSource& source = reader_.source(camera);
  for (int frame = 0; frame < frame_count_; ++frame) {
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock,
                    [&] { return stop_ || static_cast<int>(queues_[camera].size()) < depth_; });
      if (stop_) return;
    }
    Decoded decoded;
    try {
      decoded.image = source.Read(frame);
    } catch (...) {
      decoded.error = std::current_exception();
    }
    const bool failed = decoded.error != nullptr;
    {
      std::lock_guard lock(mutex_);
      queues_[camera].push_back(std::move(decoded));
    }
    changed_.notify_all();
    if (failed) return;  // The frames after a decoding error are not read.
  }
}

std::vector<cv::Mat> FrameSetPrefetcher::Next() {
  if (next_ >= frame_count_) {
    throw BadInput(reader_.folder().string() + ": frame " + std::to_string(next_),
                   "past the " + std::to_string(frame_count_) + " frame-sets being read");
  }
  std::vector<cv::Mat> images(queues_.size());
  std::unique_lock lock(mutex_);
  for (size_t c = 0; c < queues_.size(); ++c) {
    changed_.wait(lock, [&] { return !queues_[c].empty(); });
    Decoded decoded = std::move(queues_[c].front());
    queues_[c].pop_front();
    if (decoded.error) std::rethrow_exception(decoded.error);
    images[c] = std::move(decoded.image);
  }
  ++next_;
  lock.unlock();
  changed_.notify_all();
  return images;
}

}  // namespace facecap
