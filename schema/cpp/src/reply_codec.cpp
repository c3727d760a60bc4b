#include "sph/protocol/reply_codec.h"

#include "sph/protocol/text.h"

namespace sph::protocol {

Bytes finish_reply(flatbuffers::FlatBufferBuilder& fbb, const ReplyHead& head,
                   wire::ReplyBody body_type, flatbuffers::Offset<void> body) {
  // Messages quote what the client sent (names, values): always valid, printable UTF-8 on the
  // wire.
  auto clean = [](const std::string& s) {
    return is_printable_utf8(s) ? s : escape_unprintable(s);
  };
  const auto message = fbb.CreateString(clean(head.message));
  const auto field = fbb.CreateString(clean(head.field));
  wire::FinishControlReplyBuffer(
      fbb, wire::CreateControlReply(fbb, head.request_id, head.code, message, field,
                                    head.applied_step, body_type, body));
  return {fbb.GetBufferPointer(), fbb.GetBufferPointer() + fbb.GetSize()};
}

Bytes encode_error_reply(uint64_t request_id, const WireError& error, uint64_t applied_step) {
  flatbuffers::FlatBufferBuilder fbb(256);
  return finish_reply(fbb, {request_id, error.code, error.message, error.field, applied_step});
}

const wire::ControlReply* verify_reply(std::span<const uint8_t> bytes) {
  if (bytes.size() < 8 || !wire::ControlReplyBufferHasIdentifier(bytes.data())) return nullptr;
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  if (!wire::VerifyControlReplyBuffer(verifier)) return nullptr;
  const wire::ControlReply* reply = wire::GetControlReply(bytes.data());
  // The Verifier passes a body type without a body (a null table verifies): callers read the
  // body their type names, so that is malformed. Unknown types with a body stay accepted.
  if (reply->body_type() != wire::ReplyBody_NONE && reply->body() == nullptr) return nullptr;
  return reply;
}

}  // namespace sph::protocol
