// The clock of Frame.publish_time_ns and Event.time_ns: CLOCK_REALTIME (system_clock) in ns
// since the Unix epoch, so a client on another host can estimate latency with synced clocks.
#pragma once

#include <chrono>
#include <cstdint>

namespace sph::protocol {

inline int64_t wall_clock_ns() {
  using namespace std::chrono;
  return duration_cast<nanoseconds>(system_clock::now().time_since_epoch()).count();
}

}  // namespace sph::protocol
