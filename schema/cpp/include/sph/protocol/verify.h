// The check every subscriber runs on a Frame or an Event before reading a field: the file
// identifier, then the FlatBuffers Verifier. (Requests and replies: request_codec.h,
// reply_codec.h.)
#pragma once

#include <cstdint>
#include <span>

#include "sph/wire/event_generated.h"
#include "sph/wire/frame_generated.h"

namespace sph::protocol {

// nullptr when the buffer is not a valid Frame.
const wire::Frame* verify_frame(std::span<const uint8_t> bytes);

// nullptr when the buffer is not a valid Event (a body type without a body is not).
const wire::Event* verify_event(std::span<const uint8_t> bytes);

}  // namespace sph::protocol
