// A client's mistake as it travels on the wire: the schema's ErrorCode plus a human message and
// the field it concerns. (The server maps the core's sph::Error onto it, in sph/codec/.)
#pragma once

#include <string>
#include <string_view>

#include "sph/wire/control_reply_generated.h"

namespace sph::protocol {

struct WireError {
  wire::ErrorCode code = wire::ErrorCode_INTERNAL;
  std::string message;
  std::string field;
};

// "OUT_OF_RANGE", or "UNKNOWN(42)" for a code this build does not know.
std::string error_code_name(wire::ErrorCode code);

}  // namespace sph::protocol
