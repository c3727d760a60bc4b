#include "sph/server/wakeup.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <cstdint>
#include <system_error>

namespace sph::server {

Wakeup::Wakeup() : fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "eventfd");
}

Wakeup::~Wakeup() {
  close(fd_);
}

void Wakeup::notify() {
  const uint64_t one = 1;
  // EAGAIN means the counter is already non-zero: the reader will wake anyway.
  [[maybe_unused]] const ssize_t n = write(fd_, &one, sizeof one);
}

void Wakeup::drain() {
  uint64_t value = 0;
  [[maybe_unused]] const ssize_t n = read(fd_, &value, sizeof value);
}

}  // namespace sph::server
