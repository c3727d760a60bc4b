// A mutex-and-condition-variable queue between two threads. The consumer can wait with a
// deadline and be interrupted (shutdown); a bound lets the producer refuse work under flood.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>

namespace sph::server {

template <class T>
class BlockingQueue {
 public:
  using Clock = std::chrono::steady_clock;

  // False (and nothing queued) when the queue already holds max_size items.
  bool push(T value, size_t max_size = SIZE_MAX) {
    {
      std::lock_guard lock(mutex_);
      if (items_.size() >= max_size) return false;
      items_.push_back(std::move(value));
    }
    cv_.notify_one();
    return true;
  }

  bool try_pop(T& out) {
    std::lock_guard lock(mutex_);
    if (items_.empty()) return false;
    out = std::move(items_.front());
    items_.pop_front();
    return true;
  }

  // Blocks until an item is queued, the deadline passes or interrupt() is called.
  void wait_until(Clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    cv_.wait_until(lock, deadline, [&] { return !items_.empty() || interrupted_; });
  }

  void interrupt() {
    {
      std::lock_guard lock(mutex_);
      interrupted_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<T> items_;
  bool interrupted_ = false;
};

}  // namespace sph::server
