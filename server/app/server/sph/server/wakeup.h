// Wakes the I/O thread's zmq_poll from another thread through an eventfd, so the simulation
// thread can hand over a frame without owning (or touching) any socket.
#pragma once

namespace sph::server {

class Wakeup {
 public:
  Wakeup();
  ~Wakeup();
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;

  void notify();
  void drain();  // called by the waiting side after poll reports the fd readable
  int fd() const { return fd_; }

 private:
  int fd_;
};

}  // namespace sph::server
