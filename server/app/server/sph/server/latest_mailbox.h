// Single-slot mailbox, latest wins: the simulation thread never waits for the I/O thread, and
// the I/O thread always publishes the newest frame. Values are swapped, not copied, so the
// three objects in circulation keep their vectors' capacity (no allocation per frame).
#pragma once

#include <mutex>
#include <utility>

namespace sph::server {

template <class T>
class LatestMailbox {
 public:
  // Leaves in value an older object for the producer to refill.
  void put(T& value) {
    std::lock_guard lock(mutex_);
    std::swap(slot_, value);
    fresh_ = true;
  }

  // Swaps the newest value into out; false when nothing new arrived since the last take.
  bool take(T& out) {
    std::lock_guard lock(mutex_);
    if (!fresh_) return false;
    std::swap(slot_, out);
    fresh_ = false;
    return true;
  }

 private:
  std::mutex mutex_;
  T slot_{};
  bool fresh_ = false;
};

}  // namespace sph::server
