// libFuzzer target: an Event as subscribers check and decode it: verify_event (sphctl, the
// tests) and decode_event (the viewer).
#include <cstddef>
#include <cstdint>
#include <span>

#include "sph/protocol/messages.h"
#include "sph/protocol/verify.h"

namespace {
size_t sink = 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace protocol = sph::protocol;
  namespace wire = sph::wire;
  if (const wire::Event* e = protocol::verify_event(std::span<const uint8_t>(data, size))) {
    sink += e->sequence() + e->protocol_major();
    sink += static_cast<size_t>(e->body_type());
    const char* name = wire::EnumNameEventBody(e->body_type());
    sink += name ? 1 : 0;
    if (const wire::StatsUpdate* su = e->body_as_StatsUpdate()) {
      sink += su->step() + su->particle_count();
      if (const wire::Stats* st = su->stats()) {
        sink += static_cast<size_t>(st->steps_per_second() > 0);
        sink += wire::EnumNameRunState(st->run_state())[0] != 0;
      }
    }
  }
  if (std::optional<protocol::Event> e = protocol::decode_event(data, size)) {
    sink += e->values.size() + e->client.size() + e->name.size() + e->message.size();
    for (const protocol::ParamValue& v : e->values) sink += protocol::format_value(v).size();
    sink += protocol::run_state_name(e->run_state).size();
    sink += protocol::run_state_name(e->stats.run_state).size();
  }
  return 0;
}
