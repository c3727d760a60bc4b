// The protocol version, taken from the schema (common.fbs) so code and schema cannot disagree.
#pragma once

#include <cstdint>

#include "sph/wire/common_generated.h"

namespace sph::protocol {

inline constexpr uint16_t kProtocolMajor = static_cast<uint16_t>(wire::ProtocolMajor_Value);
inline constexpr uint16_t kProtocolMinor = static_cast<uint16_t>(wire::ProtocolMinor_Value);

}  // namespace sph::protocol
