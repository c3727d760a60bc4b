#include "sph/protocol/wire_error.h"

namespace sph::protocol {

std::string error_code_name(wire::ErrorCode code) {
  if (code >= wire::ErrorCode_MIN && code <= wire::ErrorCode_MAX) {
    return wire::EnumNameErrorCode(code);
  }
  return "UNKNOWN(" + std::to_string(static_cast<int>(code)) + ")";
}

}  // namespace sph::protocol
