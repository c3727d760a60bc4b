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
  return wire::GetEvent(bytes.data());
}

}  // namespace sph::protocol
