// sphctl's exit status: scripts branch on it.
#pragma once

#include "sph/wire/control_reply_generated.h"

namespace sph::ctl {

inline constexpr int kExitOk = 0;
inline constexpr int kExitUsage = 2;        // bad command line or value syntax
inline constexpr int kExitTimeout = 3;      // the server did not answer within --timeout
inline constexpr int kExitBadReply = 4;     // the answer was not a valid ControlReply
inline constexpr int kExitServerBase = 10;  // + the server's ErrorCode (MALFORMED = 11, ...)

inline int exit_code_for(wire::ErrorCode code) {
  return code == wire::ErrorCode_OK ? kExitOk : kExitServerBase + static_cast<int>(code);
}

}  // namespace sph::ctl
