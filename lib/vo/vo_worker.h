// One persistent worker thread for StereoVo: the caller hands it a task,
// does its own share of the work and then waits. Avoids creating a thread
// per frame.
#ifndef PGLOC_VO_VO_WORKER_H_
#define PGLOC_VO_VO_WORKER_H_

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace pgloc {

class VoWorker {
 public:
  VoWorker();
  ~VoWorker();
  VoWorker(const VoWorker&) = delete;
  VoWorker& operator=(const VoWorker&) = delete;

  // Runs task on the worker. At most one task at a time: call Wait() before
  // the next Start() (a programmer error otherwise).
  void Start(std::function<void()> task);
  // Blocks until the task given to Start() has finished.
  void Wait();

 private:
  void Loop();

  std::mutex mutex_;
  std::condition_variable cv_;
  std::function<void()> task_;
  bool busy_ = false;
  bool stop_ = false;
  std::thread thread_;  // last: starts after the members above exist
};

}  // namespace pgloc

#endif  // PGLOC_VO_VO_WORKER_H_
