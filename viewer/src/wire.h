// The flatc-generated C++ API of the wire protocol (schema/*.fbs). The headers come from the
// server's sph_wire target, or from the viewer's own flatc step when that target is absent.
// Code here avoids enum spellings that depend on flatc's --scoped-enums: it compares numbers
// and names union members through the generated *Traits templates.
#pragma once

#if __has_include("sph/wire/frame_generated.h")
#include "sph/wire/common_generated.h"
#include "sph/wire/control_reply_generated.h"
#include "sph/wire/control_request_generated.h"
#include "sph/wire/event_generated.h"
#include "sph/wire/frame_generated.h"
#elif __has_include("wire/frame_generated.h")
#include "wire/common_generated.h"
#include "wire/control_reply_generated.h"
#include "wire/control_request_generated.h"
#include "wire/event_generated.h"
#include "wire/frame_generated.h"
#else
#include "common_generated.h"
#include "control_reply_generated.h"
#include "control_request_generated.h"
#include "event_generated.h"
#include "frame_generated.h"
#endif

#include <cstdint>

namespace sph::viewer {

namespace wire = ::sph::wire;

// The protocol version this viewer was built against (the schema's ProtocolMajor/Minor).
inline uint16_t protocol_major() {
  return static_cast<uint16_t>(wire::EnumValuesProtocolMajor()[0]);
}
inline uint16_t protocol_minor() {
  return static_cast<uint16_t>(wire::EnumValuesProtocolMinor()[0]);
}

}  // namespace sph::viewer
