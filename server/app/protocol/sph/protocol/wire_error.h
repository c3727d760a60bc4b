// A client's mistake as it travels on the wire: the schema's ErrorCode plus a human message and
// the field it concerns. The core's sph::Error maps onto it one to one.
#pragma once

#include <string>
#include <string_view>

#include "sph/result.h"
#include "sph/wire/control_reply_generated.h"

namespace sph::protocol {

struct WireError {
  wire::ErrorCode code = wire::ErrorCode_INTERNAL;
  std::string message;
  std::string field;
};

wire::ErrorCode to_wire(sph::ErrorCode code);
WireError to_wire(const sph::Error& error);

// "OUT_OF_RANGE", or "UNKNOWN(42)" for a code this build does not know.
std::string error_code_name(wire::ErrorCode code);

}  // namespace sph::protocol
