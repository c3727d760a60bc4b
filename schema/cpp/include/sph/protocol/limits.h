// Every limit the server enforces on a client, declared once (see the README's "Limits").
#pragma once

#include <cstddef>
#include <cstdint>

namespace sph::protocol {

// Largest ControlRequest the server accepts (ZMQ_MAXMSGSIZE): an inline scene fits easily.
inline constexpr size_t kMaxRequestBytes = size_t{1} << 20;  // 1 MiB

// Names remembered (per routing id) for ParamsChanged events.
inline constexpr size_t kMaxClientNames = 4096;

// Requests waiting for the simulation thread; beyond this they are answered "busy".
inline constexpr size_t kMaxQueuedRequests = 256;

// Step.count: 1 ..= this (more is surely a typo, and holds the reply for hours): OUT_OF_RANGE.
inline constexpr uint32_t kMaxStepCount = 10'000'000;

}  // namespace sph::protocol
