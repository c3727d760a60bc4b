// libFuzzer target: a ControlReply as clients check and decode it: verify_reply (sph_client's
// control client) and decode_reply (the viewer, sphctl).
#include <cstddef>
#include <cstdint>
#include <span>

#include "sph/protocol/messages.h"
#include "sph/protocol/reply_codec.h"

namespace {
size_t sink = 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace protocol = sph::protocol;
  if (const sph::wire::ControlReply* r =
          protocol::verify_reply(std::span<const uint8_t>(data, size))) {
    sink += r->request_id() + static_cast<size_t>(r->code()) + r->applied_step();
    if (r->message()) sink += r->message()->size();
  }
  if (std::optional<protocol::Reply> r = protocol::decode_reply(data, size)) {
    sink += r->code_name.size() + r->message.size() + r->decls.size() + r->scenes.size();
    for (const protocol::ParamValue& v : r->values) sink += protocol::format_value(v).size();
    for (const protocol::ParamDecl& d : r->decls) {
      sink += protocol::format_value(d.default_value).size() + d.choices.size();
    }
    if (r->status) sink += protocol::run_state_name(r->status->run_state).size();
  }
  return 0;
}
