#include "vo/vo_worker.h"

#include <cassert>
#include <utility>

namespace pgloc {

VoWorker::VoWorker() : thread_([this] { Loop(); }) {}

VoWorker::~VoWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void VoWorker::Start(std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    assert(!busy_);
    task_ = std::move(task);
    busy_ = true;
  }
  cv_.notify_all();
}

void VoWorker::Wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !busy_; });
}

void VoWorker::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || (busy_ && task_); });
    if (stop_) return;
    std::function<void()> task = std::move(task_);
    task_ = nullptr;
    lock.unlock();
    task();
    lock.lock();
    busy_ = false;
    cv_.notify_all();
  }
}

}  // namespace pgloc
