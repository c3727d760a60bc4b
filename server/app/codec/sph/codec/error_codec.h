// The core's sph::Error (a client's mistake, returned as a value) as the wire's WireError; the
// two code lists map one to one.
#pragma once

#include "sph/protocol/wire_error.h"
#include "sph/result.h"

namespace sph::codec {

wire::ErrorCode to_wire(sph::ErrorCode code);
protocol::WireError to_wire(const sph::Error& error);

}  // namespace sph::codec
