#pragma once

// A small pool of persistent worker threads for the per-camera work of a frame-set (marker
// extraction). Threads are started once: starting them per frame-set would cost more than the
// work itself at a thousand frame-sets per second.

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace facecap {

class ParallelFor {
 public:
  // threads <= 1: everything runs on the calling thread.
  explicit ParallelFor(int threads);
  ~ParallelFor();
  ParallelFor(const ParallelFor&) = delete;
  ParallelFor& operator=(const ParallelFor&) = delete;

  // Calls task(i) for i in [0, count), spread over the threads (the caller takes part), and
  // returns when every call has returned. The first exception thrown by a task is rethrown here.
  void Run(int count, const std::function<void(int)>& task);

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

 private:
  void Work();
  void Drain();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(int)>* task_ = nullptr;
  int count_ = 0;
  int next_ = 0;
  int finished_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// Threads for `tasks` tasks at once: one each, but no more than the machine runs at once. On 2
// cores, the 3 cameras' marker extraction on 3 threads gave 430 frame-sets/s (`facecap bench`)
// and on 2 threads 510-530, in the same minutes: a third thread only takes turns with the others.
int ThreadsForTasks(int tasks);

}  // namespace facecap
