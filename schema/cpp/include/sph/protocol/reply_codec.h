// Control replies: the server finishes every reply through finish_reply() so each carries the
// request's id, a code, a message and the step at which it applied; clients verify with
// verify_reply() before reading.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "flatbuffers/flatbuffers.h"
#include "sph/protocol/request_codec.h"
#include "sph/protocol/wire_error.h"
#include "sph/wire/control_reply_generated.h"

namespace sph::protocol {

struct ReplyHead {
  uint64_t request_id = 0;
  wire::ErrorCode code = wire::ErrorCode_OK;
  std::string message;
  std::string field;
  uint64_t applied_step = 0;
};

// Finishes a ControlReply (identifier "SPHR") in fbb, whose body (if any) is already built.
Bytes finish_reply(flatbuffers::FlatBufferBuilder& fbb, const ReplyHead& head,
                   wire::ReplyBody body_type = wire::ReplyBody_NONE,
                   flatbuffers::Offset<void> body = 0);

Bytes encode_error_reply(uint64_t request_id, const WireError& error, uint64_t applied_step = 0);

// Identifier and Verifier check; nullptr when the buffer is not a valid ControlReply (a body
// type without a body is not).
const wire::ControlReply* verify_reply(std::span<const uint8_t> bytes);

}  // namespace sph::protocol
