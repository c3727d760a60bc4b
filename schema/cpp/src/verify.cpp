#include "sph/protocol/verify.h"

namespace sph::protocol {

const wire::Frame* verify_frame(std::span<const uint8_t> bytes) {
  if (bytes.size() < 8 || !wire::FrameBufferHasIdentifier(bytes.data())) return nullptr;
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  if (!wire::VerifyFrameBuffer(verifier)) return nullptr;
  return wire::GetFrame(bytes.data());
}

const wire::Event* verify_event(std::span<const uint8_t> bytes) {
  if (bytes.size() < 8 || !wire::EventBufferHasIdentifier(bytes.data())) return nullptr;
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  if (!wire::VerifyEventBuffer(verifier)) return nullptr;
  const wire::Event* event = wire::GetEvent(bytes.data());
  // The Verifier passes a body type without a body (a null table verifies): callers read the
  // body their type names, so that is malformed. Unknown types with a body stay accepted.
  if (event->body_type() != wire::EventBody_NONE && event->body() == nullptr) return nullptr;
  return event;
}

}  // namespace sph::protocol
